//! Where should the zipper go? The opening advisor: the shortest openings of whole seams that
//! let the object out, within the user's wishes, each judged by the uncovering test.
//!
//! - [`lower_bound`]: no opening passes the object if the loop it opens (twice its length,
//!   stretched by the fabric's limit) is shorter than G's smallest girth; that is the least
//!   zipper any design of this object could have;
//! - [`candidates`]: the openings the wishes allow, shortest first, pruned by that bound: one
//!   continuous zipper (a simple path of whole seams along the seam graph) or a flap (every
//!   seam of a patch but one, the hinge);
//! - [`suggest`]: runs the uncovering test on them in that order, on threads, until enough
//!   pass (or it is told to stop), and keeps the passing ones, shortest first;
//! - [`refine`]: trims the best one's ends along their seams while it still passes.

use super::opening::{OpenSeam, Opening, Part};
use super::uncover::{Uncover, Verdict};
use crate::cover::girth::smallest_girth;
use crate::segment::{PatchId, Seam, SeamId};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};

/// What kind of opening to look for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// One continuous zipper: a simple path of whole seams (the default).
    Zipper,
    /// A flap: every seam around one patch but one, which stays sewn as the hinge.
    Flap,
    /// Either.
    Any,
}

/// The sides of an object a user names, in model axes (+y up, +z to the front).
pub const SIDES: [(&str, Vec3); 6] = [
    ("bottom", Vec3::NEG_Y),
    ("top", Vec3::Y),
    ("front", Vec3::Z),
    ("back", Vec3::NEG_Z),
    ("left", Vec3::NEG_X),
    ("right", Vec3::X),
];

impl Kind {
    /// Every kind, as the window offers them.
    pub const ALL: [Kind; 3] = [Kind::Zipper, Kind::Flap, Kind::Any];

    /// The kind in the user's words.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Zipper => "one zipper",
            Kind::Flap => "a flap",
            Kind::Any => "either",
        }
    }
}

/// The user's wishes for the opening.
#[derive(Clone, Debug, PartialEq)]
pub struct Wishes {
    /// The kind of opening.
    pub kind: Kind,
    /// The side of the object the opening should be on (a unit direction in model axes,
    /// from G's centre): only openings whose mean position lies that way are suggested.
    pub prefer: Option<Vec3>,
    /// Seams the opening must not use.
    pub avoid: Vec<SeamId>,
    /// Patches the opening must not run along (none of their seams open).
    pub avoid_patches: Vec<PatchId>,
    /// The longest opening wanted (mm).
    pub max_length_mm: Option<f32>,
    /// Only openings longer than this (mm): larger than one found stuck.
    pub min_length_mm: Option<f32>,
}

impl Default for Wishes {
    fn default() -> Self {
        Wishes {
            kind: Kind::Zipper,
            prefer: None,
            avoid: Vec::new(),
            avoid_patches: Vec::new(),
            max_length_mm: None,
            min_length_mm: None,
        }
    }
}

/// The geometric floor under every opening of an object.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LowerBound {
    /// G's smallest girth (the least perimeter of its projections, mm): the shortest loop
    /// the object passes through.
    pub girth_mm: f32,
    /// The shortest opening that could pass it: half the girth (a cut of length L opens a
    /// loop of 2 L), less what the fabric's stretch gives.
    pub least_mm: f32,
    /// Half the girth: the critical length with no stretch.
    pub critical_mm: f32,
}

/// The bound for G's vertices `guide` in a fabric that stretches by `max_stretch` (0.05:
/// 5%); `None` for fewer than three points.
pub fn lower_bound(guide: &[Vec3], max_stretch: f32) -> Option<LowerBound> {
    let girth_mm = smallest_girth(guide)?.perimeter_mm;
    Some(LowerBound {
        girth_mm,
        least_mm: 0.5 * girth_mm / (1.0 + max_stretch.max(0.0)),
        critical_mm: 0.5 * girth_mm,
    })
}

/// One opening worth testing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Its seams, whole, ascending by id.
    pub seams: Vec<SeamId>,
    /// A zipper or a flap (a flap whose open seams also make one path is offered as the
    /// zipper it also is).
    pub kind: Kind,
    /// Its length (mm).
    pub length_mm: f32,
    /// How far its mean position lies toward the preferred side, from G's centre, as a share
    /// of G's size (0 with no preference).
    pub side: f32,
}

impl Candidate {
    /// The opening as the uncovering test takes it.
    pub fn open(&self) -> Vec<OpenSeam> {
        self.seams
            .iter()
            .map(|&seam| OpenSeam::whole(seam))
            .collect()
    }
}

