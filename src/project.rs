//! The saved design document (`design.json`) and the report of a run (`report.json`).
//!
//! The document holds only what the user chose; everything else (hull, G, C0) is derived from
//! it and recomputed after loading. It carries a version number, and fields added later default
//! so old files keep loading.

use crate::atomic::write_atomic;
use crate::cloth::opening::OpenSeam;
use crate::cloth::relax::RelaxParams;
use crate::cloth::uncover::{StuckReason, Uncover, UncoverParams};
use crate::cover::{CoverGeometry, CoverKind, CoverParams, StageTimings, metrics};
use crate::flatten::{FlattenOptions, FlattenReport};
use crate::mesh::io::{Format, LoadOptions, Model, Unit};
use crate::mesh::parry_bridge::Surface;
use crate::pattern::printed::FloorCheck;
use crate::pattern::{Pattern, PatternOptions, SeamMatch};
use crate::segment::auto::AutoOptions;
use crate::segment::symmetry::Mirror;
use crate::segment::{Patch, PatchId, Seam, SeamId};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Version of the design document format this build writes.
pub const DESIGN_VERSION: u32 = 1;

/// The saved design: which model, how to read it, and the user's choices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Design {
    /// Format version ([`DESIGN_VERSION`] when written by this build).
    pub version: u32,
    /// The model file; `None` for the built-in demo model.
    pub model: Option<PathBuf>,
    /// How the model file is read.
    pub load: LoadOptions,
    /// The cover's geometry parameters.
    pub cover: CoverParams,
    /// How the cover is cut into patches, if it has been.
    pub segmentation: Option<SavedSegmentation>,
    /// How the patches are flattened.
    pub flatten: FlattenOptions,
    /// The seams (or middle parts of seams) left open to take the cover off.
    pub opening: Vec<OpenSeam>,
    /// The cloth relaxation's parameters (preview and uncovering test).
    pub relax: RelaxParams,
    /// The uncovering test's parameters.
    pub uncover: UncoverParams,
    /// How the pattern is drawn and laid out.
    pub pattern: PatternOptions,
}

impl Design {
    /// What its pattern's title block and pieces call it: the name given, else the model
    /// file's name (or the demo's); and the kind of cover.
    pub fn title(&self) -> crate::pattern::Title {
        let mut title = crate::pattern::Title::of(self.model.as_deref(), self.cover.kind);
        if !self.pattern.title.name.is_empty() {
            title.name.clone_from(&self.pattern.title.name);
        }
        title
    }
}

/// The patches of the saved design: the labels of C0's faces, and the automatic run they came
/// from, if any (C0 is rebuilt from the same parameters, face for face).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedSegmentation {
    /// The automatic segmentation's parameters, when it made the labels.
    pub auto: Option<AutoOptions>,
    /// The mirror plane the patches were made symmetric across, if any.
    #[serde(default)]
    pub mirror: Option<Mirror>,
    /// Patch per face of C0.
    pub labels: Vec<PatchId>,
}

impl Default for Design {
    fn default() -> Self {
        Design {
            version: DESIGN_VERSION,
            model: None,
            load: LoadOptions::default(),
            cover: CoverParams::default(),
            segmentation: None,
            flatten: FlattenOptions::default(),
            opening: Vec::new(),
            relax: RelaxParams::default(),
            uncover: UncoverParams::default(),
            pattern: PatternOptions::default(),
        }
    }
}

/// A design file that could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// File system error.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not a design document.
    #[error("{}: not a Coverwright design: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
    /// Written by a newer Coverwright.
    #[error("{}: design version {found} is newer than this Coverwright reads ({DESIGN_VERSION})", path.display())]
    TooNew {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
}

