//! The printable pattern (paper 3.6): every flattened patch as a piece someone can cut and
//! sew. Each [`Piece`] has its stitch line (the flattened boundary), its cut line (the stitch
//! line offset outward by the seam allowance), its number, and along its boundary the runs of
//! each seam (numbered the same on both pieces that meet there, with match notches at the same
//! fractions of its length) and of hems (the cover's open border and the opening: not sewn).
//! [`layout`] places the pieces on a sheet of a given width; [`svg`] writes it at true scale.
//!
//! Pieces are shown right side up: the cover's outside faces the viewer.

pub mod dxf;
pub mod edit;
mod fold;
pub mod font;
pub mod grain;
pub mod layout;
pub mod nest;
pub mod pdf;
pub mod printed;
pub mod smooth;
pub mod svg;
pub mod tested;

use crate::flatten::{Patterns, extract_patch};
use crate::mesh::parry_bridge::{Surface, SurfaceError};
use crate::mesh::{TriMesh, sorted_edge};
use crate::segment::symmetry::{self, Mirror};
use crate::segment::{PatchId, Seam, SeamId};
use edit::OutlineEdit;
use fold::{Cut, fold};
use geo::{Buffer, Contains, InteriorPoint};
use glam::DVec2;
use grain::{GrainRule, GrainSetting};
pub use layout::{Layout, LayoutCache};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeSet, HashMap};

/// How the pattern is drawn and laid out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PatternOptions {
    /// Seam allowance: how far the cut line stands outside the stitch line (mm).
    pub seam_allowance_mm: f64,
    /// Width of the fabric (or paper) the pieces are laid out on (mm).
    pub sheet_width_mm: f64,
    /// Space between neighbouring cut lines (mm).
    pub gap_mm: f64,
    /// About how far apart the match notches along a seam are (mm of its 3D length).
    pub notch_spacing_mm: f64,
    /// Passes of outline smoothing (0: the stitch line follows the mesh edges exactly).
    pub smoothing: usize,
    /// Pieces placed by hand; the layout keeps them and fits the others around.
    pub placements: Vec<Placement>,
    /// Outline points moved or smoothed by hand, applied after the automatic smoothing.
    pub outline_edits: Vec<OutlineEdit>,
    /// How the fabric's grain lets the layout turn the pieces.
    pub grain: GrainRule,
    /// Pieces whose grain line was turned by hand from the default.
    pub grains: Vec<GrainSetting>,
    /// How long the nesting may search (seconds); 0 packs the bounding rectangles only.
    pub nest_seconds: f64,
    /// The nesting's seed: the same seed gives the same layout.
    pub nest_seed: u64,
    /// What the title block and the pieces say the pattern is (empty: the design's
    /// [`crate::project::Design::title`]).
    pub title: Title,
    /// Cut each mirror pair of patches across this plane from one piece, on fabric folded in
    /// half lengthwise: the piece is placed once, says "CUT 2 MIRRORED" and each seam's number
    /// on both copies, and the layout is half the fabric's width. `None`: every piece cut
    /// once from single fabric.
    pub fold_pairs: Option<Mirror>,
}

/// What a pattern is for, as its title block and its pieces name it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Title {
    /// The design's name (the model's, by default).
    pub name: String,
    /// The kind of cover ("wrapping" or "draping").
    pub kind: String,
}

impl Title {
    /// The title of a cover of `kind` for the model file `model` (its name without the
    /// extension; the demo camera's when there is none).
    pub fn of(model: Option<&std::path::Path>, kind: crate::cover::CoverKind) -> Title {
        let name = model
            .and_then(|m| m.file_stem())
            .map_or("demo camera".to_string(), |s| {
                s.to_string_lossy().replace(['_', '.'], " ")
            });
        let kind = match kind {
            crate::cover::CoverKind::Wrapping => "wrapping",
            crate::cover::CoverKind::Draping => "draping",
        };
        Title {
            name,
            kind: kind.to_string(),
        }
    }
}

/// A piece the user placed: the centre of its cut line's bounding box on the sheet, and its
/// turn (as [`Piece::turn`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// The piece's patch.
    pub patch: PatchId,
    /// Where its bounding box's centre goes (mm, sheet coordinates).
    pub centre: DVec2,
    /// Its turn from its own frame (the flattening's), counter-clockwise (radians).
    pub angle: f64,
}

impl Default for PatternOptions {
    fn default() -> Self {
        PatternOptions {
            seam_allowance_mm: 10.0,
            sheet_width_mm: 1400.0,
            gap_mm: 5.0,
            notch_spacing_mm: 60.0,
            smoothing: 8,
            placements: Vec::new(),
            outline_edits: Vec::new(),
            grain: GrainRule::Woven,
            grains: Vec::new(),
            nest_seconds: 2.0,
            nest_seed: 1,
            title: Title {
                name: String::new(),
                kind: String::new(),
            },
            fold_pairs: None,
        }
    }
}

/// What a run of a piece's boundary is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EdgeKind {
    /// Sewn to the piece across this seam.
    Seam(SeamId),
    /// Not sewn: the cover's open border or the opening.
    Hem,
}

/// A stretch of a piece's stitch line of one kind: stitch vertices `from` to `to` (wrapping).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// Seam or hem.
    pub kind: EdgeKind,
    /// First stitch-line vertex.
    pub from: usize,
    /// Last stitch-line vertex (after `from` going round, possibly past the end).
    pub to: usize,
    /// Its length on the pattern (mm).
    pub length_mm: f64,
}

/// A match mark: a short cut into the allowance, across the stitch line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Notch {
    /// Where it crosses the stitch line.
    pub at: DVec2,
    /// Its direction, outward across the stitch line (unit).
    pub outward: DVec2,
    /// The seam it belongs to.
    pub seam: SeamId,
}

