//! The uncovering test on the pattern as it will be cut: a cover's pieces printed with the
//! opening as hems (smoothing and hand edits included), sewn into cloth and pulled off G. What
//! `uncover`, `suggest` and the window's advisor all judge an opening by, so their verdicts
//! agree.

use super::PatternOptions;
use super::printed::{FloorCheck, PrintedError, printed};
use crate::cloth::opening::{OpenSeam, Opening};
use crate::cloth::relax::RelaxParams;
use crate::cloth::uncover::{Uncover, UncoverError, UncoverParams, test_cover};
use crate::cloth::{Cloth, SewError};
use crate::flatten::Patterns;
use crate::mesh::TriMesh;
use crate::segment::Seam;
use std::collections::BTreeSet;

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