/// The most seams one zipper runs along.
pub const MOST_SEAMS: usize = 4;

/// The openings of `seams` (on the cover's vertices `positions`) that the wishes allow and
/// the bound does not rule out, shortest first (then the most on the preferred side, then by
/// seam ids: the order is fully determined). `centre` and `size` are G's bounding box centre
/// and diagonal, for the preferred side.
pub fn candidates(
    seams: &[Seam],
    positions: &[Vec3],
    wishes: &Wishes,
    bound: &LowerBound,
    centre: Vec3,
    size: f32,
) -> Vec<Candidate> {
    let usable: Vec<&Seam> = seams
        .iter()
        .filter(|s| !s.edges.is_empty() && !wishes.avoid.contains(&s.id))
        .filter(|s| !s.patches.iter().any(|p| wishes.avoid_patches.contains(p)))
        .collect();
    let mut sets: Vec<(Vec<SeamId>, Kind)> = Vec::new();
    if matches!(wishes.kind, Kind::Zipper | Kind::Any) {
        sets.extend(paths(&usable).into_iter().map(|p| (p, Kind::Zipper)));
    }
    if matches!(wishes.kind, Kind::Flap | Kind::Any) {
        sets.extend(flaps(seams, &usable).into_iter().map(|f| (f, Kind::Flap)));
    }
    let mut found: Vec<Candidate> = Vec::new();
    let mut seen: BTreeSet<Vec<SeamId>> = BTreeSet::new();
    for (mut ids, kind) in sets {
        ids.sort_unstable();
        if !seen.insert(ids.clone()) {
            continue; // the first kind offered keeps it
        }
        let chosen: Vec<&Seam> = ids
            .iter()
            .filter_map(|id| seams.iter().find(|s| s.id == *id))
            .collect();
        let length_mm: f32 = chosen.iter().map(|s| s.length_mm).sum();
        let fits = wishes.max_length_mm.is_none_or(|most| length_mm <= most)
            && wishes.min_length_mm.is_none_or(|least| length_mm > least);
        if !fits || length_mm < bound.least_mm {
            continue;
        }
        let side = match wishes.prefer {
            None => 0.0,
            Some(toward) => (mean_point(&chosen, positions) - centre).dot(toward) / size.max(1e-6),
        };
        if wishes.prefer.is_some() && side <= 0.0 {
            continue;
        }
        found.push(Candidate {
            seams: ids,
            kind,
            length_mm,
            side,
        });
    }
    found.sort_by(|a, b| {
        a.length_mm
            .total_cmp(&b.length_mm)
            .then(b.side.total_cmp(&a.side))
            .then(a.seams.cmp(&b.seams))
    });
    found
}

/// The mean of the midpoints of the seams' edges, weighted by their lengths.
fn mean_point(seams: &[&Seam], positions: &[Vec3]) -> Vec3 {
    let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
    for &[a, b] in seams.iter().flat_map(|s| &s.edges) {
        let (pa, pb) = (positions[a as usize], positions[b as usize]);
        let l = pa.distance(pb);
        sum += 0.5 * (pa + pb) * l;
        weight += l;
    }
    sum / weight.max(f32::MIN_POSITIVE)
}

/// The two end vertices of an open seam (`None` for a closed ring).
fn ends(seam: &Seam) -> Option<[u32; 2]> {
    let (first, last) = (seam.edges.first()?[0], seam.edges.last()?[1]);
    (first != last).then_some([first, last])
}

/// Every simple path of up to [`MOST_SEAMS`] seams along the seam graph (seams meet at their
/// end vertices), each once.
fn paths(seams: &[&Seam]) -> BTreeSet<Vec<SeamId>> {
    let open: Vec<(SeamId, [u32; 2])> = seams
        .iter()
        .filter_map(|s| Some((s.id, ends(s)?)))
        .collect();
    let mut found = BTreeSet::new();
    // Grown from one end of its first seam (each seam is tried as the first, both ways
    // round); a path found again, from its other end, is kept once.
    fn grow(
        open: &[(SeamId, [u32; 2])],
        path: &mut Vec<SeamId>,
        visited: &mut Vec<u32>,
        found: &mut BTreeSet<Vec<SeamId>>,
    ) {
        let mut sorted = path.clone();
        sorted.sort_unstable();
        found.insert(sorted);
        if path.len() == MOST_SEAMS {
            return;
        }
        let tip = *visited.last().expect("a path has an end");
        for &(id, [a, b]) in open {
            let far = if a == tip {
                b
            } else if b == tip {
                a
            } else {
                continue;
            };
            if path.contains(&id) || visited.contains(&far) {
                continue;
            }
            path.push(id);
            visited.push(far);
            grow(open, path, visited, found);
            path.pop();
            visited.pop();
        }
    }
    for &(id, [a, b]) in &open {
        grow(&open, &mut vec![id], &mut vec![a, b], &mut found);
        grow(&open, &mut vec![id], &mut vec![b, a], &mut found);
    }
    found
}