/// A number or a line of text drawn on a piece.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Label {
    /// The text (digits and capitals, see [`font`]).
    pub text: String,
    /// Where its centre goes.
    pub at: DVec2,
    /// Its letter height (mm).
    pub height: f64,
    /// The seam it names, if it names one.
    pub seam: Option<SeamId>,
    /// What it says.
    #[serde(default)]
    pub kind: LabelKind,
}

/// What a label on a piece says.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LabelKind {
    /// The piece's number.
    #[default]
    PieceNumber,
    /// The design's name or the cut count.
    PieceText,
    /// A seam's number.
    SeamNumber,
    /// "H" on a hem.
    Hem,
}

/// One pattern piece, in sheet coordinates (mm, y up).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Piece {
    /// The patch it is cut for.
    pub patch: PatchId,
    /// The stitch line, counter-clockwise, one point per boundary vertex of the patch.
    pub stitch: Vec<DVec2>,
    /// The cover vertex of each stitch-line point.
    pub vertices: Vec<u32>,
    /// How far the layout turned the piece, counter-clockwise (radians).
    pub turn: f64,
    /// Where the layout then moved it (mm): a point of the piece's own frame is on the sheet
    /// at its turn by `turn` plus `shift`.
    pub shift: DVec2,
    /// The cut line, counter-clockwise.
    pub cut: Vec<DVec2>,
    /// The stitch line's runs of seams and hems, in order round it.
    pub runs: Vec<Run>,
    /// Match notches.
    pub notches: Vec<Notch>,
    /// The piece's number and its seams' numbers.
    pub labels: Vec<Label>,
    /// Its grain: the direction the fabric's lengthwise threads run on it (unit).
    pub grain: DVec2,
    /// The grain line drawn on it: an arrow inside the stitch line, along the grain.
    pub grain_line: [DVec2; 2],
}

/// How the two sides of one seam compare on the pattern.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeamMatch {
    /// The seam.
    pub id: SeamId,
    /// Its length on the piece of the smaller patch id (mm).
    pub length_a_mm: f64,
    /// Its length on the other piece (mm).
    pub length_b_mm: f64,
    /// |a - b| / max(a, b).
    pub mismatch: f64,
    /// The longer side must be eased in (mismatch over 1%).
    pub easing: bool,
}

/// The whole pattern, laid out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pattern {
    /// The pieces, in patch order.
    pub pieces: Vec<Piece>,
    /// The sheet used: the given width, and the length the layout needs (mm).
    pub sheet_mm: DVec2,
    /// Area of the cut pieces over the fabric's area used (both layers of folded fabric, a
    /// mirror pair's piece counted twice).
    pub utilisation: f64,
    /// Every seam's two sides.
    pub seams: Vec<SeamMatch>,
    /// The title block's lines, under the calibration square.
    pub title_block: Vec<String>,
    /// How the nesting went, where it ran (its sheet is the pattern's if it was shorter
    /// than the rectangles' skyline).
    pub nesting: Option<nest::Nested>,
    /// Whether mirror pairs are cut on folded fabric: asked for and found (the sheet is then
    /// one layer, half the fabric's width).
    #[serde(default)]
    pub folded: bool,
}

/// Why a pattern could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PatternError {
    /// A patch's boundary is not one loop.
    #[error("patch {0}: its boundary is not one loop")]
    Boundary(u32),
    /// A piece is wider than the sheet whichever way it is turned.
    #[error(
        "piece {patch} ({width:.0} x {height:.0} mm) does not fit a {sheet:.0} mm wide sheet: the pieces need one of {needed:.0} mm"
    )]
    TooWide {
        /// The patch.
        patch: u32,
        /// Its smaller extent with the allowance (mm).
        width: f64,
        /// Its larger extent (mm).
        height: f64,
        /// The sheet width (mm).
        sheet: f64,
        /// The narrowest sheet that takes every piece, margins included (mm, whole).
        needed: f64,
    },
    /// Options out of range.
    #[error("{0}")]
    Options(String),
    /// The cover has no surface to smooth the outlines on.
    #[error("the cover cannot be measured: {0}")]
    Surface(#[from] SurfaceError),
}

/// Side of the calibration square printed with every pattern (mm).
pub const CALIBRATION_MM: f64 = 50.0;

/// Letter height of the title block (mm).
const TITLE_MM: f64 = 5.0;
/// Spacing of the title block's lines (mm).
const TITLE_LINE_MM: f64 = 8.0;

/// Height of the strip above the pieces that holds the calibration square and, under it,
/// the title block (mm).
fn strip_mm(title_lines: usize) -> f64 {
    CALIBRATION_MM + 25.0 + title_lines as f64 * TITLE_LINE_MM
}

impl Pattern {
    /// Where its pieces lie, to lay the same pieces out again just so.
    pub fn layout(&self) -> Layout {
        Layout {
            sheet_mm: self.sheet_mm,
            places: self
                .pieces
                .iter()
                .map(|p| layout::Place {
                    patch: p.patch,
                    turn: p.turn,
                    shift: p.shift,
                })
                .collect(),
            nesting: self.nesting,
        }
    }

    /// The size of the whole drawing: the sheet, and the strip above it with the calibration
    /// square (mm).
    pub fn drawing_size(&self) -> DVec2 {
        self.sheet_mm + DVec2::new(0.0, strip_mm(self.title_block.len()))
    }

    /// The calibration square's corners, counter-clockwise, in the strip above the pieces.
    pub fn calibration_square(&self) -> [DVec2; 4] {
        let corner = DVec2::new(10.0, self.drawing_size().y - 10.0 - CALIBRATION_MM);
        [DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y].map(|c| corner + c * CALIBRATION_MM)
    }

