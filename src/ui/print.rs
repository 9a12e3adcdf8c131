//! The pattern view's "as printed" mode: the laid-out pattern of [`crate::pattern`] (cut and
//! stitch lines, hems, notches, numbers, the calibration square) on its sheet, its options
//! (seam allowance, sheet width, smoothing), pieces moved and turned by hand (drag, R), and
//! export to SVG or tiled PDF.

use super::Workspace;
use super::opening::OpeningPanel;
use crate::atomic::write_atomic;
use crate::flatten::{FlatPatch, Patterns};
use crate::pattern::pdf::{Paper, tiles, to_pdf};
use crate::pattern::{Ink, Pattern, PatternOptions, Placement, build, to_geo};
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
    dragging: Option<crate::segment::PatchId>,
    /// The pattern and what it was made from: (segmentation generation, pieces, opening,
    /// options).
    cache: Option<(Key, Arc<Result<Pattern, String>>)>,
}

/// What a pattern is made from.
type Key = (u64, usize, BTreeSet<[u32; 2]>, PatternOptions);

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
            cache: None,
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
        let (geometry, segmentation) = (
            workspace.geometry.as_ref()?,
            workspace.segmentation.as_ref()?,
        );
        let cover = &geometry.target;
        let edges = opening
            .opening(&cover.positions)
            .map(|o| o.edges)
            .unwrap_or_default();
        let key: Key = (
            workspace.segmentation_generation,
            done.len(),
            edges,
            self.options.clone(),
        );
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
        let made = Arc::new(
            build(cover, &patterns, &opening.seams, &key.2, &self.options)
                .map_err(|e| e.to_string()),
        );
        self.cache = Some((key, made.clone()));
        Some(made)
    }

    /// Moves pieces by hand: a drag that starts on a piece moves it (it becomes a placement
    /// the layout keeps), R turns the piece under the pointer by 15 degrees. `at` maps screen
    /// points to the sheet, `delta` is this frame's drag on the sheet. Returns whether a piece
    /// took the drag.
    pub fn drag(
        &mut self,
        pattern: &Pattern,
        response: &egui::Response,
        at: impl Fn(egui::Pos2) -> DVec2,
        delta: DVec2,
        rotate: bool,
    ) -> bool {
        let under = |p: Option<egui::Pos2>| {
            let p = at(p?);
            pattern
                .pieces
                .iter()
                .find(|piece| to_geo(&piece.cut).contains(&geo::point!(x: p.x, y: p.y)))
                .map(|piece| (piece.patch, piece))
        };
        if response.drag_started() {
            self.dragging = under(response.interact_pointer_pos()).map(|(patch, _)| patch);
        }
        if response.drag_stopped() {
            self.dragging = None;
        }
        let target = if response.dragged() {
            self.dragging
        } else if rotate {
            under(response.hover_pos()).map(|(patch, _)| patch)
        } else {
            None
        };
        let Some(patch) = target else {
            return false;
        };
        let Some(piece) = pattern.pieces.iter().find(|p| p.patch == patch) else {
            return false;
        };
        let placements = &mut self.options.placements;
        let i = match placements.iter().position(|p| p.patch == patch) {
            Some(i) => i,
            None => {
                let (min, size) = crate::pattern::layout::extent(&piece.cut);
                placements.push(Placement {
                    patch,
                    centre: min + 0.5 * size,
                    angle: 0.0,
                });
                placements.len() - 1
            }
        };
        if response.dragged() {
            placements[i].centre += delta;
        }
        if rotate {
            placements[i].angle += 15f64.to_radians();
        }
        response.dragged()
    }

    /// Writes `pattern` to the chosen path, SVG or PDF by its extension, atomically.
    fn export(&mut self, pattern: &Pattern) {
        let path = std::path::PathBuf::from(self.path.trim());
        let pdf = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("pdf"));
        let (bytes, what) = if pdf {
            let (across, down) = tiles(pattern.drawing_size(), self.paper);
            (
                to_pdf(pattern, self.paper),
                format!("{} PDF pages", across * down),
            )
        } else {
            (
                crate::pattern::svg::to_svg(pattern).into_bytes(),
                "SVG".to_string(),
            )
        };
        self.message = Some(match write_atomic(&path, &bytes) {
            Ok(()) => format!("wrote {} ({what})", path.display()),
            Err(e) => format!("{}: cannot write: {e}", path.display()),
        });
    }
}

/// The options and export row above the printed pattern.
pub fn print_header(ui: &mut egui::Ui, print: &mut PrintView, pattern: Option<&Pattern>) {
    let mut options = print.options.clone();
    ui.horizontal(|ui| {
        ui.add(
            egui::Slider::new(&mut options.seam_allowance_mm, 0.0..=30.0).text("allowance (mm)"),
        );
        ui.add(
            egui::Slider::new(&mut options.sheet_width_mm, 200.0..=3000.0)
                .logarithmic(true)
                .text("sheet width (mm)"),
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
        let export = ui
            .add_enabled(pattern.is_some(), egui::Button::new("Export"))
            .on_hover_text("SVG or PDF, by the file's extension; PDF tiled onto the paper");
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