/// For each patch with two seams or more, every choice of one of them as the hinge: the
/// others open (those among `usable` only; a flap needing an avoided seam is not offered).
fn flaps(seams: &[Seam], usable: &[&Seam]) -> Vec<Vec<SeamId>> {
    let mut patches: Vec<PatchId> = seams.iter().flat_map(|s| s.patches).collect();
    patches.sort_unstable();
    patches.dedup();
    let mut found = Vec::new();
    for patch in patches {
        let around: Vec<&Seam> = seams
            .iter()
            .filter(|s| s.patches.contains(&patch))
            .collect();
        if around.len() < 2 {
            continue;
        }
        for hinge in &around {
            let open: Vec<SeamId> = around
                .iter()
                .filter(|s| s.id != hinge.id)
                .map(|s| s.id)
                .collect();
            if open.iter().all(|id| usable.iter().any(|s| s.id == *id)) {
                found.push(open);
            }
        }
    }
    found
}

/// A tested opening that lets the object out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Suggestion {
    /// The opening of whole seams it was found as.
    pub candidate: Candidate,
    /// What to open: the candidate's seams, the ends maybe trimmed ([`refine`]).
    pub open: Vec<OpenSeam>,
    /// Its length (mm).
    pub length_mm: f32,
    /// The zipper to buy: the opening's length rounded up to a length shops sell (cm).
    pub zipper_cm: u32,
    /// The test's verdict (a success).
    pub verdict: Verdict,
    /// Iterations the test took.
    pub iterations: usize,
}

/// The advisor's answer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Advice {
    /// The geometric floor.
    pub bound: LowerBound,
    /// Passing openings, shortest first.
    pub suggestions: Vec<Suggestion>,
    /// How many openings the wishes and the bound allowed.
    pub candidates: usize,
    /// How many of them were tested before enough passed.
    pub tested: usize,
    /// Whether the search was told to stop before it finished.
    pub cancelled: bool,
}

/// How many passing openings a search looks for unless told otherwise.
pub const DEFAULT_COUNT: usize = 3;

/// How many openings a search tests at most unless told otherwise.
pub const DEFAULT_BUDGET: usize = 24;

/// Zipper lengths shops sell (cm); longer ones come in 10 cm steps.
pub const ZIPPER_LENGTHS_CM: [u32; 22] = [
    10, 12, 15, 18, 20, 23, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 90, 100, 120, 150,
];

/// The shortest zipper a shop sells that is at least `length_mm` long (cm; a length that is
/// not a positive number gets the shortest, an absurd one the longest a `u32` holds).
pub fn zipper_to_buy_cm(length_mm: f32) -> u32 {
    let cm = (length_mm / 10.0).max(0.0);
    ZIPPER_LENGTHS_CM
        .iter()
        .copied()
        .find(|&z| z as f32 >= cm)
        .unwrap_or_else(|| (10.0 * (cm / 10.0).ceil()).min(u32::MAX as f32) as u32)
}

/// Tests `candidates` in order (`workers` at a time, on threads) with `test` (the uncovering
/// test of an opening, run as users get it, which should stop early once `cancel` is set)
/// until `count` pass, at most `budget` of them are tested, or `cancel` is set; shows
/// `progress` the advice so far after each round of tests, and returns it. Should none of
/// those pass, up to [`PROBES`] longer ones are probed ([`probes`]) and the first that passes
/// is suggested: a longer zipper than might do, but one that does. The suggestions do not
/// depend on `workers`: they are the first passing candidates in that order. A test that
/// fails (a simulation gone non-finite) ends the search with its error: a broken run says
/// nothing about the openings after it.
#[allow(clippy::too_many_arguments)]
pub fn suggest<E: Send>(
    bound: LowerBound,
    candidates: &[Candidate],
    count: usize,
    budget: usize,
    workers: usize,
    test: impl Fn(&[OpenSeam]) -> Result<Uncover, E> + Sync,
    cancel: &AtomicBool,
    mut progress: impl FnMut(&Advice),
) -> Result<Advice, E> {
    let mut advice = Advice {
        bound,
        suggestions: Vec::new(),
        candidates: candidates.len(),
        tested: 0,
        cancelled: false,
    };
    let (shortest, rest) = candidates.split_at(candidates.len().min(budget));
    let mut search = |tried: &[&Candidate], count: usize, advice: &mut Advice| {
        test_in_order(tried, count, workers, &test, cancel, advice, &mut progress)
    };
    search(&shortest.iter().collect::<Vec<_>>(), count, &mut advice)?;
    if advice.suggestions.is_empty() && !advice.cancelled {
        search(&probes(rest, bound.critical_mm), 1, &mut advice)?;
    }
    advice.cancelled |= cancel.load(Ordering::Relaxed);
    Ok(advice)
}

