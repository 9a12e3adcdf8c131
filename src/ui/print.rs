//! The pattern view's "as printed" mode: the laid-out pattern of [`crate::pattern`] (cut and
//! stitch lines, hems, notches, numbers, the calibration square) on its sheet, its options
//! (seam allowance, sheet width with the widths fabric is sold in, smoothing, the fabric's
//! grain, how long to nest), the nesting's progress, pieces moved and turned by hand (drag,
//! R, as the grain allows), grain lines turned by hand (drag an end), outline points bent and
//! smoothed by hand (drag a stitch point, S), and export to SVG or tiled PDF or DXF.

use super::Workspace;
use super::nesting::Nesting;
use super::opening::OpeningPanel;
use crate::atomic::write_atomic;
use crate::flatten::{FlatPatch, Patterns};
use crate::pattern::Title;
use crate::pattern::dxf::to_dxf;
use crate::pattern::edit::{OutlineChange, add_edit};
use crate::pattern::grain::{GrainRule, GrainSetting, snap};
use crate::pattern::pdf::{Paper, tiles, to_pdf};
use crate::pattern::printed::{FloorCheck, TOO_SHORT, printed};
use crate::pattern::{
    Ink, Pattern, PatternOptions, Piece, Placement, build, build_in_place, on_a_wide_enough_sheet,
    to_geo,
};
use crate::pipeline::Own;
use crate::segment::PatchId;
use crate::segment::symmetry::Mirror;
use crate::sim::flattening::PatchPiece;
use bevy::prelude::*;
use bevy_egui::egui;
use geo::Contains;
use glam::DVec2;
use std::collections::BTreeSet;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::Arc;

/// The printed pattern's options, the last pattern made and the export state.
#[derive(Resource)]
pub struct PrintView {
    /// Show the pattern as it prints instead of the flattening's edge ratios.
    pub on: bool,
    /// How the pattern is drawn and laid out.
    pub options: PatternOptions,
    /// The file to export to (its extension picks SVG or PDF).
    pub path: String,
    /// The paper a PDF is tiled onto.
    pub paper: Paper,
    /// What the last export did.
    pub message: Option<String>,
    /// The piece being dragged.
    dragging: Option<PatchId>,
    /// The stitch-line point being dragged, or else the one under the pointer: its patch and
    /// cover vertex.
    point: Option<(PatchId, u32)>,
    /// Whether `point` is being dragged.
    bending: bool,
    /// While an outline point is dragged, the pattern as it was when the drag began: the
    /// pattern is remade with every piece where it is there, so nothing moves under the
    /// pointer (laid out anew when the drag ends).
    frozen: Option<Arc<Result<Pattern, String>>>,
    /// The pattern and what it was made from: (segmentation generation, pieces, opening,
    /// options), and whether it has been nested yet.
    cache: Option<(Key, Arc<Result<Pattern, String>>, bool)>,
    /// The nesting under way, and the pattern it nests.
    nesting: Option<(Key, Nesting)>,
    /// The piece whose grain line is being turned.
    steering: Option<PatchId>,
    /// The title the model gives (the options keep a name given instead).
    derived: Title,
    /// What the last successful export was made from.
    exported: Option<Key>,
    /// The pieces as they will be cut against the floor, and what they were made from
    /// (moving or turning a piece does not change them).
    floor_check: Option<(FloorKey, FloorCheck)>,
}

/// What the floor check is made from: the segmentation generation, the finished pieces, the
/// opening, the outlines and the floor.
type FloorKey = (u64, usize, BTreeSet<[u32; 2]>, Outlines, u64);

/// The pattern's smoothing passes and hand edits: what the printed outlines depend on.
pub type Outlines = (usize, Vec<crate::pattern::edit::OutlineEdit>);

/// The pattern options that print `outlines` (the rest, layout and labels, do not move a
/// stitch line).
pub fn printing(outlines: &Outlines) -> PatternOptions {
    PatternOptions {
        smoothing: outlines.0,
        outline_edits: outlines.1.clone(),
        ..PatternOptions::default()
    }
}

/// What a pattern is made from (the last: whether it keeps a frozen layout).
type Key = (u64, usize, BTreeSet<[u32; 2]>, PatternOptions, bool);

