//! A saved design rebuilt from its folder, as `uncover` and `export` read it.

use anyhow::{Context, Result, bail};
use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cover::{self};
use coverwright::flatten::flatten_patches;
use coverwright::mesh::io::{self};
use coverwright::project::Design;
use coverwright::segment::{self};
use std::path::{Path, PathBuf};

/// The model a saved design names (as written, else beside the design's folder; none names
/// the demo camera): its points, and its triangles where it has them.
pub(super) fn design_model(design: &Design, dir: &Path) -> Result<coverwright::mesh::TriMesh> {
    let Some(path) = &design.model else {
        return Ok(coverwright::mesh::demo::camera());
    };
    let found = [path.clone(), dir.join(path)]
        .into_iter()
        .find(|p| p.exists())
        .with_context(|| {
            format!(
                "{}: the design's model {} is not there",
                dir.join("design.json").display(),
                path.display()
            )
        })?;
    let model = io::load(&found, &design.load)?;
    Ok(coverwright::mesh::TriMesh {
        positions: model.points,
        faces: model.triangles,
    })
}

/// A saved design rebuilt: the cover from its parameters, its patches from the saved labels.
pub(super) struct Rebuilt {
    pub(super) design_path: PathBuf,
    pub(super) design: Design,
    /// The model, drawn in a recording (read only with the renderer).
    #[cfg_attr(not(feature = "gui"), allow(dead_code))]
    pub(super) model: coverwright::mesh::TriMesh,
    pub(super) geometry: cover::CoverGeometry,
    pub(super) segmentation: segment::Segmentation,
    pub(super) seams: Vec<segment::Seam>,
}

impl Rebuilt {
    /// Reads `DIR/design.json` and rebuilds what it describes.
    pub(super) fn open(dir: &Path) -> Result<Rebuilt> {
        let design_path = dir.join("design.json");
        let design = Design::open(&design_path)?;
        let model = design_model(&design, dir)?;
        let geometry = cover::build(&model.positions, &design.cover)
            .with_context(|| format!("{}", design_path.display()))?;
        let labels = design
            .segmentation
            .as_ref()
            .map(|s| s.labels.clone())
            .with_context(|| format!("{}: the design has no patches", design_path.display()))?;
        if labels.len() != geometry.target.faces.len() {
            bail!(
                "{}: the design's patches ({} faces) do not match its rebuilt cover ({} faces)",
                design_path.display(),
                labels.len(),
                geometry.target.faces.len()
            );
        }
        let segmentation = segment::Segmentation { labels };
        let seams = segment::seams(&geometry.target, &segmentation);
        Ok(Rebuilt {
            design_path,
            design,
            model,
            geometry,
            segmentation,
            seams,
        })
    }

    /// The opening `open` names on this cover.
    pub(super) fn opening(&self, open: &[OpenSeam]) -> Result<Opening> {
        Opening::from_seams(&self.geometry.target.positions, &self.seams, open)
            .map_err(|e| anyhow::anyhow!("{}: --open: {e}", self.design_path.display()))
    }

    /// The patterns as the design's pattern options print them with `opening` as hems
    /// (smoothing and hand edits included), checked against its floor: what the uncovering
    /// test sews, and what `uncover` and `export` check.
    pub(super) fn printed(
        &self,
        patterns: &coverwright::flatten::Patterns,
        opening: &Opening,
        options: &coverwright::pattern::PatternOptions,
    ) -> Result<coverwright::pattern::printed::Printed> {
        coverwright::pattern::printed::printed(
            &self.geometry.target,
            patterns,
            &self.seams,
            &opening.edges,
            options,
            self.design.flatten.min_ratio,
        )
        .with_context(|| format!("{}", self.design_path.display()))
    }

    /// The cover ready to be tested with any opening, printed, relaxed and pulled off as the
    /// design says.
    pub(super) fn printed_cover(&self) -> Result<coverwright::pattern::tested::PrintedCover> {
        Ok(coverwright::pattern::tested::PrintedCover {
            cover: self.geometry.target.clone(),
            guide: self.geometry.guide.mesh.clone(),
            patterns: self.patterns()?,
            seams: self.seams.clone(),
            options: self.design.pattern.clone(),
            floor: self.design.flatten.min_ratio,
            uncover: self.design.uncover,
            relax: self.design.relax,
        })
    }

    /// Every patch flattened with the design's options.
    pub(super) fn patterns(&self) -> Result<coverwright::flatten::Patterns> {
        flatten_patches(
            &self.geometry.target,
            &self.segmentation,
            &self.design.flatten,
        )
        .with_context(|| format!("{}", self.design_path.display()))
    }
}

/// Warns, one line per piece, where smoothing or a hand edit took the printed pattern below
/// the floor (the test sews those pieces as they are).
pub(super) fn warn_below_floor(check: &coverwright::pattern::printed::FloorCheck) {
    for line in check.lines() {
        eprintln!(
            "warning: the printed {line}: {}",
            coverwright::pattern::printed::TOO_SHORT
        );
    }
}