/// Tests `tried` in order, `workers` at a time, into `advice` until `count` more pass or a
/// test is stopped (see [`suggest`]).
fn test_in_order<E: Send>(
    tried: &[&Candidate],
    count: usize,
    workers: usize,
    test: &(impl Fn(&[OpenSeam]) -> Result<Uncover, E> + Sync),
    cancel: &AtomicBool,
    advice: &mut Advice,
    progress: &mut impl FnMut(&Advice),
) -> Result<(), E> {
    let mut passed = 0;
    for batch in tried.chunks(workers.max(1)) {
        if cancel.load(Ordering::Relaxed) {
            advice.cancelled = true;
            return Ok(());
        }
        let opens: Vec<Vec<OpenSeam>> = batch.iter().map(|c| c.open()).collect();
        let mut done = false;
        for (candidate, result) in batch.iter().zip(test_at_once(&opens, test)) {
            let run = result?;
            if run.verdict.is_none() {
                advice.cancelled = true; // stopped before its verdict: only a cancel does that
                done = true;
                break;
            }
            advice.tested += 1;
            if run.verdict == Some(Verdict::Success) {
                advice.suggestions.push(Suggestion {
                    candidate: (*candidate).clone(),
                    open: candidate.open(),
                    length_mm: candidate.length_mm,
                    zipper_cm: zipper_to_buy_cm(candidate.length_mm),
                    verdict: Verdict::Success,
                    iterations: run.iterations(),
                });
                passed += 1;
                if passed >= count {
                    done = true;
                    break;
                }
            }
        }
        progress(advice);
        if done {
            break;
        }
    }
    Ok(())
}

/// Runs `test` on every opening of `opens` at once, each on a thread of its own; the results
/// in order.
fn test_at_once<E: Send>(
    opens: &[Vec<OpenSeam>],
    test: &(impl Fn(&[OpenSeam]) -> Result<Uncover, E> + Sync),
) -> Vec<Result<Uncover, E>> {
    std::thread::scope(|scope| {
        let running: Vec<_> = opens
            .iter()
            .map(|open| scope.spawn(move || test(open)))
            .collect();
        running
            .into_iter()
            .map(|r| r.join().expect("a test thread panicked"))
            .collect()
    })
}

/// The most longer openings [`suggest`] probes when none of the shortest passes.
pub const PROBES: usize = 8;

/// The openings [`suggest`] probes among `rest` (shortest first) when none of the shortest
/// passed: the shortest at least 1.25 times the critical length `critical_mm`, then the
/// shortest at least 15% longer than the last, and so on, at most [`PROBES`].
fn probes(rest: &[Candidate], critical_mm: f32) -> Vec<&Candidate> {
    let mut picked = Vec::new();
    let mut at_least = 1.25 * critical_mm;
    let mut from = 0;
    while picked.len() < PROBES {
        let Some(i) = rest[from..].iter().position(|c| c.length_mm >= at_least) else {
            break;
        };
        let probe = &rest[from + i];
        picked.push(probe);
        at_least = 1.15 * probe.length_mm.max(at_least);
        from += i + 1;
    }
    picked
}

/// Rounds of [`refine`]; each tests [`TRIMS`] trims at once.
const ROUNDS: usize = 2;

/// Trims [`refine`] tests a round, evenly spaced over what is left to try.
const TRIMS: usize = 2;