impl PrintView {
    /// The printed view, on or off, with the default options.
    pub fn new(on: bool) -> Self {
        PrintView {
            on,
            options: PatternOptions::default(),
            path: "pattern.pdf".into(),
            paper: Paper::A4,
            message: None,
            dragging: None,
            point: None,
            bending: false,
            frozen: None,
            cache: None,
            nesting: None,
            steering: None,
            derived: Title::default(),
            exported: None,
            floor_check: None,
        }
    }
}

impl PrintView {
    /// The pattern of the finished pieces, made again only when an input changed (shared, so
    /// a frame that draws it does not copy it).
    pub fn pattern(
        &mut self,
        workspace: &Workspace,
        done: &[(&PatchPiece, &FlatPatch)],
        opening: &OpeningPanel,
    ) -> Option<Arc<Result<Pattern, String>>> {
        // The pieces and the title block name the design after its model, unless the design
        // was named (`design --name`).
        let derived = Title::of(workspace.model_path.as_deref(), workspace.params.kind);
        if derived != self.derived {
            let title = &mut self.options.title;
            if title.name.is_empty() || title.name == self.derived.name {
                title.name.clone_from(&derived.name);
            }
            title.kind.clone_from(&derived.kind);
            self.derived = derived;
        }
        let mut key = self.key(workspace, done.len(), opening)?;
        key.4 = self.frozen.is_some();
        let (geometry, segmentation) = (
            workspace.geometry.as_ref()?,
            workspace.segmentation.as_ref()?,
        );
        let cover = &geometry.target;
        if let Some((k, job)) = &mut self.nesting
            && let Some(nested) = job.poll()
        {
            if let Some(cache) = &mut self.cache
                && cache.0 == *k
            {
                // A pattern that cannot be nested keeps its skyline.
                if nested.is_ok() {
                    cache.1 = Arc::new(nested);
                }
                cache.2 = true;
            }
            self.nesting = None;
        }
        let nest_now = self.dragging.is_none() && self.steering.is_none() && !self.bending;
        if let Some((k, made, nested)) = &self.cache
            && *k == key
        {
            let made = made.clone();
            if !*nested && nest_now && self.nesting.is_none() && made.is_ok() {
                self.nesting = self.start_nesting(workspace, done, opening, &key);
            }
            return Some(made);
        }
        let patches = segmentation.patches(cover);
        if done.is_empty() || done.len() != patches.len() {
            return None;
        }
        let patterns = Patterns {
            patches,
            meshes: done.iter().map(|(p, _)| p.mesh.clone()).collect(),
            flats: done.iter().map(|(_, f)| (*f).clone()).collect(),
        };
        let seams = &opening.seams;
        // The quick skyline now; the nesting follows in the background.
        let make = |options: &PatternOptions| {
            let quick = PatternOptions {
                nest_seconds: 0.0,
                ..options.clone()
            };
            match self.frozen.as_deref() {
                Some(Ok(like)) => build_in_place(cover, &patterns, seams, &key.2, &quick, like),
                _ => build(cover, &patterns, seams, &key.2, &quick),
            }
        };
        // As `design` does, a sheet narrower than the widest piece widens to it.
        let made = on_a_wide_enough_sheet(&mut self.options, make);
        key.3 = self.options.clone();
        let made = Arc::new(made.map_err(|e| e.to_string()));
        // Checked again only when the outlines could have moved, and not while an outline
        // point is dragged (every frame remakes the pattern then): once the drag ends.
        let floor = workspace.flatten.min_ratio;
        let floor_key = (
            key.0,
            key.1,
            key.2.clone(),
            self.outlines(),
            floor.to_bits(),
        );
        let stale = self
            .floor_check
            .as_ref()
            .is_none_or(|(k, _)| *k != floor_key);
        if stale && !self.bending {
            self.floor_check = printed(cover, &patterns, seams, &key.2, &self.options, floor)
                .ok()
                .map(|p| (floor_key, p.check));
        }
        let nested = self.frozen.is_some() || self.options.nest_seconds <= 0.0;
        self.cache = Some((key, made.clone(), nested));
        self.nesting = None;
        Some(made)
    }