impl Design {
    /// Writes the design as JSON, atomically.
    pub fn save(&self, path: &Path) -> Result<(), DesignError> {
        write_json(path, self).map_err(|source| DesignError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads a design written by this or an older version.
    pub fn open(path: &Path) -> Result<Design, DesignError> {
        let text = std::fs::read_to_string(path).map_err(|source| DesignError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let design: Design = serde_json::from_str(&text).map_err(|source| DesignError::Parse {
            path: path.to_path_buf(),
            source,
        })?;
        if design.version > DESIGN_VERSION {
            return Err(DesignError::TooNew {
                path: path.to_path_buf(),
                found: design.version,
            });
        }
        Ok(design)
    }
}

/// Serialises `value` as pretty JSON and writes it atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    write_atomic(path, text.as_bytes())
}

/// What a run measured: `report.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    /// The input model.
    pub model: ModelReport,
    /// The cover geometry G / C0.
    pub cover: CoverReport,
    /// The patches of C0.
    pub patches: Vec<PatchReport>,
    /// The seams between them.
    pub seams: Vec<SeamReport>,
    /// The laid-out pattern.
    pub pattern: Option<PatternReport>,
    /// Milliseconds per stage.
    pub timings_ms: StageTimings,
}

/// The pattern as report.json gives it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PatternReport {
    /// The sheet used: its width and the length the layout needs (mm).
    pub sheet_mm: [f64; 2],
    /// Number of pieces.
    pub pieces: usize,
    /// Area of the cut pieces over the sheet area used.
    pub utilisation: f64,
    /// The fabric length needed at this width (mm).
    pub fabric_length_mm: f64,
    /// The seam allowance (mm).
    pub seam_allowance_mm: f64,
    /// Each seam's two sides on the pattern.
    pub seams: Vec<SeamMatch>,
}

impl PatternReport {
    /// The report of a laid-out pattern.
    pub fn new(pattern: &Pattern, options: &PatternOptions) -> Self {
        PatternReport {
            sheet_mm: pattern.sheet_mm.to_array(),
            pieces: pattern.pieces.len(),
            utilisation: pattern.utilisation,
            fabric_length_mm: pattern.sheet_mm.y,
            seam_allowance_mm: options.seam_allowance_mm,
            seams: pattern.seams.clone(),
        }
    }
}

/// What `coverwright uncover` measured: its report file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct UncoverReport {
    /// `success` or `stuck`.
    pub verdict: String,
    /// Why stuck, when it is.
    pub reason: Option<StuckReason>,
    /// False for a draping cover: it comes off through its open bottom, without a test.
    pub needed: bool,
    /// Iterations of the test (ticks that moved the opening).
    pub iterations: usize,
    /// Ticks, including those spent waiting for a tight cloth to give.
    pub ticks: usize,
    /// G vertices still covered, before the first iteration and after each.
    pub covered_history: Vec<usize>,
    /// The judged strain after each iteration.
    pub strain_history: Vec<f32>,
    /// Milliseconds the test took (cutting the opening included, building the cover not).
    pub ms: f64,
    /// The opening's length in millimetres.
    pub opening_length_mm: f32,
    /// The opening as chosen.
    pub opening: Vec<OpenSeam>,
    /// The largest strain the test accepted (the fabric's maximum stretch and the test's
    /// tolerance), the largest it judged after any iteration (the test's `strain_quantile`
    /// of the edges' strains), and the largest of any edge after any iteration (not while
    /// the cloth was left to give).
    #[serde(default)]
    pub strain_limit: f32,
    /// See `strain_limit`.
    #[serde(default)]
    pub judged_strain: f32,
    /// See `strain_limit`.
    #[serde(default)]
    pub largest_strain: f32,
    /// The rest length of the longest hole the opening makes, and the object's smallest
    /// girth, in millimetres: a hole shorter than the girth, stretched by the fabric's limit,
    /// cannot let the object out.
    #[serde(default)]
    pub hole_mm: f32,
    /// See `hole_mm`.
    #[serde(default)]
    pub girth_mm: f32,
    /// The pieces the test sewed (as they will be cut, smoothing and hand edits included)
    /// against the shrink-free floor: every edge and run that falls below it (none where no
    /// test ran).
    #[serde(default)]
    pub floor_check: Option<FloorCheck>,
}

