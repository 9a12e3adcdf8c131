//! The 2D pattern view: every flattened patch laid out side by side, edges coloured by their
//! 2D/3D length ratio (shortened red, true length white, stretched blue), patch numbers, a
//! progress line while flattening runs, and the convergence plot (shortened edges per
//! refinement iteration, paper Figure 11). Drag to pan, wheel to zoom, "Fit" to see it all.
//! "as printed" shows the laid-out pattern instead, with its options and export
//! ([`super::print`]).
//!
//! [`sync_patches`] keeps one patch entity per patch of the current segmentation (see
//! [`crate::sim::flattening`]); the flattening itself runs in background tasks.

use super::Workspace;
use super::opening::OpeningPanel;
use super::print::{
    PointerInput, PrintView, draw_edits, draw_printed, draw_short_edges, print_header,
};
use super::scene::patch_colour;
use crate::flatten::{FlatPatch, FlattenOptions};
use crate::sim::flattening::{
    FlattenFailed, FlattenFinished, FlattenRequest, FlattenTask, Flattened, PatchPiece,
    spawn_patches,
};
use bevy::prelude::*;
use bevy_egui::{EguiContexts, egui};
use glam::DVec2;

/// The pattern view's state.
#[derive(Resource, Clone, Debug)]
pub struct PatternView {
    /// Whether the view is open.
    pub open: bool,
    /// Screen pixels per millimetre.
    zoom: f32,
    /// Screen offset of the layout's origin from the canvas centre, in pixels.
    pan: egui::Vec2,
    /// Fit the layout into the canvas on the next frame.
    fit: bool,
    /// How many patches were too curved when the panel last looked: the Pattern section opens
    /// when that number changes to more, so the user sees the notice and Split.
    pub curved_seen: usize,
}

impl PatternView {
    /// A view fitted to the pattern, open or closed.
    pub fn new(open: bool) -> Self {
        PatternView {
            open,
            zoom: 1.0,
            pan: egui::Vec2::ZERO,
            fit: true,
            curved_seen: 0,
        }
    }
}

/// Which segmentation and options the patch entities were made for.
#[derive(Resource, Default)]
pub struct PatchSync {
    /// The segmentation generation the entities were made for.
    pub generation: Option<u64>,
    options: Option<FlattenOptions>,
}

/// Respawns the patch entities when the segmentation changes and re-requests flattening when
/// the flatten options change.
pub fn sync_patches(
    mut commands: Commands,
    workspace: Res<Workspace>,
    mut sync: ResMut<PatchSync>,
    pieces: Query<Entity, With<PatchPiece>>,
    mut view: ResMut<PatternView>,
) {
    let generation = workspace.segmentation_generation;
    let options = workspace.flatten;
    if sync.generation != Some(generation) {
        pieces.iter().for_each(|e| commands.entity(e).despawn());
        if let (Some(segmentation), Some(geometry)) = (&workspace.segmentation, &workspace.geometry)
        {
            spawn_patches(&mut commands, &geometry.target, segmentation, options);
            view.fit = true;
        }
        sync.generation = Some(generation);
        sync.options = Some(options);
    } else if sync.options != Some(options) {
        for entity in &pieces {
            commands.entity(entity).insert(FlattenRequest(options));
        }
        sync.options = Some(options);
    }
}

/// Puts flattening errors where the user sees them.
pub fn report_failures(
    mut finished: MessageReader<FlattenFinished>,
    mut workspace: ResMut<Workspace>,
) {
    for message in finished.read() {
        if let Some(error) = &message.error {
            workspace.error = Some(format!("patch {}: {error}", message.patch.0));
        }
    }
}

/// What the panel shows of the flattening: per patch, its result if any.
pub struct FlattenStatus<'a> {
    /// Patches with a pattern, by patch id.
    pub done: Vec<(&'a PatchPiece, &'a FlatPatch)>,
    /// Patches still being flattened.
    pub running: usize,
    /// Patches that failed, with the reason.
    pub failed: Vec<(&'a PatchPiece, &'a str)>,
    /// Those of them whose pattern would fold over itself (too curved: cutting helps).
    pub folded: Vec<&'a PatchPiece>,
}