    /// Where the calibration square's label goes, and its letter height.
    pub fn calibration_label(&self) -> (DVec2, f64) {
        let [a, _, c, _] = self.calibration_square();
        (DVec2::new(c.x + 30.0, 0.5 * (a.y + c.y)), 6.0)
    }

    /// The title block: each line, where its centre goes and its letter height, under the
    /// calibration square; the lettering shrinks to fit a sheet too narrow for its longest
    /// line.
    pub fn title_lettering(&self) -> Vec<(&str, DVec2, f64)> {
        let [a, ..] = self.calibration_square();
        let room = self.sheet_mm.x - 2.0 * a.x;
        let widest = self
            .title_block
            .iter()
            .map(|line| font::width(line, TITLE_MM))
            .fold(0.0, f64::max);
        let height = if widest > room && widest > 0.0 {
            TITLE_MM * room / widest
        } else {
            TITLE_MM
        };
        self.title_block
            .iter()
            .enumerate()
            .map(|(i, line)| {
                let width = font::width(line, height);
                let at = DVec2::new(a.x + 0.5 * width, a.y - (i as f64 + 1.0) * TITLE_LINE_MM);
                (line.as_str(), at, height)
            })
            .collect()
    }
}

/// What a drawn line is, for the style it is drawn in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ink {
    /// A cut line or the calibration square: solid.
    Cut,
    /// A stitch line along a seam: dashed.
    Seam,
    /// A stitch line along a hem: dash-dotted, in blue.
    Hem,
    /// A notch: solid.
    Notch,
    /// Lettering drawn with the stroke font.
    Lettering,
    /// A grain line with its arrowheads.
    Grain,
}

/// One line of the drawing, in sheet millimetres (y up).
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// Its style.
    pub ink: Ink,
    /// Its points.
    pub points: Vec<DVec2>,
    /// Whether it closes back to its first point.
    pub closed: bool,
    /// Its line width on paper (mm).
    pub width_mm: f64,
}

/// Line width of lettering `height` mm tall.
pub fn lettering_width(height: f64) -> f64 {
    (height * 0.08).max(0.25)
}

impl Pattern {
    /// Every line of the drawing, pieces first (cut line, stitch runs, notches, numbers),
    /// then the calibration square and its label: what the PDF and the window draw.
    pub fn marks(&self) -> Vec<Mark> {
        let mark = |ink, points: Vec<DVec2>, closed, width_mm| Mark {
            ink,
            points,
            closed,
            width_mm,
        };
        let letters = |text: &str, at: DVec2, height: f64| {
            font::strokes(text, at, height)
                .into_iter()
                .map(move |line| mark(Ink::Lettering, line, false, lettering_width(height)))
        };
        let mut marks = Vec::new();
        for piece in &self.pieces {
            marks.push(mark(Ink::Cut, piece.cut.clone(), true, 0.4));
            for run in &piece.runs {
                let ink = match run.kind {
                    EdgeKind::Seam(_) => Ink::Seam,
                    EdgeKind::Hem => Ink::Hem,
                };
                marks.push(mark(
                    ink,
                    run_points(&piece.stitch, run).collect(),
                    false,
                    0.3,
                ));
            }
            for notch in &piece.notches {
                marks.push(mark(Ink::Notch, notch.segment().to_vec(), false, 0.4));
            }
            for label in &piece.labels {
                marks.extend(letters(&label.text, label.at, label.height));
            }
            for line in grain_arrow(piece.grain_line) {
                marks.push(mark(Ink::Grain, line, false, 0.4));
            }
        }
        marks.push(mark(
            Ink::Cut,
            self.calibration_square().to_vec(),
            true,
            0.3,
        ));
        let (centre, height) = self.calibration_label();
        marks.extend(letters("50 MM", centre, height));
        for (line, at, height) in self.title_lettering() {
            marks.extend(letters(line, at, height));
        }
        marks
    }
}

/// A grain line as drawn: the line, and an arrowhead at either end.
pub fn grain_arrow([a, b]: [DVec2; 2]) -> [Vec<DVec2>; 3] {
    let along = (b - a).normalize_or_zero();
    let head = 0.08 * a.distance(b).min(80.0);
    let side = along.perp() * (0.5 * head);
    [
        vec![a, b],
        vec![a + along * head + side, a, a + along * head - side],
        vec![b - along * head + side, b, b - along * head - side],
    ]
}

impl Notch {
    /// The notch as a line: a little inside the stitch line to well into the allowance.
    pub fn segment(&self) -> [DVec2; 2] {
        [self.at - self.outward * 2.0, self.at + self.outward * 6.0]
    }
}

/// The longest time limit the nesting takes (an hour).
pub const MAX_NEST_SECONDS: f64 = 3600.0;

/// Mismatch past which a seam is marked for easing.
pub const EASING_MISMATCH: f64 = 0.01;