    /// Starts nesting the pattern made for `key` (the options as they are now).
    fn start_nesting(
        &self,
        workspace: &Workspace,
        done: &[(&PatchPiece, &FlatPatch)],
        opening: &OpeningPanel,
        key: &Key,
    ) -> Option<(Key, Nesting)> {
        let cover = &workspace.geometry.as_ref()?.target;
        let patterns = Patterns {
            patches: workspace.segmentation.as_ref()?.patches(cover),
            meshes: done.iter().map(|(p, _)| p.mesh.clone()).collect(),
            flats: done.iter().map(|(_, f)| (*f).clone()).collect(),
        };
        let job = Nesting::start(
            cover.clone(),
            patterns,
            opening.seams.clone(),
            key.2.clone(),
            self.options.clone(),
        );
        Some((key.clone(), job))
    }

    /// The nesting under way: the share of it done and the best length so far (mm).
    pub fn nesting(&self) -> Option<(f32, f64)> {
        self.nesting.as_ref().map(|(_, job)| job.progress())
    }

    /// What the printed outlines depend on: the smoothing passes and the hand edits (the
    /// preview and the background test sew the pieces as printed).
    pub fn outlines(&self) -> Outlines {
        (self.options.smoothing, self.options.outline_edits.clone())
    }

    /// Whether an outline point or a piece is being dragged: the pattern then changes every
    /// frame, and the cloth is sewn anew only once the drag ends.
    pub fn editing(&self) -> bool {
        self.bending || self.dragging.is_some()
    }

    /// Ends the nesting under way with its best layout.
    pub fn stop_nesting(&self) {
        if let Some((_, job)) = &self.nesting {
            job.stop();
        }
    }

    /// What the pattern of `done` finished pieces would be made from now.
    fn key(&self, workspace: &Workspace, done: usize, opening: &OpeningPanel) -> Option<Key> {
        workspace.segmentation.as_ref()?;
        let cover = &workspace.geometry.as_ref()?.target;
        let edges = opening
            .opening(&cover.positions)
            .map(|o| o.edges)
            .unwrap_or_default();
        Some((
            workspace.segmentation_generation,
            done,
            edges,
            self.options.clone(),
            false,
        ))
    }

    /// The export step's condition: done if the last export holds the pattern as it would be
    /// made now (of `done` finished pieces), outdated if it holds an older one.
    pub fn export_condition(
        &self,
        workspace: &Workspace,
        done: usize,
        opening: &OpeningPanel,
    ) -> Own {
        match &self.exported {
            None => Own::Absent,
            Some(key) if Some(key) == self.key(workspace, done, opening).as_ref() => Own::Done,
            Some(_) => Own::Outdated,
        }
    }