impl UncoverReport {
    /// The report of a draping cover: it comes off through its open bottom, with no test.
    pub fn not_needed(opening_length_mm: f32, opening: &[OpenSeam]) -> Self {
        UncoverReport {
            verdict: "success".into(),
            reason: None,
            needed: false,
            iterations: 0,
            ticks: 0,
            covered_history: Vec::new(),
            strain_history: Vec::new(),
            ms: 0.0,
            opening_length_mm,
            opening: opening.to_vec(),
            strain_limit: 0.0,
            judged_strain: 0.0,
            largest_strain: 0.0,
            hole_mm: 0.0,
            girth_mm: 0.0,
            floor_check: None,
        }
    }

    /// The report of a finished test that accepted strains up to `strain_limit`, on pieces
    /// whose floor check is `floor_check`.
    pub fn new(
        test: &Uncover,
        opening: &[OpenSeam],
        strain_limit: f32,
        ms: f64,
        floor_check: FloorCheck,
    ) -> Self {
        let verdict = test.verdict;
        UncoverReport {
            verdict: verdict.map_or("unfinished", |v| v.name()).to_string(),
            reason: match verdict {
                Some(crate::cloth::uncover::Verdict::Stuck(reason)) => Some(reason),
                _ => None,
            },
            needed: true,
            iterations: test.iterations(),
            ticks: test.ticks,
            covered_history: test.covered_history.clone(),
            strain_history: test.strain_history.clone(),
            ms,
            opening_length_mm: test.opening_length_mm,
            opening: opening.to_vec(),
            strain_limit,
            judged_strain: test.strain_history.iter().copied().fold(0.0, f32::max),
            largest_strain: test.largest_history.iter().copied().fold(0.0, f32::max),
            hole_mm: test.hole_mm,
            girth_mm: test.girth_mm,
            floor_check: Some(floor_check),
        }
    }
}

/// What `coverwright pull` measured: its report file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PullReport {
    /// Whether the object came out by hand.
    pub came_out: bool,
    /// How far it had moved when it came out (mm), if it did.
    pub out_at_mm: Option<f32>,
    /// How far it moved in all (mm): where it came out, stopped, or the whole distance.
    pub pulled_mm: f32,
    /// How far it was to be pulled (mm), and which way (a unit vector in model axes).
    pub distance_mm: f32,
    /// See `distance_mm`.
    pub direction: [f32; 3],
    /// The largest strain of any edge on the way (0.05: 5% past its rest length), the
    /// largest the pull judged the cloth by (the uncovering test's quantile of the edges'
    /// strains), and the most the fabric gives as the test judges it.
    pub largest_strain: f32,
    /// See `largest_strain`.
    pub judged_strain: f32,
    /// See `largest_strain`.
    pub strain_limit: f32,
    /// Held back by the hand: the object would have pushed into the held cloth (pull the
    /// other way, or hold the cover elsewhere), rather than by the cloth at its limit.
    pub blocked_by_hand: bool,
    /// Ticks the pull ran.
    pub ticks: usize,
    /// G vertices still covered at the end.
    pub covered: usize,
    /// The cover vertices the hand held the cloth around.
    pub holds: Vec<u32>,
    /// The opening as chosen.
    pub opening: Vec<OpenSeam>,
    /// The rest length of the longest hole the opening makes, and the object's smallest
    /// girth, in millimetres.
    pub hole_mm: f32,
    /// See `hole_mm`.
    pub girth_mm: f32,
    /// Milliseconds the pull took (cutting the opening included, building the cover not).
    pub ms: f64,
}

/// A patch as report.json gives it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PatchReport {
    /// Its id.
    pub id: PatchId,
    /// Number of faces.
    pub faces: usize,
    /// Number of vertices.
    pub vertices: usize,
    /// Area in square millimetres.
    pub area_mm2: f32,
    /// How its flattening went, once flattened.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flatten: Option<FlattenReport>,
}