impl FlattenStatus<'_> {
    /// How many patches are too curved: finished patterns past the stretch limit, and
    /// patterns refused as folding over themselves.
    pub fn too_curved(&self) -> usize {
        let stretched = self.done.iter().filter(|(_, f)| f.report.too_curved());
        stretched.count() + self.folded.len()
    }

    /// The smallest 2D/3D edge ratio over the finished patterns (infinite when there are none).
    pub fn shortest_ratio(&self) -> f64 {
        self.done
            .iter()
            .map(|(_, f)| f.report.min_ratio)
            .fold(f64::INFINITY, f64::min)
    }
}

/// Patch entities with their flattening state, for the panel and the view.
pub type PieceQuery<'w, 's> = Query<
    'w,
    's,
    (
        &'static PatchPiece,
        Option<&'static Flattened>,
        Option<&'static FlattenFailed>,
        Has<FlattenTask>,
        Has<FlattenRequest>,
    ),
>;

/// Gathers the flattening state of all patch entities, ordered by patch id.
pub fn status<'a>(pieces: &'a PieceQuery) -> FlattenStatus<'a> {
    let mut status = FlattenStatus {
        done: Vec::new(),
        running: 0,
        failed: Vec::new(),
        folded: Vec::new(),
    };
    for (piece, flat, failed, task, request) in pieces {
        if task || request {
            status.running += 1;
        } else if let Some(flat) = flat {
            status.done.push((piece, &flat.0));
        } else if let Some(failed) = failed {
            status.failed.push((piece, &failed.reason));
            if failed.folded {
                status.folded.push(piece);
            }
        }
    }
    status.done.sort_by_key(|(p, _)| p.patch);
    status
}

/// Draws the pattern window when it is open.
pub fn pattern_window(
    mut contexts: EguiContexts,
    mut view: ResMut<PatternView>,
    mut print: ResMut<PrintView>,
    opening: Res<OpeningPanel>,
    workspace: Res<Workspace>,
    pieces: PieceQuery,
) -> Result {
    if !view.open {
        return Ok(());
    }
    let ctx = contexts.ctx_mut()?;
    let status = status(&pieces);
    let mut open = true;
    let screen = ctx.content_rect();
    egui::Window::new("Pattern")
        .open(&mut open)
        .default_pos(egui::pos2(screen.width() * 0.3, 10.0))
        .default_size(egui::vec2(screen.width() * 0.66, screen.height() * 0.85))
        .resizable(true)
        .show(ctx, |ui| {
            header(
                ui,
                &mut view,
                &mut print.on,
                &status,
                workspace.flatten.min_ratio,
            );
            if print.on {
                let made = print.pattern(&workspace, &status.done, &opening);
                let pattern = made.as_deref().and_then(|m| m.as_ref().ok());
                print_header(ui, &mut print, pattern, workspace.mirror);
                let size = egui::vec2(ui.available_width(), ui.available_height().max(120.0));
                match made.as_deref() {
                    Some(Ok(pattern)) => {
                        let typing = ui.ctx().text_edit_focused();
                        let key = |k| !typing && ui.input(|i| i.key_pressed(k));
                        let (rotate, smooth) = (key(egui::Key::R), key(egui::Key::S));
                        let grab = |response: &egui::Response, screen: ToScreen| {
                            let delta = response.drag_delta() / screen.zoom;
                            let input = PointerInput {
                                response,
                                at: &|p| screen.invert(p),
                                delta: DVec2::new(f64::from(delta.x), -f64::from(delta.y)),
                                reach: f64::from(8.0 / screen.zoom),
                                rotate,
                                smooth,
                            };
                            print.edit(pattern, &input)
                        };
                        let (painter, _, screen, _) =
                            navigate_with(ui, &mut view, size, pattern.drawing_size(), true, grab);
                        draw_printed(&painter, pattern, screen.zoom, |p| screen.apply(p));
                        draw_short_edges(&painter, pattern, &print, |p| screen.apply(p));
                        draw_edits(&painter, pattern, &print, |p| screen.apply(p));
                    }
                    Some(Err(error)) => {
                        let (painter, rect, _) = navigate(ui, &mut view, size, DVec2::ONE, false);
                        placeholder(&painter, rect, error);
                    }
                    None => {
                        let (painter, rect, _) = navigate(ui, &mut view, size, DVec2::ONE, false);
                        placeholder(&painter, rect, "waiting for every patch's pattern");
                    }
                }
                return;
            }
            let plot_height = 120.0;
            let canvas_size = egui::vec2(
                ui.available_width(),
                (ui.available_height() - plot_height - 8.0).max(120.0),
            );
            let pieces = layout(&status.done);
            canvas(
                ui,
                &mut view,
                &pieces,
                canvas_size,
                workspace.flatten.min_ratio,
                status.running == 0,
            );
            convergence_plot(ui, &status.done, plot_height);
        });
    view.open = open;
    Ok(())
}