    /// Edits by hand. A drag that starts on a stitch-line point (within `reach` mm) bends
    /// the outline there (an outline edit; the other side of its seam follows), S smooths the
    /// outline at the point under the pointer; a drag that starts elsewhere on a piece moves
    /// it (it becomes a placement the layout keeps), R turns the piece under the pointer by
    /// 15 degrees. `at` maps screen points to the sheet, `delta` is this frame's drag on the
    /// sheet. Returns whether the pattern took the drag (else the view pans).
    pub fn edit(&mut self, pattern: &Pattern, input: &PointerInput) -> bool {
        let response = input.response;
        if !self.bending {
            self.point = response
                .hover_pos()
                .and_then(|p| point_near(pattern, (input.at)(p), input.reach));
        }
        if response.drag_started() {
            // Where the button went down: a drag starts only some pixels further on.
            let pressed = response.ctx.input(|i| i.pointer.press_origin());
            let start = pressed
                .or(response.interact_pointer_pos())
                .map(|p| (input.at)(p));
            self.steering = start.and_then(|p| grain_end_near(pattern, p, input.reach));
            if self.steering.is_some() {
                // The pieces stay where they are while the grain line turns.
                self.frozen = self.cache.as_ref().map(|(_, made, _)| made.clone());
                return true;
            }
            self.point = start.and_then(|p| point_near(pattern, p, input.reach));
            self.bending = self.point.is_some();
            if self.bending {
                self.frozen = self.cache.as_ref().map(|(_, made, _)| made.clone());
            }
            self.dragging = if self.bending {
                None
            } else {
                start
                    .and_then(|p| piece_at(pattern, p))
                    .map(|piece| piece.patch)
            };
        }
        if response.drag_stopped() {
            if self.bending
                && let Some((patch, _)) = self.point
                && let Some(piece) = pattern.pieces.iter().find(|p| p.patch == patch)
            {
                // The piece bent stays where it is when the others are laid out anew.
                pin(&mut self.options.placements, piece);
            }
            self.dragging = None;
            self.bending = false;
            self.steering = None;
            self.frozen = None;
        }
        if let Some(patch) = self.steering {
            if response.dragged()
                && let Some(pointer) = response.interact_pointer_pos()
            {
                self.steer(pattern, patch, (input.at)(pointer));
            }
            return true;
        }
        if let Some((patch, vertex)) = self.point {
            let turn = pattern
                .pieces
                .iter()
                .find(|p| p.patch == patch)
                .map_or(0.0, |p| p.turn);
            let edits = &mut self.options.outline_edits;
            if self.bending && response.dragged() {
                // The sheet's drag in the piece's own frame, before the layout turned it.
                let by = DVec2::from_angle(-turn).rotate(input.delta);
                add_edit(edits, patch, vertex, OutlineChange::Move(by));
                return true;
            }
            if input.smooth {
                add_edit(edits, patch, vertex, OutlineChange::Smooth(SMOOTH_PASSES));
            }
        }
        // A nap fabric's pieces never turn: R does nothing there.
        let turns = self.options.grain != GrainRule::Nap;
        let target = if response.dragged() {
            self.dragging
        } else if input.rotate && turns {
            response
                .hover_pos()
                .and_then(|p| piece_at(pattern, (input.at)(p)))
                .map(|piece| piece.patch)
        } else {
            None
        };
        let Some(piece) = target.and_then(|t| pattern.pieces.iter().find(|p| p.patch == t)) else {
            return false;
        };
        let placements = &mut self.options.placements;
        let i = match placements.iter().position(|p| p.patch == piece.patch) {
            Some(i) => i,
            None => pin(placements, piece),
        };
        if response.dragged() {
            placements[i].centre += input.delta;
        }
        if input.rotate {
            // As the fabric's grain allows: a half turn for a woven, none for a nap.
            placements[i].angle += match self.options.grain {
                GrainRule::Free => 15f64.to_radians(),
                GrainRule::Woven => PI,
                GrainRule::Nap => 0.0,
            };
        }
        response.dragged()
    }

    /// Turns the grain of piece `patch` toward `at` (sheet mm) from the middle of its grain
    /// line, snapped to straight, bias or cross grain near them.
    fn steer(&mut self, pattern: &Pattern, patch: PatchId, at: DVec2) {
        let Some(piece) = pattern.pieces.iter().find(|p| p.patch == patch) else {
            return;
        };
        let [a, b] = piece.grain_line;
        let wanted = (at - 0.5 * (a + b)).normalize_or_zero();
        if wanted == DVec2::ZERO {
            return;
        }
        // A grain line has no head: turn it the shorter way to either end.
        let mut by = piece.grain.angle_to(wanted);
        if by > FRAC_PI_2 {
            by -= PI;
        } else if by < -FRAC_PI_2 {
            by += PI;
        }
        let grains = &mut self.options.grains;
        let now = grains
            .iter()
            .find(|g| g.patch == patch)
            .map_or(0.0, |g| g.turn);
        let turn = snap(now + by);
        grains.retain(|g| g.patch != patch);
        if turn != 0.0 {
            grains.push(GrainSetting { patch, turn });
        }
    }

    /// The stitch-line point under the pointer or being dragged, for drawing it.
    pub fn point(&self) -> Option<(PatchId, u32)> {
        self.point
    }

    /// Writes `pattern` to the chosen path, SVG, PDF or DXF by its extension (SVG for any
    /// other), atomically.
    fn export(&mut self, pattern: &Pattern) {
        let path = std::path::PathBuf::from(self.path.trim());
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let made = match extension.as_deref() {
            Some("pdf") => {
                let (across, down) = tiles(pattern.drawing_size(), self.paper);
                Ok((
                    to_pdf(pattern, self.paper),
                    format!("{} PDF pages", across * down),
                ))
            }
            Some("dxf") => to_dxf(pattern).map(|bytes| (bytes, "DXF".to_string())),
            _ => Ok((
                crate::pattern::svg::to_svg(pattern).into_bytes(),
                "SVG".to_string(),
            )),
        };
        self.message = Some(match made {
            Ok((bytes, what)) => match write_atomic(&path, &bytes) {
                Ok(()) => {
                    self.exported = self.cache.as_ref().map(|(key, _, _)| {
                        let (generation, done, edges, options, _) = key.clone();
                        (generation, done, edges, options, false)
                    });
                    format!("wrote {} ({what})", path.display())
                }
                Err(e) => format!("{}: cannot write: {e}", path.display()),
            },
            Err(e) => format!("{}: {e}", path.display()),
        });
    }
}