/// Makes the pattern of the cover `cover` (C0) cut into `patterns`' patches along `seams`,
/// with the `opening`'s edges (cover vertex pairs) left as hems, laid out by `options`.
pub fn build(
    cover: &TriMesh,
    patterns: &Patterns,
    seams: &[Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &PatternOptions,
) -> Result<Pattern, PatternError> {
    build_with_progress(cover, patterns, seams, opening, options, &mut |_, _| true)
}

/// [`build`], telling `progress` how the nesting goes (the fraction of its time used and the
/// best length so far, mm); the nesting stops early, keeping its best, when `progress`
/// returns false.
pub fn build_with_progress(
    cover: &TriMesh,
    patterns: &Patterns,
    seams: &[Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &PatternOptions,
    progress: &mut dyn FnMut(f64, f64) -> bool,
) -> Result<Pattern, PatternError> {
    build_placed(
        cover,
        patterns,
        seams,
        opening,
        options,
        Placing::Anew(progress),
    )
}

/// Makes a pattern with `make` on the sheet of `options`, and where a piece is wider than
/// that sheet, once more on the narrowest sheet that takes every piece, left in `options`: a
/// car's or a piano's pieces are wider than a roll of fabric, and the cutter joins widths.
pub fn on_a_wide_enough_sheet<T>(
    options: &mut PatternOptions,
    make: impl Fn(&PatternOptions) -> Result<T, PatternError>,
) -> Result<T, PatternError> {
    match make(options) {
        Err(PatternError::TooWide { needed, .. }) if needed > options.sheet_width_mm => {
            options.sheet_width_mm = needed;
            make(options)
        }
        made => made,
    }
}

/// [`build`] with every piece placed where it is in `like` instead of laid out anew: for the
/// pattern remade while an outline point is dragged, so nothing moves under the pointer.
pub fn build_in_place(
    cover: &TriMesh,
    patterns: &Patterns,
    seams: &[Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &PatternOptions,
    like: &Pattern,
) -> Result<Pattern, PatternError> {
    let like = Layout {
        nesting: None,
        ..like.layout()
    };
    build_placed(
        cover,
        patterns,
        seams,
        opening,
        options,
        Placing::Like(&like),
    )
}

/// How [`build_placed`] places the pieces.
pub enum Placing<'a> {
    /// Laid out anew, the nesting's progress told.
    Anew(&'a mut dyn FnMut(f64, f64) -> bool),
    /// Where they are in this layout.
    Like(&'a Layout),
    /// From the cache when it knows the layout, else anew (and the cache is told).
    Cached(&'a mut dyn LayoutCache),
}

/// [`build`], the pieces placed as `placing` says: laid out anew, where they lie in a layout
/// given, or from a cache of layouts (taken when the same pieces were laid out with the same
/// options before, else laid out anew and left there).
pub fn build_placed(
    cover: &TriMesh,
    patterns: &Patterns,
    seams: &[Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &PatternOptions,
    mut placing: Placing,
) -> Result<Pattern, PatternError> {
    if !(options.seam_allowance_mm >= 0.0
        && options.sheet_width_mm > 0.0
        && options.gap_mm >= 0.0
        && options.notch_spacing_mm > 0.0)
    {
        return Err(PatternError::Options(format!(
            "seam allowance {} mm, sheet width {} mm, gap {} mm and notch spacing {} mm must be positive",
            options.seam_allowance_mm,
            options.sheet_width_mm,
            options.gap_mm,
            options.notch_spacing_mm
        )));
    }
    if !(options.nest_seconds >= 0.0 && options.nest_seconds <= MAX_NEST_SECONDS) {
        return Err(PatternError::Options(format!(
            "the nesting's time limit must be 0 to {MAX_NEST_SECONDS} seconds, not {}",
            options.nest_seconds
        )));
    }
    let (mut pieces, uprights) = traced(cover, None, patterns, seams, opening, options)?;
    for piece in &mut pieces {
        piece.cut = cut_line(&piece.stitch, options.seam_allowance_mm);
    }
    let lengths_3d: HashMap<SeamId, f64> =
        seams.iter().map(|s| (s.id, s.length_mm as f64)).collect();
    for piece in &mut pieces {
        add_notches(piece, &lengths_3d, options);
    }
    // Folded only where there are pairs to fold.
    let pairs = options
        .fold_pairs
        .map(|mirror| symmetry::mirror_pairs(cover, &patterns.patches, seams, &mirror))
        .filter(|pairs| !pairs.patches.is_empty());
    // The seams as they will be sewn: a twin cut as its pair's mirror image.
    let matches = match &pairs {
        Some(pairs) => match_seams(&fold::as_cut(&pieces, pairs), seams),
        None => match_seams(&pieces, seams),
    };
    let (pieces, uprights, layout_options) = match &pairs {
        Some(pairs) => fold(pieces, uprights, pairs, options),
        None => (pieces, uprights, std::borrow::Cow::Borrowed(options)),
    };
    let mut pieces = pieces;
    // Only a cache needs the key (hashing every cut line would cost a drag frame for nothing).
    let key = matches!(placing, Placing::Cached(_))
        .then(|| layout::key(&pieces, &uprights, &layout_options));
    let known = match (&mut placing, key) {
        (Placing::Like(like), _) => Some(std::borrow::Cow::Borrowed(*like)),
        (Placing::Cached(cache), Some(key)) => cache
            .get(key)
            .filter(|known| known.fits(&pieces, layout_options.sheet_width_mm))
            .map(std::borrow::Cow::Owned),
        _ => None,
    };
    let laid_anew = known.is_none();
    let mut no_progress = |_, _| true;
    let progress: &mut dyn FnMut(f64, f64) -> bool = match &mut placing {
        Placing::Anew(progress) => *progress,
        _ => &mut no_progress,
    };
    let (sheet_mm, nesting) = match &known {
        Some(like) => (
            layout::keep(&mut pieces, like, options.gap_mm),
            like.nesting,
        ),
        None => match layout::lay_out(&mut pieces, &uprights, &layout_options, progress) {
            // A folded sheet needs twice the width the layout asks.
            Err(PatternError::TooWide {
                patch,
                width,
                height,
                needed,
                ..
            }) if pairs.is_some() => {
                return Err(PatternError::TooWide {
                    patch,
                    width,
                    height,
                    sheet: options.sheet_width_mm,
                    needed: 2.0 * needed,
                });
            }
            laid => laid?,
        },
    };
    let cuts: Vec<Cut> = pieces
        .iter()
        .map(|p| Cut::of(p.patch, pairs.as_ref()))
        .collect();
    for (piece, cut) in pieces.iter_mut().zip(&cuts) {
        add_labels(piece, &options.title, cut);
    }
    // On folded fabric both layers are used, and a pair's piece is cut twice.
    let cut_area: f64 = pieces
        .iter()
        .zip(&cuts)
        .map(|(p, cut)| cut.copies() * polygon_area(&p.cut))
        .sum();
    let layers = if pairs.is_some() { 2.0 } else { 1.0 };
    let utilisation = cut_area / (layers * sheet_mm.x * sheet_mm.y).max(f64::MIN_POSITIVE);
    mark_easing(&mut pieces, seams, &matches, pairs.as_ref());
    let opening_mm: f64 = opening
        .iter()
        .map(|&[a, b]| cover.positions[a as usize].distance(cover.positions[b as usize]) as f64)
        .sum();
    let title_block = title_block(&options.title, options, sheet_mm, &cuts, opening_mm);
    let pattern = Pattern {
        pieces,
        sheet_mm,
        utilisation,
        seams: matches,
        title_block,
        nesting,
        folded: pairs.is_some(),
    };
    if let (Placing::Cached(cache), Some(key), true) = (placing, key, laid_anew) {
        cache.put(key, &pattern.layout());
    }
    Ok(pattern)
}

/// The pieces' stitch lines as they will be cut, in each piece's own frame (the flattened
/// patch's, mirrored where the flattening mirrored the patch; not laid out): traced from the
/// patterns, smoothed, edited by hand, their runs measured. No cut lines, notches or labels.
/// What the cloth of the uncovering test is sewn from ([`printed::as_printed`]), so that the
/// test judges the pieces that will be cut (a twin of a folded pattern, cut as its pair's
/// mirror image, by its own outline: the same up to the mesh's resolution).
pub fn outlines(
    cover: &TriMesh,
    patterns: &Patterns,
    seams: &[Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &PatternOptions,
) -> Result<Vec<Piece>, PatternError> {
    traced(cover, None, patterns, seams, opening, options).map(|(pieces, _)| pieces)
}

/// [`outlines`], and each piece's upright angle (measured before the hand edits, so an edit
/// does not turn the piece in the layout); smoothed on `surface`, the cover's, where the
/// caller has it already (else made here when there is smoothing to do).
fn traced(
    cover: &TriMesh,
    surface: Option<&Surface>,
    patterns: &Patterns,
    seams: &[Seam],
    opening: &BTreeSet<[u32; 2]>,
    options: &PatternOptions,
) -> Result<(Vec<Piece>, Vec<f64>), PatternError> {
    let seam_of: HashMap<[u32; 2], &Seam> = seams
        .iter()
        .flat_map(|s| s.edges.iter().map(move |&[a, b]| (sorted_edge(a, b), s)))
        .collect();
    let mut pieces = Vec::with_capacity(patterns.patches.len());
    let mut on_patches = Vec::with_capacity(patterns.patches.len());
    for (patch, mesh, flat) in patterns.each() {
        let (_, global) = extract_patch(cover, patch);
        let uv = &flat.uv;
        let loop_ = boundary_loop(mesh).ok_or(PatternError::Boundary(patch.id.0))?;
        let mut kinds: Vec<EdgeKind> = (0..loop_.len())
            .map(|i| {
                let [a, b] = [loop_[i], loop_[(i + 1) % loop_.len()]];
                let edge = sorted_edge(global[a as usize], global[b as usize]);
                match seam_of.get(&edge) {
                    Some(seam) if !opening.contains(&edge) => EdgeKind::Seam(seam.id),
                    _ => EdgeKind::Hem,
                }
            })
            .collect();
        let mut stitch: Vec<DVec2> = loop_.iter().map(|&v| uv[v as usize]).collect();
        let mut vertices: Vec<u32> = loop_.iter().map(|&v| global[v as usize]).collect();
        let mut grain = grain::default_grain(mesh, uv);
        let mut local = loop_.clone();
        // The loop follows the faces' orientation: clockwise on the pattern means the
        // flattening mirrored the patch, and the piece would show its inside.
        let mirrored = signed_area(&stitch) < 0.0;
        if mirrored {
            stitch.iter_mut().for_each(|p| p.x = -p.x);
            grain.x = -grain.x;
        }
        if let Some(set) = options.grains.iter().find(|g| g.patch == patch.id) {
            grain = DVec2::from_angle(set.turn).rotate(grain);
        }
        // Start the loop where its kind changes, so no run wraps past the start; a seam all
        // round at its lowest cover point, so that both its sides hold the same point when it
        // is smoothed (a hem all round has one side, and starts where its loop does).
        let start = (0..kinds.len())
            .find(|&i| kinds[i] != kinds[(i + kinds.len() - 1) % kinds.len()])
            .or_else(|| {
                matches!(kinds.first(), Some(EdgeKind::Seam(_)))
                    .then(|| (0..vertices.len()).min_by_key(|&i| vertices[i]))
                    .flatten()
            })
            .unwrap_or(0);
        stitch.rotate_left(start);
        vertices.rotate_left(start);
        local.rotate_left(start);
        kinds.rotate_left(start);
        let piece = Piece {
            patch: patch.id,
            stitch,
            vertices,
            turn: 0.0,
            shift: DVec2::ZERO,
            cut: Vec::new(),
            runs: runs(&kinds),
            notches: Vec::new(),
            labels: Vec::new(),
            grain,
            grain_line: [DVec2::ZERO; 2],
        };
        pieces.push(piece);
        if options.smoothing > 0 {
            on_patches.push((
                smooth::OnPatch::new(cover, patch, mesh, &global, uv, mirrored),
                local,
            ));
        }
    }
    if options.smoothing > 0 {
        let made;
        let surface = match surface {
            Some(surface) => surface,
            None => {
                made = Surface::new(cover)?;
                &made
            }
        };
        smooth::smooth_pattern(&mut pieces, surface, &on_patches, options.smoothing);
    }
    let uprights: Vec<f64> = pieces
        .iter()
        .map(|p| layout::upright_angle(&p.stitch))
        .collect();
    edit::apply_edits(&mut pieces, &options.outline_edits);
    for piece in &mut pieces {
        for run in &mut piece.runs {
            run.length_mm = run_length(&piece.stitch, run);
        }
    }
    Ok((pieces, uprights))
}

/// The title block's lines: the design, its cover, the fabric it needs (width, how it is
/// folded for mirror pairs, and length rounded up to what a shop sells: 10 cm, or an eighth
/// of a yard), the seam allowance, the zipper to buy for an opening of `opening_mm` (none for
/// no opening) and the count of pieces, and how many to cut of each (`cuts`).
fn title_block(
    title: &Title,
    options: &PatternOptions,
    sheet: DVec2,
    cuts: &[Cut],
    opening_mm: f64,
) -> Vec<String> {
    let name = printable(if title.name.is_empty() {
        "cover"
    } else {
        &title.name
    });
    let kind = if title.kind.is_empty() {
        "COVER".to_string()
    } else {
        format!("{} COVER", printable(&title.kind))
    };
    let (fabric, count) = fold::fabric_lines(sheet.x, cuts);
    let mut lines = vec![name, kind];
    lines.extend(fabric);
    lines.extend([
        format!("LENGTH {}", to_buy(sheet.y).to_uppercase()),
        format!("SEAM ALLOWANCE {} MM", options.seam_allowance_mm),
    ]);
    if opening_mm > 0.0 {
        let zipper = crate::cloth::advisor::zipper_to_buy_cm(opening_mm as f32);
        lines.push(format!("ZIPPER {zipper} CM FOR {opening_mm:.0} MM OPEN"));
    }
    lines.push(count);
    lines
}

/// The fabric to buy for a length of `mm`: metres rounded up to 10 cm, and eighths of a yard
/// rounded up, as a shop sells it.
pub fn bought(mm: f64) -> (f64, u64) {
    let metres = (mm / 100.0 - 1e-9).ceil().max(1.0) / 10.0;
    let eighths = (mm / 914.4 * 8.0 - 1e-9).ceil().max(1.0) as u64;
    (metres, eighths)
}

/// [`bought`] as words: "0.4 m or 3/8 yd".
pub fn to_buy(mm: f64) -> String {
    let (metres, eighths) = bought(mm);
    // The eighths in lowest terms: 2/8 is a quarter.
    let (whole, part) = (eighths / 8, eighths % 8);
    let shift = part.trailing_zeros().min(3);
    let fraction = format!("{}/{}", part >> shift, 8 >> shift);
    let yards = match (whole, part) {
        (0, _) => fraction,
        (y, 0) => y.to_string(),
        (y, _) => format!("{y} {fraction}"),
    };
    format!("{metres:.1} m or {yards} yd")
}

/// `text` in the stroke font's capitals, characters it cannot draw as spaces.
fn printable(text: &str) -> String {
    text.chars()
        .map(|c| c.to_ascii_uppercase())
        .map(|c| {
            if font::can_draw(&c.to_string()) {
                c
            } else {
                ' '
            }
        })
        .collect::<String>()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// Marks the longer side of every seam that needs easing: its number reads "N EASE" (on a
/// folded pattern, a twin's side is marked on its pair's piece, at the seam it mirrors).
fn mark_easing(
    pieces: &mut [Piece],
    seams: &[Seam],
    matches: &[SeamMatch],
    pairs: Option<&symmetry::MirrorPairs>,
) {
    for (seam, m) in seams.iter().zip(matches) {
        if !m.easing {
            continue;
        }
        let longer = if m.length_a_mm >= m.length_b_mm {
            seam.patches[0]
        } else {
            seam.patches[1]
        };
        let (longer, id) =
            pairs.map_or((longer, seam.id), |p| fold::printed_as(p, longer, seam.id));
        let labels = pieces
            .iter_mut()
            .filter(|p| p.patch == longer)
            .flat_map(|p| p.labels.iter_mut())
            .filter(|l| l.seam == Some(id) && !l.text.ends_with(" EASE"));
        for label in labels {
            label.text.push_str(" EASE");
        }
    }
}

/// The boundary of a disk-shaped patch mesh as one loop of vertices, following its faces'
/// orientation; `None` unless there is exactly one loop.
pub fn boundary_loop(mesh: &TriMesh) -> Option<Vec<u32>> {
    let mut directed: HashMap<[u32; 2], usize> = HashMap::new();
    for face in &mesh.faces {
        for k in 0..3 {
            *directed.entry([face[k], face[(k + 1) % 3]]).or_default() += 1;
        }
    }
    let mut next: HashMap<u32, u32> = HashMap::new();
    for &[a, b] in directed.keys() {
        if !directed.contains_key(&[b, a]) && next.insert(a, b).is_some() {
            return None; // two boundary edges leave one vertex
        }
    }
    let start = *next.keys().min()?;
    let mut loop_ = vec![start];
    let mut v = next[&start];
    while v != start {
        loop_.push(v);
        v = *next.get(&v)?;
        if loop_.len() > next.len() {
            return None;
        }
    }
    (loop_.len() == next.len()).then_some(loop_)
}

/// Groups consecutive boundary edges of one kind into runs (lengths filled in later).
fn runs(kinds: &[EdgeKind]) -> Vec<Run> {
    let mut runs: Vec<Run> = Vec::new();
    for (i, &kind) in kinds.iter().enumerate() {
        match runs.last_mut() {
            Some(run) if run.kind == kind => run.to = i + 1,
            _ => runs.push(Run {
                kind,
                from: i,
                to: i + 1,
                length_mm: 0.0,
            }),
        }
    }
    runs
}

/// The points of a run, from its first vertex to its last.
pub fn run_points<'a>(stitch: &'a [DVec2], run: &Run) -> impl Iterator<Item = DVec2> + 'a {
    let n = stitch.len();
    (run.from..=run.to).map(move |i| stitch[i % n])
}

/// A run's length along the stitch line.
pub fn run_length(stitch: &[DVec2], run: &Run) -> f64 {
    let points: Vec<DVec2> = run_points(stitch, run).collect();
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// Twice the signed area of a closed polygon (positive counter-clockwise).
pub fn signed_area(polygon: &[DVec2]) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|i| polygon[i].perp_dot(polygon[(i + 1) % n]))
        .sum::<f64>()
        * 0.5
}

/// The area of a closed polygon.
pub fn polygon_area(polygon: &[DVec2]) -> f64 {
    signed_area(polygon).abs()
}

/// A closed polygon as geo's polygon (for its buffer, interior point and boolean operations).
pub fn to_geo(polygon: &[DVec2]) -> geo::Polygon<f64> {
    let ring: Vec<geo::Coord<f64>> = polygon
        .iter()
        .map(|p| geo::coord! { x: p.x, y: p.y })
        .collect();
    geo::Polygon::new(geo::LineString::new(ring), Vec::new())
}

/// The stitch line offset outward by `allowance` (rounded at convex corners), the outline of
/// the largest part, counter-clockwise.
fn cut_line(stitch: &[DVec2], allowance: f64) -> Vec<DVec2> {
    if allowance <= 0.0 {
        return stitch.to_vec();
    }
    let grown = to_geo(stitch).buffer(allowance);
    let largest = grown
        .0
        .iter()
        .max_by(|a, b| geo::Area::unsigned_area(*a).total_cmp(&geo::Area::unsigned_area(*b)));
    let Some(outline) = largest else {
        return stitch.to_vec();
    };
    let mut points: Vec<DVec2> = outline
        .exterior()
        .coords()
        .map(|c| DVec2::new(c.x, c.y))
        .collect();
    points.pop(); // geo closes the ring by repeating the first point
    if signed_area(&points) < 0.0 {
        points.reverse();
    }
    points
}

/// Notches along every seam run at the fractions k / (n + 1) of its length, n from the seam's
/// 3D length: both sides of a seam get the same number at the same fractions.
fn add_notches(piece: &mut Piece, lengths_3d: &HashMap<SeamId, f64>, options: &PatternOptions) {
    for run in &piece.runs {
        let EdgeKind::Seam(seam) = run.kind else {
            continue;
        };
        let length = lengths_3d.get(&seam).copied().unwrap_or(run.length_mm);
        let count = ((length / options.notch_spacing_mm).floor() as usize).max(1);
        let points: Vec<DVec2> = run_points(&piece.stitch, run).collect();
        for k in 1..=count {
            let target = run.length_mm * k as f64 / (count + 1) as f64;
            if let Some((at, along)) = point_at(&points, target) {
                // Counter-clockwise outline: outward is to the right of the direction.
                let outward = DVec2::new(along.y, -along.x);
                piece.notches.push(Notch { at, outward, seam });
            }
        }
    }
}

/// The point `distance` along a polyline, and the unit direction there.
fn point_at(points: &[DVec2], distance: f64) -> Option<(DVec2, DVec2)> {
    let mut left = distance;
    for w in points.windows(2) {
        let l = w[0].distance(w[1]);
        if l > 0.0 && left <= l {
            let along = (w[1] - w[0]) / l;
            return Some((w[0] + along * left, along));
        }
        left -= l;
    }
    let n = points.len();
    (n >= 2).then(|| {
        (
            points[n - 1],
            (points[n - 1] - points[n - 2]).normalize_or_zero(),
        )
    })
}

/// Letter height of a piece's number and of its seams' numbers (mm).
const PIECE_NUMBER_MM: f64 = 20.0;
const SEAM_NUMBER_MM: f64 = 6.0;

/// Letter height of the design's name and the cut count on a piece (mm).
const PIECE_TEXT_MM: f64 = 5.0;

/// The piece number inside the piece with the design's name and its cut count under it, the grain
/// line beside them, and each seam's number (and "H" on hems) just inside the stitch line at
/// the middle of its run.
fn add_labels(piece: &mut Piece, title: &Title, cut: &Cut) {
    let inside = to_geo(&piece.stitch)
        .interior_point()
        .map_or_else(|| centroid(&piece.stitch), |p| DVec2::new(p.x(), p.y()));
    // Smaller lettering on small or narrow pieces, so the numbers stay apart.
    let size = layout::extent(&piece.stitch).1;
    let number = PIECE_NUMBER_MM.min(0.25 * size.min_element());
    let text = PIECE_TEXT_MM.min(0.4 * number);
    let name = printable(&title.name);
    let lines: Vec<(String, f64)> = [
        (cut.piece_text(piece.patch), number),
        (name, text),
        (cut.text().to_string(), text),
    ]
    .into_iter()
    .filter(|(line, _)| !line.is_empty())
    .collect();
    let seam_labels: Vec<Label> = piece
        .runs
        .iter()
        .filter_map(|run| {
            let points: Vec<DVec2> = run_points(&piece.stitch, run).collect();
            let (at, along) = point_at(&points, 0.5 * run.length_mm)?;
            let inward = DVec2::new(-along.y, along.x);
            let (text, seam, kind) = match run.kind {
                EdgeKind::Seam(id) => (cut.seam_text(id), Some(id), LabelKind::SeamNumber),
                EdgeKind::Hem => ("H".to_string(), None, LabelKind::Hem),
            };
            // Lettering no longer than most of its run, so that a seam's number stays by it.
            let height = SEAM_NUMBER_MM
                .min(0.3 * depth(&piece.stitch, at, inward))
                .min(0.8 * run.length_mm / font::width(&text, 1.0).max(f64::MIN_POSITIVE));
            Some(Label {
                text,
                at: at + inward * (height * 1.2),
                height,
                seam,
                kind,
            })
        })
        .collect();
    // The name and the cut count under the number, or over it where they would run into a
    // seam's number (with room for "EASE" after it) or out of the piece.
    let (first, rest) = lines.split_first().expect("the number");
    let block: f64 = rest.iter().map(|(_, h)| 1.5 * *h).sum();
    let wide = rest
        .iter()
        .map(|(line, h)| font::width(line, *h))
        .fold(0.0, f64::max);
    let outline = to_geo(&piece.stitch);
    let fits = |top: f64| {
        let (low, high) = (
            DVec2::new(inside.x - 0.5 * wide, top - block),
            DVec2::new(inside.x + 0.5 * wide, top),
        );
        let corners = [
            low,
            DVec2::new(high.x, low.y),
            high,
            DVec2::new(low.x, high.y),
        ];
        corners
            .iter()
            .all(|c| outline.contains(&geo::point!(x: c.x, y: c.y)))
            && seam_labels.iter().all(|l| {
                let half = DVec2::new(
                    0.5 * font::width(&format!("{} EASE", l.text), l.height),
                    0.5 * l.height,
                );
                let (a, b) = (l.at - half, l.at + half);
                b.x < low.x || a.x > high.x || b.y < low.y || a.y > high.y
            })
    };
    let under = inside.y - 0.5 * number - 0.25 * text;
    let over = inside.y + 0.5 * number + 0.25 * text + block;
    let mut y = if !fits(under) && fits(over) {
        over
    } else {
        under
    };
    piece.labels.push(Label {
        text: first.0.clone(),
        at: inside,
        height: number,
        seam: None,
        kind: LabelKind::PieceNumber,
    });
    for (line, height) in rest {
        piece.labels.push(Label {
            text: line.clone(),
            at: DVec2::new(inside.x, y - 0.75 * height),
            height: *height,
            seam: None,
            kind: LabelKind::PieceText,
        });
        y -= 1.5 * height;
    }
    piece.grain_line = grain_line(piece, inside, number);
    piece.labels.extend(seam_labels);
}

/// The grain line of a piece: along its grain, beside the lettering centred on `inside`
/// (on the side with more room), through most of the piece there.
fn grain_line(piece: &Piece, inside: DVec2, number: f64) -> [DVec2; 2] {
    let along = piece.grain;
    let across = along.perp();
    let room = |side: DVec2| depth(&piece.stitch, inside, side);
    let side = if room(across) >= room(-across) {
        across
    } else {
        -across
    };
    // Clear of the lettering (its half width, about two numbers), but not past the middle of
    // the room on that side.
    let clear = (2.0 * number).min(0.5 * room(side));
    let through = inside + side * clear;
    let ahead = depth(&piece.stitch, through, along);
    let behind = depth(&piece.stitch, through, -along);
    if !(ahead.is_finite() && behind.is_finite()) {
        return [inside, inside];
    }
    let reach = 0.8 * (ahead + behind);
    let middle = through + along * (0.5 * (ahead - behind));
    [
        middle - along * (0.5 * reach),
        middle + along * (0.5 * reach),
    ]
}

/// How far a ray from `from` (on the outline) along `direction` runs inside the closed
/// polygon `outline` before it meets the outline again.
fn depth(outline: &[DVec2], from: DVec2, direction: DVec2) -> f64 {
    let n = outline.len();
    (0..n)
        .filter_map(|i| {
            let (a, b) = (outline[i], outline[(i + 1) % n]);
            let edge = b - a;
            let denominator = direction.perp_dot(edge);
            if denominator.abs() < 1e-12 {
                return None;
            }
            let t = (a - from).perp_dot(edge) / denominator;
            let u = (a - from).perp_dot(direction) / denominator;
            (t > 1e-6 && (0.0..=1.0).contains(&u)).then_some(t)
        })
        .fold(f64::INFINITY, f64::min)
}

fn centroid(points: &[DVec2]) -> DVec2 {
    points.iter().sum::<DVec2>() / points.len().max(1) as f64
}

/// Every seam's lengths on its two pieces.
fn match_seams(pieces: &[Piece], seams: &[Seam]) -> Vec<SeamMatch> {
    seams
        .iter()
        .map(|seam| {
            let side = |patch: PatchId| {
                pieces
                    .iter()
                    .filter(|p| p.patch == patch)
                    .flat_map(|p| &p.runs)
                    .filter(|r| r.kind == EdgeKind::Seam(seam.id))
                    .map(|r| r.length_mm)
                    .sum::<f64>()
            };
            let (a, b) = (side(seam.patches[0]), side(seam.patches[1]));
            let mismatch = (a - b).abs() / a.max(b).max(f64::MIN_POSITIVE);
            SeamMatch {
                id: seam.id,
                length_a_mm: a,
                length_b_mm: b,
                mismatch,
                easing: mismatch > EASING_MISMATCH,
            }
        })
        .collect()
}
