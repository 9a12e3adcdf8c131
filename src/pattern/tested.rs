//! The uncovering test on the pattern as it will be cut: a cover's pieces printed with the
//! opening as hems (smoothing and hand edits included), sewn into cloth and pulled off G. What
//! `uncover`, `suggest`, the window's background test and its advisor all judge an opening
//! by, so their verdicts agree; and the advisor run on it ([`PrintedCover::advise`]).

use super::PatternOptions;
use super::printed::{FloorCheck, PrintedError, printed};
use crate::cloth::advisor::{self, Advice, Wishes};
use crate::cloth::opening::{OpenSeam, Opening};
use crate::cloth::relax::RelaxParams;
use crate::cloth::uncover::{PREVIEW_TICKS, Uncover, UncoverError, UncoverParams, test_cover};
use crate::cloth::{Cloth, SewError};
use crate::flatten::Patterns;
use crate::mesh::Aabb;
use crate::mesh::TriMesh;
use crate::segment::Seam;
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};

/// A cover ready to be tested with any opening: its meshes, flattened patches and seams, and
/// how it is printed, relaxed and pulled off.
#[derive(Clone, Debug)]
pub struct PrintedCover {
    /// C0: the cover the pieces are sewn into.
    pub cover: TriMesh,
    /// G: the hull the cloth is pulled off.
    pub guide: TriMesh,
    /// Every patch, flattened.
    pub patterns: Patterns,
    /// The patches' seams.
    pub seams: Vec<Seam>,
    /// How the pieces are printed (smoothing, hand edits).
    pub options: PatternOptions,
    /// The shrink-free floor the printed pieces are checked against.
    pub floor: f64,
    /// The test's parameters.
    pub uncover: UncoverParams,
    /// The fabric's.
    pub relax: RelaxParams,
}

/// Why an opening could not be tested.
#[derive(Debug, thiserror::Error)]
pub enum TestError {
    /// The opening names no seam of the cover, or none of it.
    #[error("the opening: {0}")]
    Opening(String),
    /// The pieces could not be printed.
    #[error(transparent)]
    Printed(#[from] PrintedError),
    /// The printed pieces do not make a cloth of the cover.
    #[error("the patterns cannot be sewn into one cover: {0}")]
    Sew(#[from] SewError),
    /// The simulation failed.
    #[error("the uncovering test cannot run: {0}")]
    Uncover(#[from] UncoverError),
    /// G has too few points to measure its girth.
    #[error("the hull is too small to measure")]
    Unmeasured,
}

/// How the advisor searches: how many passing openings to find, the most to test, and on
/// how many threads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// Passing openings to find.
    pub count: usize,
    /// The most openings to test.
    pub budget: usize,
    /// Tests run at once.
    pub workers: usize,
}

/// A finished (or stopped) test.
#[derive(Clone, Debug)]
pub struct Tested {
    /// The test as it ended (no verdict if it was stopped).
    pub test: Uncover,
    /// The printed pieces against the floor.
    pub check: FloorCheck,
}

impl PrintedCover {
    /// The opening `open` names on this cover.
    pub fn opening(&self, open: &[OpenSeam]) -> Result<Opening, TestError> {
        Opening::from_seams(&self.cover.positions, &self.seams, open).map_err(TestError::Opening)
    }

    /// The cloth sewn from the pieces printed with `opening` as hems, and those pieces
    /// against the floor (see [`sew`]).
    pub fn sew(&self, opening: &Opening) -> Result<(Cloth, FloorCheck), TestError> {
        let (cover, patterns, seams) = (&self.cover, &self.patterns, &self.seams);
        sew(
            cover,
            patterns,
            seams,
            &opening.edges,
            &self.options,
            self.floor,
        )
    }

    /// The advisor on this cover: the openings `wishes` allow and the bound does not rule
    /// out, tested shortest first until `search.count` pass or `search.budget` are tested (or
    /// `stop` is set; `progress` is shown the advice after each round of tests), each passing
    /// one trimmed at its ends while it still passes ([`advisor::refine`]), shortest first.
    pub fn advise(
        &self,
        wishes: &Wishes,
        search: Search,
        stop: &AtomicBool,
        progress: impl FnMut(&Advice),
    ) -> Result<Advice, TestError> {
        let guide = &self.guide.positions;
        let bound =
            advisor::lower_bound(guide, self.relax.max_stretch).ok_or(TestError::Unmeasured)?;
        let g = Aabb::of(guide).ok_or(TestError::Unmeasured)?;
        let positions = &self.cover.positions;
        let (centre, size) = (0.5 * (g.min + g.max), g.diagonal());
        let candidates = advisor::candidates(&self.seams, positions, wishes, &bound, centre, size);
        let test = |open: &[OpenSeam]| {
            self.test(open, PREVIEW_TICKS, |_| !stop.load(Ordering::Relaxed))
                .map(|tested| tested.test)
        };
        let Search {
            count,
            budget,
            workers,
        } = search;
        let mut advice = advisor::suggest(
            bound,
            &candidates,
            count,
            budget,
            workers,
            test,
            stop,
            progress,
        )?;
        let least_mm = bound.least_mm.max(wishes.min_length_mm.unwrap_or(0.0));
        for found in &mut advice.suggestions {
            *found = advisor::refine(found, &self.seams, positions, least_mm, workers, test, stop)?;
        }
        // Trimmed, a longer one may have become the shortest.
        advice
            .suggestions
            .sort_by(|a, b| a.length_mm.total_cmp(&b.length_mm));
        advice.cancelled |= stop.load(Ordering::Relaxed);
        Ok(advice)
    }

    /// The uncovering test of `open`, relaxed for `preview_ticks` ticks before the cut, run
    /// while `keep_going` (shown the test before each tick) says so.
    pub fn test(
        &self,
        open: &[OpenSeam],
        preview_ticks: usize,
        keep_going: impl FnMut(&Uncover) -> bool,
    ) -> Result<Tested, TestError> {
        let opening = self.opening(open)?;
        let (cloth, check) = self.sew(&opening)?;
        let (test, _) = test_cover(
            cloth,
            &self.guide,
            &opening,
            preview_ticks,
            &self.uncover,
            &self.relax,
            keep_going,
        )?;
        Ok(Tested { test, check })
    }
}

/// The cloth of `cover` sewn from `patterns` (of the patches between `seams`) printed with
/// the edges `opening` as hems, and the printed pieces against the floor `floor`.
pub fn sew(
    cover: &TriMesh,
    patterns: &Patterns,
    seams: &[Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &PatternOptions,
    floor: f64,
) -> Result<(Cloth, FloorCheck), TestError> {
    let printed = printed(cover, patterns, seams, opening, options, floor)?;
    let cloth = Cloth::from_patterns(cover, &printed.patterns)?;
    Ok((cloth, printed.check))
}