/// Laplacian passes of one press of S.
const SMOOTH_PASSES: usize = 4;

/// This frame's pointer over the printed pattern, for [`PrintView::edit`].
pub struct PointerInput<'a> {
    /// The canvas's response.
    pub response: &'a egui::Response,
    /// Maps a screen point to the sheet (mm).
    pub at: &'a dyn Fn(egui::Pos2) -> DVec2,
    /// This frame's drag on the sheet (mm).
    pub delta: DVec2,
    /// How near a stitch point the pointer must be to take it (mm).
    pub reach: f64,
    /// R was pressed: turn the piece under the pointer.
    pub rotate: bool,
    /// S was pressed: smooth the outline at the point under the pointer.
    pub smooth: bool,
}

/// Places `piece` by hand where it is (replacing an earlier placement); returns its index.
fn pin(placements: &mut Vec<Placement>, piece: &Piece) -> usize {
    placements.retain(|p| p.patch != piece.patch);
    let (min, size) = crate::pattern::layout::extent(&piece.cut);
    placements.push(Placement {
        patch: piece.patch,
        centre: min + 0.5 * size,
        angle: piece.turn,
    });
    placements.len() - 1
}

/// The piece one of whose grain line's ends is within `reach` of `p`.
fn grain_end_near(pattern: &Pattern, p: DVec2, reach: f64) -> Option<PatchId> {
    pattern
        .pieces
        .iter()
        .find(|piece| piece.grain_line.iter().any(|end| end.distance(p) < reach))
        .map(|piece| piece.patch)
}

/// The piece whose cut line holds `p`.
fn piece_at(pattern: &Pattern, p: DVec2) -> Option<&Piece> {
    pattern
        .pieces
        .iter()
        .find(|piece| to_geo(&piece.cut).contains(&geo::point!(x: p.x, y: p.y)))
}

/// The inner stitch-line point of a run (a corner does not bend) nearest `p` within `reach`:
/// its patch and cover vertex.
fn point_near(pattern: &Pattern, p: DVec2, reach: f64) -> Option<(PatchId, u32)> {
    let mut best = None;
    let mut nearest = reach;
    for piece in &pattern.pieces {
        let n = piece.stitch.len();
        for run in &piece.runs {
            for k in run.from + 1..run.to {
                let d = piece.stitch[k % n].distance(p);
                if d < nearest {
                    nearest = d;
                    best = Some((piece.patch, piece.vertices[k % n]));
                }
            }
        }
    }
    best
}

/// Where the stitch-line point of `patch` at cover vertex `vertex` is on the sheet.
pub fn point_position(pattern: &Pattern, (patch, vertex): (PatchId, u32)) -> Option<DVec2> {
    let piece = pattern.pieces.iter().find(|p| p.patch == patch)?;
    let i = piece.vertices.iter().position(|&v| v == vertex)?;
    Some(piece.stitch[i])
}

/// The fabric widths a shop sells, for the width presets (cm).
const FABRIC_WIDTHS_CM: [u16; 4] = [90, 110, 140, 150];