/// Shortens the passing opening `best` by trimming its ends along their seams while it still
/// passes: the trim is searched between none (it passes) and what would take it down to
/// `least_mm` (the bound's least length, or a shortest length wished for), [`ROUNDS`] rounds
/// of [`TRIMS`] tests each (on up to `workers` threads), a passing trim raising the floor and
/// a stuck one lowering the ceiling; no opening it tests is `least_mm` long or shorter.
/// Returns the shortest passing trim found, or `best` itself when none passed, the opening
/// cannot be trimmed (not one path of seams) or it was told to stop. `seams` are the cover's,
/// on its vertices `positions`.
#[allow(clippy::too_many_arguments)]
pub fn refine<E: Send>(
    best: &Suggestion,
    seams: &[Seam],
    positions: &[Vec3],
    least_mm: f32,
    workers: usize,
    test: impl Fn(&[OpenSeam]) -> Result<Uncover, E> + Sync,
    cancel: &AtomicBool,
) -> Result<Suggestion, E> {
    let chain: Vec<&Seam> = best
        .candidate
        .seams
        .iter()
        .filter_map(|id| seams.iter().find(|s| s.id == *id))
        .collect();
    let mut found = best.clone();
    let (mut passes, mut fails) = (0.0f32, best.length_mm - least_mm);
    for _ in 0..ROUNDS {
        let step = (fails - passes) / (TRIMS + 1) as f32;
        // A trim that opens no fewer edges than the best so far, or the same as the trim
        // before it, is not worth a test.
        let mut trims: Vec<(f32, Vec<OpenSeam>, f32)> = Vec::new();
        for i in 1..=TRIMS {
            let trim = passes + step * i as f32;
            let Some(open) = trimmed(&chain, trim) else {
                continue;
            };
            let Ok(opening) = Opening::from_seams(positions, seams, &open) else {
                continue;
            };
            let length = opening.length_mm;
            let again = trims.last().is_some_and(|t| (t.2 - length).abs() < 1e-3);
            if length < found.length_mm - 1e-3 && length > least_mm && !again {
                trims.push((trim, open, length));
            }
        }
        if trims.is_empty() || cancel.load(Ordering::Relaxed) {
            break;
        }
        'round: for batch in trims.chunks(workers.max(1)) {
            let opens: Vec<Vec<OpenSeam>> = batch.iter().map(|(_, open, _)| open.clone()).collect();
            for ((trim, open, length_mm), result) in batch.iter().zip(test_at_once(&opens, &test)) {
                let run = result?;
                match run.verdict {
                    None => return Ok(found), // told to stop
                    Some(Verdict::Success) => {
                        passes = *trim;
                        found = Suggestion {
                            open: open.clone(),
                            length_mm: *length_mm,
                            zipper_cm: zipper_to_buy_cm(*length_mm),
                            iterations: run.iterations(),
                            ..best.clone()
                        };
                    }
                    Some(Verdict::Stuck(_)) => {
                        fails = *trim;
                        break 'round; // a longer trim would be stuck too: not worth a test
                    }
                }
            }
        }
    }
    Ok(found)
}

/// The share of an end seam a trim may take: at least a tenth of it stays open.
const MOST_TRIMMED: f32 = 0.9;

/// The opening of the path of seams `chain` with `trim_mm` in all taken off its two free
/// ends (half each; what one end seam cannot give, as no more than [`MOST_TRIMMED`] of it
/// goes, the other gives), the parts left running on from the joints; a single seam keeps its
/// middle. `None` when `chain` is not one path or the trim takes nothing off.
fn trimmed(chain: &[&Seam], trim_mm: f32) -> Option<Vec<OpenSeam>> {
    let ends: Vec<[u32; 2]> = chain.iter().map(|s| ends(s)).collect::<Option<_>>()?;
    let once = |v: u32| ends.iter().flatten().filter(|&&w| w == v).count() == 1;
    let most = |seam: &Seam| MOST_TRIMMED * seam.length_mm;
    let fraction = |seam: &Seam, cut: f32| 1.0 - cut.min(most(seam)) / seam.length_mm.max(1e-6);
    if trim_mm <= 0.0 {
        return None;
    }
    if let [seam] = chain {
        return Some(vec![OpenSeam::middle(seam.id, fraction(seam, trim_mm))]);
    }
    let free: Vec<usize> = (0..chain.len())
        .filter(|&i| ends[i].iter().any(|&v| once(v)))
        .collect();
    let &[a, b] = &free[..] else {
        return None;
    };
    // Half each, and what one cannot give from the other.
    let (most_a, most_b) = (most(chain[a]), most(chain[b]));
    let cut_a = (0.5 * trim_mm).max(trim_mm - most_b).min(most_a);
    let cut_b = (trim_mm - cut_a).min(most_b);
    let open = chain
        .iter()
        .zip(&ends)
        .enumerate()
        .map(|(i, (seam, [first, _]))| {
            let cut = match i {
                _ if i == a => cut_a,
                _ if i == b => cut_b,
                _ => return OpenSeam::whole(seam.id),
            };
            // The free end is trimmed: the part runs from the other one, the joint.
            let part = if once(*first) { Part::End } else { Part::Start };
            OpenSeam {
                part,
                ..OpenSeam::middle(seam.id, fraction(seam, cut))
            }
        })
        .collect();
    Some(open)
}
