//! The pattern view's "as printed" mode: the laid-out pattern of [`crate::pattern`] (cut and
//! stitch lines, hems, notches, numbers, the calibration square) on its sheet, its options
//! (seam allowance, sheet width, smoothing), pieces moved and turned by hand (drag, R),
//! outline points bent and smoothed by hand (drag a stitch point, S), and export to SVG or
//! tiled PDF or DXF.

use super::Workspace;
use super::opening::OpeningPanel;
use crate::atomic::write_atomic;
use crate::flatten::{FlatPatch, Patterns};
use crate::pattern::dxf::to_dxf;
use crate::pattern::edit::{OutlineChange, add_edit};
use crate::pattern::pdf::{Paper, tiles, to_pdf};
use crate::pattern::{
    Ink, Pattern, PatternOptions, Piece, Placement, build, build_in_place, on_a_wide_enough_sheet,
    to_geo,
};
use crate::pipeline::Own;
use crate::segment::PatchId;
use crate::sim::flattening::PatchPiece;
use bevy::prelude::*;
use bevy_egui::egui;
use geo::Contains;
use glam::DVec2;
use std::collections::BTreeSet;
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
    /// options).
    cache: Option<(Key, Arc<Result<Pattern, String>>)>,
    /// What the last successful export was made from.
    exported: Option<Key>,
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
            exported: None,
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
        let mut key = self.key(workspace, done.len(), opening)?;
        key.4 = self.frozen.is_some();
        let (geometry, segmentation) = (
            workspace.geometry.as_ref()?,
            workspace.segmentation.as_ref()?,
        );
        let cover = &geometry.target;
        if let Some((k, made)) = &self.cache
            && *k == key
        {
            return Some(made.clone());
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
        let make = |options: &PatternOptions| match self.frozen.as_deref() {
            Some(Ok(like)) => build_in_place(cover, &patterns, seams, &key.2, options, like),
            _ => build(cover, &patterns, seams, &key.2, options),
        };
        // As `design` does, a sheet narrower than the widest piece widens to it.
        let made = on_a_wide_enough_sheet(&mut self.options, make);
        key.3 = self.options.clone();
        let made = Arc::new(made.map_err(|e| e.to_string()));
        self.cache = Some((key, made.clone()));
        Some(made)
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
            self.point = start.and_then(|p| point_near(pattern, p, input.reach));
            self.bending = self.point.is_some();
            if self.bending {
                self.frozen = self.cache.as_ref().map(|(_, made)| made.clone());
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
            self.frozen = None;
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
        let target = if response.dragged() {
            self.dragging
        } else if input.rotate {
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
            placements[i].angle += 15f64.to_radians();
        }
        response.dragged()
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
                    self.exported = self.cache.as_ref().map(|(key, _)| {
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

/// The options and export row above the printed pattern.
pub fn print_header(ui: &mut egui::Ui, print: &mut PrintView, pattern: Option<&Pattern>) {
    let mut options = print.options.clone();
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
    if options != print.options {
        print.options = options;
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
            "{:.0} × {:.0} mm sheet, {:.0}% used · {eased} of {} seams to ease",
            pattern.sheet_mm.x,
            pattern.sheet_mm.y,
            100.0 * pattern.utilisation,
            pattern.seams.len()
        ));
    }
    if let Some(message) = &print.message {
        ui.small(message);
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