fn header(
    ui: &mut egui::Ui,
    view: &mut PatternView,
    printed: &mut bool,
    status: &FlattenStatus,
    floor: f64,
) {
    ui.horizontal(|ui| {
        if ui
            .checkbox(printed, "as printed")
            .on_hover_text("The pieces laid out as they print: cut lines, seam numbers, notches")
            .changed()
        {
            view.fit = true;
        }
        let total = status.done.len() + status.running + status.failed.len();
        if status.running > 0 {
            ui.spinner();
            ui.label(format!("flattening… {} of {total} done", status.done.len()));
        } else {
            let worst = status.shortest_ratio();
            if worst.is_finite() {
                ui.label(format!(
                    "{} patches · shortest 2D edge {:.3} × its 3D length (floor {floor})",
                    status.done.len(),
                    worst
                ));
            }
        }
        if ui.button("Fit").clicked() {
            view.fit = true;
        }
    });
    ui.horizontal(|ui| {
        if !*printed {
            ui.small("edge 2D / 3D:");
            for (label, ratio) in [("0.95", 0.95), ("1.00", 1.0), ("1.05", 1.05)] {
                ui.colored_label(ratio_colour(ratio), "■");
                ui.small(label);
            }
            ui.small("·");
        }
        if *printed {
            ui.small("drag a piece: move · R: turn it · drag elsewhere: pan · wheel: zoom");
            ui.small("drag a stitch point: bend (the seam's other side follows) · S: smooth there");
        } else {
            ui.small("drag: pan · wheel: zoom");
        }
    });
}

/// A piece placed on the sheet: its pattern moved by `offset` (millimetres).
struct Placed<'a> {
    piece: &'a PatchPiece,
    flat: &'a FlatPatch,
    offset: DVec2,
}

/// Shelf layout: pieces left to right in rows about as wide as the square root of their total
/// bounding-box area times 1.5, 10 mm apart. (The printable layout is the pattern stage's.)
fn layout<'a>(done: &[(&'a PatchPiece, &'a FlatPatch)]) -> Vec<Placed<'a>> {
    let gap = 10.0;
    let sizes: Vec<DVec2> = done
        .iter()
        .map(|(_, f)| f.uv.iter().fold(DVec2::ZERO, |m, p| m.max(*p)))
        .collect();
    let area: f64 = sizes.iter().map(|s| (s.x + gap) * (s.y + gap)).sum();
    let row_width = 1.5 * area.sqrt();
    let (mut x, mut y, mut row_height) = (0.0, 0.0, 0.0f64);
    done.iter()
        .zip(&sizes)
        .map(|(&(piece, flat), size)| {
            if x > 0.0 && x + size.x > row_width {
                (x, y, row_height) = (0.0, y + row_height + gap, 0.0);
            }
            let offset = DVec2::new(x, y);
            x += size.x + gap;
            row_height = row_height.max(size.y);
            Placed {
                piece,
                flat,
                offset,
            }
        })
        .collect()
}

/// Maps pattern millimetres (y up) onto the canvas, after this frame's pan and zoom.
#[derive(Clone, Copy)]
struct ToScreen {
    centre: egui::Pos2,
    half: egui::Vec2,
    zoom: f32,
}

impl ToScreen {
    /// The pattern point under a screen point.
    fn invert(&self, p: egui::Pos2) -> DVec2 {
        DVec2::new(
            f64::from((p.x - self.centre.x + self.half.x) / self.zoom),
            f64::from((self.centre.y + self.half.y - p.y) / self.zoom),
        )
    }

    fn apply(&self, p: DVec2) -> egui::Pos2 {
        // Pattern y grows upwards, the screen's downwards.
        egui::pos2(
            self.centre.x - self.half.x + p.x as f32 * self.zoom,
            self.centre.y + self.half.y - p.y as f32 * self.zoom,
        )
    }
}