/// The options and export row above the printed pattern; `mirror` is the design's mirror plane
/// (symmetry on), across which mirror pairs can be cut on folded fabric.
pub fn print_header(
    ui: &mut egui::Ui,
    print: &mut PrintView,
    pattern: Option<&Pattern>,
    mirror: Option<Mirror>,
) {
    let mut options = print.options.clone();
    // Folding follows the design's plane, and ends with its symmetry.
    if options.fold_pairs.is_some() {
        options.fold_pairs = mirror;
    }
    ui.horizontal(|ui| {
        ui.add(
            egui::Slider::new(&mut options.seam_allowance_mm, 0.0..=30.0).text("allowance (mm)"),
        );
        // The range reaches the sheet a large object's pieces widened it to.
        let widest = options.sheet_width_mm.max(3000.0);
        ui.add(
            egui::Slider::new(&mut options.sheet_width_mm, 200.0..=widest)
                .logarithmic(true)
                .text("sheet width (mm)"),
        )
        .on_hover_text(
            "The fabric's width; a sheet narrower than the widest piece widens to it \
             (join widths of fabric to cut it)",
        );
        ui.add(egui::Slider::new(&mut options.smoothing, 0..=30).text("smoothing"));
    });
    ui.horizontal(|ui| {
        ui.label("Fabric");
        for cm in FABRIC_WIDTHS_CM {
            let mm = f64::from(cm) * 10.0;
            if ui
                .selectable_label(options.sheet_width_mm == mm, format!("{cm} cm"))
                .on_hover_text("A width fabric is sold in")
                .clicked()
            {
                options.sheet_width_mm = mm;
            }
        }
        egui::ComboBox::from_id_salt("grain")
            .selected_text(format!("grain: {}", options.grain.name()))
            .show_ui(ui, |ui| {
                for (name, rule) in GrainRule::ALL {
                    ui.selectable_value(&mut options.grain, rule, name);
                }
            })
            .response
            .on_hover_text(
                "woven: grain lines along the selvage, pieces either way up; nap: never turned \
                 (velvet, corduroy, one-way prints); free: any turn (felt, fleece). Drag a grain \
                 line's end to turn it (snaps to straight, bias, cross)",
            );
        ui.add(egui::Slider::new(&mut options.nest_seconds, 0.0..=20.0).text("nesting (s)"))
            .on_hover_text("How long the true-shape nesting may search; 0 packs rectangles only");
        let mut fold = options.fold_pairs.is_some();
        if ui
            .add_enabled(
                mirror.is_some(),
                egui::Checkbox::new(&mut fold, "fold pairs"),
            )
            .on_hover_text(
                "Cut each mirror pair from one piece (CUT 2 MIRRORED) on fabric folded in half \
                 lengthwise, laid out on half its width",
            )
            .on_disabled_hover_text("Mirror pairs need a mirror-symmetric design (Patches)")
            .changed()
        {
            options.fold_pairs = mirror.filter(|_| fold);
        }
    });
    if options != print.options {
        print.options = options;
    }
    if let Some((done, best)) = print.nesting() {
        ui.horizontal(|ui| {
            let text = if best > 0.0 {
                // The pieces' top, and the gap past them.
                format!("nesting… best {:.0} mm", best + print.options.gap_mm)
            } else {
                "nesting…".to_string()
            };
            ui.add(egui::ProgressBar::new(done).desired_width(160.0).text(text));
            if ui
                .button("Stop")
                .on_hover_text("Keep the best layout so far")
                .clicked()
            {
                print.stop_nesting();
            }
        });
    }
    ui.horizontal(|ui| {
        ui.label("Export to");
        ui.add(egui::TextEdit::singleline(&mut print.path).desired_width(220.0));
        egui::ComboBox::from_id_salt("paper")
            .selected_text(format!("{:?}", print.paper))
            .show_ui(ui, |ui| {
                for paper in [Paper::A4, Paper::Letter, Paper::None] {
                    ui.selectable_value(&mut print.paper, paper, format!("{paper:?}"));
                }
            });
        if ui
            .add_enabled(
                !print.options.placements.is_empty(),
                egui::Button::new("Lay out anew"),
            )
            .on_hover_text("Forget the pieces placed by hand")
            .clicked()
        {
            print.options.placements.clear();
        }
        if ui
            .add_enabled(
                !print.options.outline_edits.is_empty(),
                egui::Button::new("Reset outlines"),
            )
            .on_hover_text("Forget the outline points moved or smoothed by hand")
            .clicked()
        {
            print.options.outline_edits.clear();
        }
        let export = ui
            .add_enabled(pattern.is_some(), egui::Button::new("Export"))
            .on_hover_text("SVG, PDF or DXF, by the file's extension; PDF tiled onto the paper");
        if export.clicked()
            && let Some(pattern) = pattern
        {
            print.export(pattern);
        }
    });
    if let Some(pattern) = pattern {
        let eased = pattern.seams.iter().filter(|s| s.easing).count();
        ui.small(format!(
            "{:.0} × {:.0} mm sheet (buy {}), {:.0}% used · {eased} of {} seams to ease",
            pattern.sheet_mm.x,
            pattern.sheet_mm.y,
            crate::pattern::to_buy(pattern.sheet_mm.y),
            100.0 * pattern.utilisation,
            pattern.seams.len()
        ));
    }
    if let Some((_, check)) = &print.floor_check {
        for line in check.lines() {
            ui.colored_label(SHORT, format!("{line}: {TOO_SHORT}"))
                .on_hover_text(
                    "Below the floor: the stitch-line edges are drawn red (edges inside a \
                     piece are counted only); the uncovering test sews the pieces as they are",
                );
        }
    }
    if let Some(message) = &print.message {
        ui.small(message);
    }
}

