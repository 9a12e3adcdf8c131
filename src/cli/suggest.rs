//! `coverwright suggest`: where the zipper should go, and how long, on a saved design.

use super::rebuilt::Rebuilt;
use anyhow::{Context, Result};
use coverwright::cloth::advisor::{self, Kind, Wishes};
use coverwright::cloth::opening::OpenSeam;
use coverwright::cover::CoverKind;
use coverwright::pattern::tested::Search;
use coverwright::project::write_json;
use glam::Vec3;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// Reads a longest opening in millimetres: a positive number.
pub(super) fn parse_length(text: &str) -> Result<f32, String> {
    match text.trim().parse::<f32>() {
        Ok(mm) if mm.is_finite() && mm > 0.0 => Ok(mm),
        _ => Err(format!(
            "{text}: a length is a positive number of millimetres"
        )),
    }
}

/// Reads a side of the object in model axes (+y up): `bottom`, `top`, `front` (+z), `back`,
/// `left` (-x), `right`, or a direction `X,Y,Z`.
pub(super) fn parse_side(text: &str) -> Result<Vec3, String> {
    if let Some(&(_, side)) = advisor::SIDES.iter().find(|(name, _)| *name == text.trim()) {
        return Ok(side);
    }
    let parts: Vec<f32> = text
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{text}: a side is bottom, top, front, back, left, right or X,Y,Z"))?;
    match parts[..] {
        [x, y, z] => Vec3::new(x, y, z)
            .try_normalize()
            .ok_or_else(|| format!("{text}: the direction has no length")),
        _ => Err(format!("{text}: a direction has three numbers, X,Y,Z")),
    }
}

/// What `suggest` is asked.
pub(super) struct Ask<'a> {
    /// The kind of opening, its side, the seams and patches to avoid, the longest and the
    /// shortest wanted.
    pub(super) wishes: Wishes,
    /// How many passing openings to find.
    pub(super) count: usize,
    /// The most openings to test.
    pub(super) budget: usize,
    /// Where to write the suggestions.
    pub(super) report: &'a Path,
    /// Record the best as the design's opening.
    pub(super) apply: bool,
}

/// Suggests openings for the design in `dir`, prints them as a table, writes them to the
/// report and, if asked, records the best as the design's opening.
pub(super) fn suggest(dir: &Path, ask: &Ask) -> Result<()> {
    let rebuilt = Rebuilt::open(dir)?;
    if rebuilt.design.cover.kind == CoverKind::Draping {
        println!("a draping cover comes off through its open bottom: it needs no opening");
        return Ok(());
    }
    for seam in &ask.wishes.avoid {
        if !rebuilt.seams.iter().any(|s| s.id == *seam) {
            anyhow::bail!(
                "{}: --avoid {}: there is no such seam (the cover has {})",
                rebuilt.design_path.display(),
                seam.0,
                rebuilt.seams.len()
            );
        }
    }
    for patch in &ask.wishes.avoid_patches {
        if !rebuilt.seams.iter().any(|s| s.patches.contains(patch)) {
            anyhow::bail!(
                "{}: --avoid-patch {}: there is no such patch",
                rebuilt.design_path.display(),
                patch.0
            );
        }
    }
    let bench = rebuilt.printed_cover()?;
    // Nothing sets it on the command line: the search ends at the budget or once enough pass.
    let stop = AtomicBool::new(false);
    let search = Search {
        count: ask.count,
        budget: ask.budget,
        workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let advice = bench
        .advise(&ask.wishes, search, &stop, |_| {})
        .with_context(|| format!("{}", rebuilt.design_path.display()))?;
    let bound = advice.bound;
    println!(
        "smallest girth {:.0} mm: no opening shorter than {:.0} mm can pass the object",
        bound.girth_mm, bound.least_mm
    );
    println!(
        "| rank | open (`--open`) | kind | length (mm) | zipper to buy | verdict | iterations |"
    );
    println!("|---:|---|---|---:|---:|---|---:|");
    for (rank, s) in advice.suggestions.iter().enumerate() {
        println!(
            "| {} | {} | {:?} | {:.0} | {} cm | {} | {} |",
            rank + 1,
            open_text(&s.open),
            s.candidate.kind,
            s.length_mm,
            s.zipper_cm,
            s.verdict.name(),
            s.iterations
        );
    }
    println!(
        "{} of {} openings tested -> {}",
        advice.tested,
        advice.candidates,
        ask.report.display()
    );
    write_json(ask.report, &advice)
        .with_context(|| format!("{}: cannot write", ask.report.display()))?;
    match advice.suggestions.first() {
        Some(best) if ask.apply => {
            let mut design = rebuilt.design.clone();
            design.opening = best.open.clone();
            design.save(&rebuilt.design_path)?;
            println!("the best is the design's opening now");
        }
        None => println!(
            "no opening the wishes allow let the object out: allow longer ones or other seams"
        ),
        _ => {}
    }
    Ok(())
}

/// An opening as `--open` takes it: `0:0.8@end 4`.
fn open_text(open: &[OpenSeam]) -> String {
    let parts: Vec<String> = open.iter().map(|o| o.to_string()).collect();
    parts.join(" ")
}

/// The kind of opening, as the command line names it.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(super) enum KindArg {
    /// One continuous zipper along the seams.
    Zipper,
    /// A flap: all round a patch but one seam.
    Flap,
    /// Either.
    Any,
}

impl From<KindArg> for Kind {
    fn from(kind: KindArg) -> Kind {
        match kind {
            KindArg::Zipper => Kind::Zipper,
            KindArg::Flap => Kind::Flap,
            KindArg::Any => Kind::Any,
        }
    }
}