/// Allocates the canvas, applies dragging (pan), the wheel (zoom about the pointer) and Fit
/// to a drawing `extent` millimetres large, and returns a painter clipped to it with the
/// mapping onto it.
fn navigate(
    ui: &mut egui::Ui,
    view: &mut PatternView,
    size: egui::Vec2,
    extent: DVec2,
    settled: bool,
) -> (egui::Painter, egui::Rect, ToScreen) {
    let (painter, rect, screen, _) = navigate_with(ui, view, size, extent, settled, |_, _| false);
    (painter, rect, screen)
}

/// [`navigate`], with `grab` first offered each frame's drag (with the mapping before it):
/// where it takes the drag (returns true), the view does not pan.
fn navigate_with(
    ui: &mut egui::Ui,
    view: &mut PatternView,
    size: egui::Vec2,
    extent: DVec2,
    settled: bool,
    grab: impl FnOnce(&egui::Response, ToScreen) -> bool,
) -> (egui::Painter, egui::Rect, ToScreen, egui::Response) {
    let (response, painter) = ui.allocate_painter(size, egui::Sense::click_and_drag());
    let rect = response.rect;
    painter.rect_filled(rect, 4.0, egui::Color32::from_gray(28));
    if view.fit && extent.x > 0.0 {
        view.zoom = 0.92 * (rect.width() / extent.x as f32).min(rect.height() / extent.y as f32);
        view.pan = egui::Vec2::ZERO;
        // While pieces are still arriving, fit again when they do.
        view.fit = !settled;
    }
    let before = ToScreen {
        centre: rect.center() + view.pan,
        half: egui::vec2(extent.x as f32, extent.y as f32) * 0.5 * view.zoom,
        zoom: view.zoom,
    };
    if !grab(&response, before) && response.dragged() {
        view.pan += response.drag_delta();
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            let factor = (scroll * 0.002).exp();
            // Zoom about the pointer: the point under it stays put.
            if let Some(pointer) = response.hover_pos() {
                let from_centre = pointer - rect.center() - view.pan;
                view.pan -= from_centre * (factor - 1.0);
            }
            view.zoom *= factor;
        }
    }
    let to_screen = ToScreen {
        centre: rect.center() + view.pan,
        half: egui::vec2(extent.x as f32, extent.y as f32) * 0.5 * view.zoom,
        zoom: view.zoom,
    };
    (painter.with_clip_rect(rect), rect, to_screen, response)
}

fn canvas(
    ui: &mut egui::Ui,
    view: &mut PatternView,
    pieces: &[Placed],
    size: egui::Vec2,
    floor: f64,
    settled: bool,
) {
    let extent = pieces.iter().fold(DVec2::ZERO, |m, p| {
        m.max(p.offset + p.flat.uv.iter().fold(DVec2::ZERO, |m, q| m.max(*q)))
    });
    let (painter, rect, screen) = navigate(ui, view, size, extent, settled);
    let to_screen = |p: DVec2| screen.apply(p);
    for placed in pieces {
        let uv: Vec<egui::Pos2> = placed
            .flat
            .uv
            .iter()
            .map(|p| to_screen(*p + placed.offset))
            .collect();
        let curved = placed.flat.report.too_curved();
        let [r, g, b, _] = patch_colour(placed.piece.patch.0).to_srgba().to_u8_array();
        let mut fill = egui::Mesh::default();
        let colour = if curved {
            let [r, g, b, _] = CURVED.to_array();
            egui::Color32::from_rgba_unmultiplied(r, g, b, 110)
        } else {
            egui::Color32::from_rgba_unmultiplied(r, g, b, 70)
        };
        for p in &uv {
            fill.colored_vertex(*p, colour);
        }
        for f in &placed.piece.mesh.faces {
            fill.add_triangle(f[0], f[1], f[2]);
        }
        painter.add(fill);
        let width = (0.35 * view.zoom).clamp(0.5, 1.5);
        for &([a, b], l3) in &placed.piece.edges {
            let (a, b) = (a as usize, b as usize);
            let ratio = placed.flat.uv[a].distance(placed.flat.uv[b]) / l3;
            let colour = if ratio < floor {
                egui::Color32::from_rgb(255, 40, 40)
            } else {
                ratio_colour(ratio)
            };
            painter.line_segment([uv[a], uv[b]], egui::Stroke::new(width, colour));
        }
        let centroid = uv.iter().fold(egui::Vec2::ZERO, |s, p| s + p.to_vec2()) / uv.len() as f32;
        let label = if curved {
            format!("{}\ntoo curved", placed.piece.patch.0)
        } else {
            placed.piece.patch.0.to_string()
        };
        painter.text(
            centroid.to_pos2(),
            egui::Align2::CENTER_CENTER,
            label,
            egui::FontId::proportional(22.0),
            egui::Color32::WHITE,
        );
    }
    if pieces.is_empty() {
        placeholder(&painter, rect, "no pattern yet");
    }
}