/// The colour of what falls below the floor on the printed pattern.
const SHORT: egui::Color32 = egui::Color32::from_rgb(220, 40, 40);

/// Draws over the stitch lines, in red, every printed edge that falls below the floor.
pub fn draw_short_edges(
    painter: &egui::Painter,
    pattern: &Pattern,
    print: &PrintView,
    to_screen: impl Fn(DVec2) -> egui::Pos2,
) {
    let Some((_, check)) = &print.floor_check else {
        return;
    };
    for short in &check.short_edges {
        let Some(piece) = pattern.pieces.iter().find(|p| p.patch == short.patch) else {
            continue;
        };
        let n = piece.vertices.len();
        let along = (0..n).find(|&i| {
            crate::mesh::sorted_edge(piece.vertices[i], piece.vertices[(i + 1) % n])
                == short.vertices
        });
        if let Some(i) = along {
            let ends = [piece.stitch[i], piece.stitch[(i + 1) % n]].map(&to_screen);
            painter.line_segment(ends, egui::Stroke::new(3.0, SHORT));
        }
    }
}

/// Draws the printed pattern with `to_screen` mapping sheet millimetres to the canvas.
pub fn draw_printed(
    painter: &egui::Painter,
    pattern: &Pattern,
    zoom: f32,
    to_screen: impl Fn(DVec2) -> egui::Pos2,
) {
    let line = |points: &mut dyn Iterator<Item = DVec2>, closed: bool, stroke: egui::Stroke| {
        let mut points: Vec<egui::Pos2> = points.map(&to_screen).collect();
        if closed && let Some(&first) = points.first() {
            points.push(first);
        }
        painter.add(egui::Shape::line(points, stroke));
    };
    let paper = egui::Color32::from_gray(235);
    let [a, b] = [DVec2::ZERO, pattern.drawing_size()].map(&to_screen);
    painter.rect_filled(egui::Rect::from_two_pos(a, b), 0.0, paper);
    for mark in pattern.marks() {
        let colour = match mark.ink {
            Ink::Cut | Ink::Notch | Ink::Lettering => egui::Color32::from_gray(20),
            Ink::Grain => egui::Color32::from_rgb(150, 60, 20),
            Ink::Seam => egui::Color32::from_gray(120),
            Ink::Hem => egui::Color32::from_rgb(30, 95, 190),
        };
        let width = (mark.width_mm as f32 * zoom).clamp(0.5, 2.0);
        line(
            &mut mark.points.into_iter(),
            mark.closed,
            egui::Stroke::new(width, colour),
        );
    }
}

/// Marks the outline points edited by hand (small dots) and the point under the pointer or
/// being dragged (a ring).
pub fn draw_edits(
    painter: &egui::Painter,
    pattern: &Pattern,
    print: &PrintView,
    to_screen: impl Fn(DVec2) -> egui::Pos2,
) {
    let ink = egui::Color32::from_rgb(200, 60, 140);
    for edit in &print.options.outline_edits {
        if let Some(p) = point_position(pattern, (edit.patch, edit.vertex)) {
            painter.circle_filled(to_screen(p), 2.5, ink);
        }
    }
    if let Some(p) = print
        .point()
        .and_then(|point| point_position(pattern, point))
    {
        painter.circle_stroke(to_screen(p), 6.0, egui::Stroke::new(2.0, ink));
    }
}