impl From<&Patch> for PatchReport {
    fn from(patch: &Patch) -> Self {
        PatchReport {
            id: patch.id,
            faces: patch.faces.len(),
            vertices: patch.vertices,
            area_mm2: patch.area_mm2,
            flatten: None,
        }
    }
}

/// A seam as report.json gives it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SeamReport {
    /// Its id.
    pub id: SeamId,
    /// The two patches it joins.
    pub patches: [PatchId; 2],
    /// Number of mesh edges along it.
    pub edges: usize,
    /// Its length in millimetres.
    pub length_mm: f32,
}

impl From<&Seam> for SeamReport {
    fn from(seam: &Seam) -> Self {
        SeamReport {
            id: seam.id,
            patches: seam.patches,
            edges: seam.edges.len(),
            length_mm: seam.length_mm,
        }
    }
}

/// The model part of the report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ModelReport {
    /// The file read.
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// Points (a mesh's corners welded where bit-identical).
    pub points: usize,
    /// Triangles (0 for a point cloud).
    pub triangles: usize,
    /// The unit its coordinates were taken in.
    pub unit: Unit,
    /// Bounding box in millimetres.
    pub bbox_mm: BoxReport,
}

/// A bounding box with its size.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BoxReport {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
    /// Extent along x, y, z.
    pub size: Vec3,
}

/// The cover part of the report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CoverReport {
    /// Wrapping or draping.
    pub kind: CoverKind,
    /// Vertices of G (and C0).
    pub vertices: usize,
    /// Triangles of G (and C0).
    pub triangles: usize,
    /// Smallest triangle angle of G, degrees.
    pub min_angle_deg: f32,
    /// Share of G's triangles with all angles of at least 30 degrees.
    pub share_all_angles_30: f32,
    /// Mean edge length of G, millimetres.
    pub mean_edge_mm: f32,
    /// Edge length standard deviation over mean.
    pub edge_length_cv: f32,
    /// Two-sided distance between G and the convex hull, millimetres (sampled).
    pub max_hull_distance_mm: f32,
    /// The play C0 stands off G by, millimetres.
    pub play_mm: f32,
}

impl ModelReport {
    /// Describes a loaded model.
    pub fn new(path: &Path, model: &Model) -> Self {
        let bbox = model.bbox();
        ModelReport {
            path: path.to_path_buf(),
            format: model.format,
            points: model.points.len(),
            triangles: model.triangles.len(),
            unit: model.unit,
            bbox_mm: BoxReport {
                min: bbox.min,
                max: bbox.max,
                size: bbox.size(),
            },
        }
    }
}

impl CoverReport {
    /// Measures a built cover.
    pub fn new(geometry: &CoverGeometry, params: &CoverParams) -> Self {
        let g = &geometry.guide.mesh;
        let q = metrics::quality(g);
        CoverReport {
            kind: params.kind,
            vertices: g.positions.len(),
            triangles: g.faces.len(),
            min_angle_deg: q.min_angle_deg,
            share_all_angles_30: q.share_all_angles_30,
            mean_edge_mm: q.mean_edge_mm,
            edge_length_cv: q.edge_length_cv,
            max_hull_distance_mm: hull_distance(geometry),
            play_mm: params.play_mm,
        }
    }
}

/// The two-sided distance between G and the hull it resamples, sampled at a quarter edge length.
pub fn hull_distance(geometry: &CoverGeometry) -> f32 {
    let spacing = geometry.guide.target_edge / 4.0;
    let (Ok(hull), Ok(g)) = (
        Surface::new(&geometry.hull.mesh),
        Surface::new(&geometry.guide.mesh),
    ) else {
        return f32::NAN;
    };
    metrics::one_sided_distance(&geometry.guide.mesh, &hull, spacing).max(
        metrics::one_sided_distance(&geometry.hull.mesh, &g, spacing),
    )
}