/// A grey line of text in the middle of an empty drawing.
fn placeholder(painter: &egui::Painter, rect: egui::Rect, text: &str) {
    painter.text(
        rect.center(),
        egui::Align2::CENTER_CENTER,
        text,
        egui::FontId::proportional(14.0),
        egui::Color32::GRAY,
    );
}

/// The colour of a too curved patch, in the pattern view and the panel.
pub const CURVED: egui::Color32 = egui::Color32::from_rgb(255, 110, 100);

/// White at a ratio of 1, turning red as an edge shortens (fully at 0.95) and blue as it
/// stretches (fully at 1.05).
pub fn ratio_colour(ratio: f64) -> egui::Color32 {
    let t = ((ratio - 1.0) / 0.05).clamp(-1.0, 1.0) as f32;
    let mix = |a: f32, b: f32, t: f32| (a + (b - a) * t) as u8;
    if t < 0.0 {
        let t = -t;
        egui::Color32::from_rgb(255, mix(255.0, 60.0, t), mix(255.0, 60.0, t))
    } else {
        egui::Color32::from_rgb(mix(255.0, 60.0, t), mix(255.0, 120.0, t), 255)
    }
}

/// Shortened edges after the ARAP start and after each refinement iteration, one line per
/// patch in its colour, on a log scale (the counts fall by orders of magnitude).
fn convergence_plot(ui: &mut egui::Ui, done: &[(&PatchPiece, &FlatPatch)], height: f32) {
    let longest = done
        .iter()
        .map(|(_, f)| f.report.history.len())
        .max()
        .unwrap_or(0);
    let highest = done
        .iter()
        .flat_map(|(_, f)| f.report.history.iter().copied())
        .max()
        .unwrap_or(0);
    ui.small(if highest > 0 {
        format!("shortened edges per iteration (log scale, top {highest})")
    } else {
        "shortened edges per iteration".to_string()
    });
    let (response, painter) = ui.allocate_painter(
        egui::vec2(ui.available_width(), height - 16.0),
        egui::Sense::hover(),
    );
    let rect = response.rect.shrink(6.0);
    painter.rect_filled(response.rect, 4.0, egui::Color32::from_gray(24));
    if longest < 2 || highest == 0 {
        placeholder(&painter, rect, "no edge was shortened: nothing to refine");
        return;
    }
    let axis = egui::Stroke::new(1.0, egui::Color32::from_gray(90));
    painter.line_segment([rect.left_bottom(), rect.right_bottom()], axis);
    painter.line_segment([rect.left_bottom(), rect.left_top()], axis);
    let font = egui::FontId::proportional(11.0);
    painter.text(
        rect.right_bottom(),
        egui::Align2::RIGHT_BOTTOM,
        format!("iteration {}", longest - 1),
        font,
        egui::Color32::GRAY,
    );
    for (piece, flat) in done {
        let [r, g, b, _] = patch_colour(piece.patch.0).to_srgba().to_u8_array();
        let points: Vec<egui::Pos2> = flat
            .report
            .history
            .iter()
            .enumerate()
            .map(|(i, &count)| {
                egui::pos2(
                    rect.left() + rect.width() * i as f32 / (longest - 1) as f32,
                    rect.bottom() - rect.height() * log_scale(count) / log_scale(highest),
                )
            })
            .collect();
        painter.add(egui::Shape::line(
            points,
            egui::Stroke::new(2.0, egui::Color32::from_rgb(r, g, b)),
        ));
    }
}

/// Height of `count` on the plot's log scale (0 for none).
fn log_scale(count: usize) -> f32 {
    (1.0 + count as f32).ln()
}
