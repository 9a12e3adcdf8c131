//! The side panel: model, cover parameters, view toggles and the cover's measurements.

use super::advisor::{AdvisorPanel, advisor_section};
use super::background::BackgroundTest;
use super::hand::{HandPull, PullStatus, hand_overlay, hand_section};
use super::jobs::Jobs;
use super::opening::{OpeningPanel, opening_section, status_overlay, stuck_alert, uncover_section};
use super::pattern::PatchSync;
use super::pattern::{FlattenStatus, PatternView, PieceQuery, status};
use super::preview::PreviewSync;
use super::print::PrintView;
use super::recorder::Recorder;
use super::scene::PanelWidth;
use super::steps::{StepFacts, detail, own_conditions, section, section_opened};
use super::tools::Tool;
use super::{ViewOptions, Workspace};
use crate::cloth::relax::{FABRICS, RelaxParams};
use crate::cover::CoverKind;
use crate::cover::remesh::VERTEX_RANGE;
use crate::flatten::Method;
use crate::mesh::Aabb;
use crate::mesh::io::{Unit, UpAxis, units};
use crate::pipeline::{State, Step, states};
use crate::sim::cloth::{ClothStats, RelaxSettings, SimControl};
use crate::sim::pull::PullingOut;
use crate::sim::uncover::{UncoverSettings, Uncovering};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, egui};
use std::path::PathBuf;

/// What the patches, pattern and sewn-cover sections show and change.
#[derive(SystemParam)]
pub struct Downstream<'w, 's> {
    tool: ResMut<'w, Tool>,
    summary: Local<'s, PatchSummary>,
    pattern_view: ResMut<'w, PatternView>,
    pieces: PieceQuery<'w, 's>,
    relax: ResMut<'w, RelaxSettings>,
    stats: Res<'w, ClothStats>,
    preview_sync: ResMut<'w, PreviewSync>,
    opening: ResMut<'w, OpeningPanel>,
    uncover: ResMut<'w, UncoverSettings>,
    control: ResMut<'w, SimControl>,
    running: Query<'w, 's, &'static Uncovering>,
    background: ResMut<'w, BackgroundTest>,
    patch_sync: Res<'w, PatchSync>,
    print: ResMut<'w, PrintView>,
    recorder: ResMut<'w, Recorder>,
    advisor: ResMut<'w, AdvisorPanel>,
    hand: ResMut<'w, HandPull>,
    pulls: Query<'w, 's, &'static PullingOut>,
}

/// Draws the side panel and applies what the user changes.
pub fn side_panel(
    mut contexts: EguiContexts,
    mut workspace: ResMut<Workspace>,
    mut view: ResMut<ViewOptions>,
    mut jobs: ResMut<Jobs>,
    mut width: ResMut<PanelWidth>,
    mut downstream: Downstream,
    bars: Res<super::document::BarSpace>,
) -> Result {
    downstream.summary.refresh(&workspace);
    let ctx = contexts.ctx_mut()?;
    let mut root = egui::Ui::new(
        ctx.clone(),
        "root".into(),
        egui::UiBuilder::new()
            .layer_id(egui::LayerId::background())
            .max_rect({
                let all = ctx.viewport_rect();
                all.with_min_y(all.min.y + bars.top)
                    .with_max_y(all.max.y - bars.bottom)
            }),
    );
    let response = egui::Panel::left("pipeline")
        .default_size(300.0)
        .resizable(true)
        .show(&mut root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                let d = &mut downstream;
                let shown = {
                    let flat = status(&d.pieces);
                    states(&own_conditions(&StepFacts {
                        workspace: &workspace,
                        jobs: &jobs,
                        flat: &flat,
                        patch_sync: &d.patch_sync,
                        opening: &d.opening,
                        background: &d.background,
                        print: &d.print,
                    }))
                };
                let state = |step: Step| shown[step.index()];
                let word = |step: Step| detail(step, state(step), &d.background);
                let ready = |step: Step| state(step) == State::Ready;
                section(ui, Step::Model, state(Step::Model), None, true, |ui| {
                    model_section(ui, &mut workspace, &mut jobs)
                });
                section(ui, Step::Cover, state(Step::Cover), None, true, |ui| {
                    cover_section(ui, &mut workspace, &jobs)
                });
                section(ui, Step::Patches, state(Step::Patches), None, true, |ui| {
                    patches_section(ui, &mut workspace, &mut d.tool, &d.summary)
                });
                let pattern_state = state(Step::Pattern);
                let curved = status(&d.pieces).too_curved();
                let reveal = curved > d.pattern_view.curved_seen;
                d.pattern_view.curved_seen = curved;
                let curved_word = (curved > 0)
                    .then(|| format!("{} · {curved} too curved", pattern_state.label()));
                section_opened(
                    ui,
                    Step::Pattern,
                    pattern_state,
                    curved_word.as_deref(),
                    false,
                    reveal,
                    |ui| {
                        pattern_section(
                            ui,
                            &mut workspace,
                            &mut d.pattern_view,
                            &status(&d.pieces),
                            jobs.splitting(),
                        )
                    },
                );
                egui::CollapsingHeader::new(egui::RichText::new("Sewn cover").strong())
                    .default_open(false)
                    .show(ui, |ui| {
                        preview_section(
                            ui,
                            &mut workspace,
                            &mut d.relax,
                            &d.stats,
                            &mut d.preview_sync,
                        )
                    });
                let (opening_state, uncover_state) = (state(Step::Opening), state(Step::Uncover));
                let uncover_word = word(Step::Uncover);
                section(ui, Step::Opening, opening_state, None, true, |ui| {
                    if workspace.params.kind == CoverKind::Wrapping && !d.opening.seams.is_empty() {
                        advisor_section(ui, &mut d.advisor);
                        ui.separator();
                    }
                    opening_section(ui, &mut d.opening, &workspace, &mut d.background);
                });
                section(ui, Step::Uncover, uncover_state, uncover_word, true, |ui| {
                    let running = d.running.single().ok().map(|u| &u.0);
                    uncover_section(
                        ui,
                        &mut d.opening,
                        &workspace,
                        &mut d.uncover,
                        &mut d.control,
                        &mut d.preview_sync,
                        running,
                    );
                    let pulling = d.pulls.single().ok().map(|p| PullStatus::of(&p.0));
                    if workspace.params.kind == CoverKind::Wrapping {
                        let busy =
                            running.is_some_and(|t| t.verdict.is_none()) || pulling.is_some();
                        d.recorder.row(ui, &mut d.opening, busy);
                    }
                    egui::CollapsingHeader::new("By hand")
                        .default_open(true)
                        .show(ui, |ui| {
                            let limit = d.uncover.0.strain_limit(&d.relax.0);
                            hand_section(ui, &mut d.hand, &mut d.tool, pulling, limit);
                        });
                });
                let export_state = state(Step::Export);
                section(ui, Step::Export, export_state, None, false, |ui| {
                    export_section(ui, &mut d.pattern_view, &mut d.print, ready(Step::Pattern))
                });
                ui.separator();
                view_section(ui, &mut view);
                if let Some(error) = &workspace.error {
                    ui.separator();
                    ui.colored_label(egui::Color32::from_rgb(255, 110, 100), error);
                }
            });
        });
    width.0 = response.response.rect.width();
    let d = &mut downstream;
    match d.pulls.single() {
        Ok(pull) => hand_overlay(ctx, &d.hand, PullStatus::of(&pull.0)),
        Err(_) => status_overlay(ctx, &d.opening, d.running.single().ok().map(|u| &u.0)),
    }
    let cover = workspace
        .geometry
        .as_ref()
        .map_or(&[][..], |g| &g.target.positions);
    if let Some(stuck_mm) = stuck_alert(ctx, &mut d.opening, cover) {
        d.advisor.ask_larger_than(stuck_mm);
    }
    Ok(())
}

fn model_section(ui: &mut egui::Ui, workspace: &mut Workspace, jobs: &mut Jobs) {
    ui.label(&workspace.model_name);
    let kind = if workspace.triangles.is_empty() {
        "point cloud"
    } else {
        "mesh"
    };
    ui.label(format!(
        "{} points, {} triangles ({kind})",
        workspace.points.len(),
        workspace.triangles.len()
    ));
    if let Some(b) = Aabb::of(&workspace.points) {
        let s = b.size();
        ui.label(format!("{:.1} × {:.1} × {:.1} mm", s.x, s.y, s.z));
    }
    ui.horizontal(|ui| {
        ui.label("File");
        let field = ui.add(
            egui::TextEdit::singleline(&mut workspace.path_text).hint_text("path/to/model.obj"),
        );
        let entered = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui.button("Open").clicked() || entered) && !workspace.path_text.trim().is_empty() {
            let path = PathBuf::from(workspace.path_text.trim());
            workspace.request_open(path);
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Browse…").clicked() {
            jobs.browse();
        }
        if ui.button("Demo camera").clicked() {
            workspace.use_demo();
        }
    });
    // How large the model is in each unit its file could be in (none for the demo).
    let across = Aabb::of(&workspace.points).map(|b| b.size().max_element());
    let read_as = workspace.read_as;
    let label = |unit: Option<Unit>| {
        let name = unit.map_or("format default", Unit::name);
        match (across, read_as) {
            (Some(across), Some((format, read))) => {
                let unit = unit.or(format.defined_unit()).unwrap_or_default();
                let size = units::length(units::reread(across, read, unit));
                format!("{name}: {size} across")
            }
            _ => name.to_string(),
        }
    };
    ui.horizontal(|ui| {
        ui.label("Unit");
        let mut unit = workspace.load.unit;
        egui::ComboBox::from_id_salt("unit")
            .selected_text(label(unit))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut unit, None, label(None));
                for u in units::UNITS {
                    ui.selectable_value(&mut unit, Some(u), label(Some(u)));
                }
            });
        ui.label("Up");
        let mut up = workspace.load.up;
        ui.selectable_value(&mut up, UpAxis::Y, "y");
        ui.selectable_value(&mut up, UpAxis::Z, "z");
        if (unit, up) != (workspace.load.unit, workspace.load.up) {
            workspace.load.unit = unit;
            workspace.load.up = up;
            if let Some(path) = workspace.model_path.clone() {
                workspace.request_open(path); // re-read with the new interpretation
            }
        }
    });
    let unchosen = read_as.filter(|_| workspace.load.unit.is_none());
    if let (Some(across), Some((_, read))) = (across, unchosen)
        && let Some(warning) = units::implausible_size(across, read)
    {
        ui.colored_label(egui::Color32::from_rgb(240, 190, 80), warning);
    }
}

fn cover_section(ui: &mut egui::Ui, workspace: &mut Workspace, jobs: &Jobs) {
    let mut params = workspace.params.clone();
    ui.horizontal(|ui| {
        ui.radio_value(&mut params.kind, CoverKind::Wrapping, "Wrapping")
            .on_hover_text("Encloses the object: the convex hull");
        ui.radio_value(&mut params.kind, CoverKind::Draping, "Draping")
            .on_hover_text("Open at the bottom: hull of the object and its shadow on the ground");
    });
    ui.add(
        egui::Slider::new(
            &mut params.vertices,
            *VERTEX_RANGE.start()..=*VERTEX_RANGE.end(),
        )
        .logarithmic(true)
        .text("vertices"),
    );
    ui.add(egui::Slider::new(&mut params.play_mm, 0.0..=20.0).text("play (mm)"));
    if params != workspace.params {
        if params.kind != workspace.params.kind {
            // The paper's proxy counts: 6 for a wrapping cover, 5 for a draping one.
            workspace.auto.patches = default_patches(params.kind);
        }
        workspace.params = params;
        workspace.cover_stale = true;
    }
    if let Some(warning) = crate::cover::play_warning(&workspace.points, workspace.params.play_mm) {
        ui.colored_label(egui::Color32::from_rgb(240, 190, 80), warning);
    }
    if jobs.busy() || workspace.cover_stale {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("building the cover…");
        });
    }
    let Some(r) = &workspace.report else {
        return;
    };
    let summary = format!(
        "{} vertices, min angle {:.1}°, edge CV {:.3}",
        r.vertices, r.min_angle_deg, r.edge_length_cv
    );
    egui::CollapsingHeader::new(summary)
        .id_salt("cover measurements")
        .show(ui, |ui| {
            egui::Grid::new("cover_stats")
                .num_columns(2)
                .show(ui, |ui| {
                    let mut row = |name: &str, value: String| {
                        ui.label(name);
                        ui.label(value);
                        ui.end_row();
                    };
                    row("vertices", r.vertices.to_string());
                    row("triangles", r.triangles.to_string());
                    row("min angle", format!("{:.1}°", r.min_angle_deg));
                    row(
                        "angles ≥ 30°",
                        format!("{:.1}% of triangles", 100.0 * r.share_all_angles_30),
                    );
                    row("mean edge", format!("{:.2} mm", r.mean_edge_mm));
                    row("edge spread (CV)", format!("{:.3}", r.edge_length_cv));
                    row("off the hull", format!("{:.2} mm", r.max_hull_distance_mm));
                });
            if let Some(g) = &workspace.geometry {
                let t = g.timings;
                ui.small(format!(
                    "hull {:.0} ms · remesh {:.0} ms · offset {:.1} ms",
                    t.hull, t.remesh, t.offset
                ));
            }
        });
}

/// The automatic segmentation's proxy count for a kind of cover (the paper's choice).
pub fn default_patches(kind: CoverKind) -> usize {
    match kind {
        CoverKind::Wrapping => 6,
        CoverKind::Draping => 5,
    }
}

/// The patches and seams the panel lists, recomputed only when the segmentation changes.
#[derive(Default)]
pub struct PatchSummary {
    generation: Option<u64>,
    patches: Vec<crate::segment::Patch>,
    seams: usize,
    seam_length_mm: f32,
}

impl PatchSummary {
    fn refresh(&mut self, workspace: &Workspace) {
        if self.generation == Some(workspace.segmentation_generation) {
            return;
        }
        self.generation = Some(workspace.segmentation_generation);
        (self.patches, self.seams, self.seam_length_mm) =
            match (&workspace.segmentation, &workspace.geometry) {
                (Some(segmentation), Some(geometry)) => {
                    let seams = crate::segment::seams(&geometry.target, segmentation);
                    (
                        segmentation.patches(&geometry.target),
                        seams.len(),
                        seams.iter().map(|s| s.length_mm).sum(),
                    )
                }
                _ => (Vec::new(), 0, 0.0),
            };
    }
}

fn patches_section(
    ui: &mut egui::Ui,
    workspace: &mut Workspace,
    tool: &mut Tool,
    summary: &PatchSummary,
) {
    ui.horizontal(|ui| {
        ui.label("Tool");
        ui.selectable_value(tool, Tool::Orbit, "orbit")
            .on_hover_text("Drag to turn the view");
        ui.selectable_value(tool, Tool::Draw, "draw seam")
            .on_hover_text("Drag across a patch, seam to seam");
        ui.selectable_value(tool, Tool::Erase, "erase seam")
            .on_hover_text("Click a seam to join its two patches");
        ui.selectable_value(tool, Tool::Open, "opening")
            .on_hover_text("Drag along seams to open them; start on an open one to close");
        ui.selectable_value(tool, Tool::Pull, "pull")
            .on_hover_text("Drag the sewn cover: it follows, as far as the cloth gives");
    });
    ui.small("Ctrl+Z undo · Ctrl+Shift+Z redo");
    let mut auto = workspace.auto.clone();
    ui.add(egui::Slider::new(&mut auto.patches, 1..=24).text("proxies"));
    ui.horizontal(|ui| {
        if ui
            .button("Re-roll")
            .on_hover_text("Place the proxies anew: another segmentation")
            .clicked()
        {
            auto.seed = auto.seed.wrapping_add(1);
        }
        ui.label(format!("seed {}", auto.seed));
    });
    if auto != workspace.auto {
        workspace.auto = auto;
        workspace.segmentation_stale = true;
    }
    let mut symmetric = workspace.mirror.is_some();
    let toggled = ui
        .checkbox(&mut symmetric, "mirror-symmetric")
        .on_hover_text("Patches and hand edits mirrored across the model's mirror plane")
        .changed();
    if toggled {
        workspace.mirror = None;
        if symmetric && let Some(geometry) = &workspace.geometry {
            workspace.mirror = crate::segment::symmetry::find_mirror(&geometry.hull.mesh, None);
            if workspace.mirror.is_none() {
                workspace.error =
                    Some("this model has no mirror plane (within 1% of its size)".into());
            }
        }
        workspace.segmentation_stale = true;
    }
    if !summary.patches.is_empty() {
        let title = format!(
            "{} patches, {} seams, {:.0} mm of seams",
            summary.patches.len(),
            summary.seams,
            summary.seam_length_mm
        );
        egui::CollapsingHeader::new(title)
            .id_salt("patch_list")
            .show(ui, |ui| {
                for patch in &summary.patches {
                    let [r, g, b, _] = super::scene::patch_colour(patch.id.0)
                        .to_srgba()
                        .to_u8_array();
                    ui.horizontal(|ui| {
                        ui.colored_label(egui::Color32::from_rgb(r, g, b), "■");
                        ui.label(format!(
                            "patch {}: {:.0} cm², {} vertices",
                            patch.id.0,
                            patch.area_mm2 / 100.0,
                            patch.vertices
                        ));
                    });
                }
            });
    }
}

fn pattern_section(
    ui: &mut egui::Ui,
    workspace: &mut Workspace,
    view: &mut PatternView,
    status: &FlattenStatus,
    splitting: bool,
) {
    let mut options = workspace.flatten;
    ui.horizontal(|ui| {
        ui.radio_value(&mut options.method, Method::ShrinkFree, "shrink-free")
            .on_hover_text("No 2D edge shorter than the floor × its 3D edge (the paper's method)");
        ui.radio_value(&mut options.method, Method::Lscm, "LSCM")
            .on_hover_text("Conformal map scaled to the patch's area: the baseline");
    });
    if options.method == Method::ShrinkFree {
        ui.add(egui::Slider::new(&mut options.min_ratio, 0.9..=1.0).text("floor (2D / 3D edge)"));
    }
    ui.add(egui::Slider::new(&mut options.stretch_limit, 1.1..=3.0).text("stretch limit"))
        .on_hover_text("A patch whose pattern stretches an edge past this is too curved");
    if options != workspace.flatten {
        workspace.flatten = options;
    }
    ui.toggle_value(&mut view.open, "show the pattern view");
    if status.running > 0 {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(format!("flattening {} patches…", status.running));
        });
    }
    if !status.done.is_empty() {
        let title = format!(
            "{} pieces, shortest edge {:.3} × its 3D length",
            status.done.len(),
            status.shortest_ratio()
        );
        egui::CollapsingHeader::new(title)
            .id_salt("flatten_stats")
            .show(ui, |ui| {
                egui::Grid::new("flatten_grid")
                    .num_columns(5)
                    .striped(true)
                    .show(ui, |ui| {
                        ui.small("patch");
                        ui.small("min ratio");
                        ui.small("max ratio");
                        ui.small("area 2D/3D");
                        ui.small("iterations");
                        ui.end_row();
                        for (piece, flat) in &status.done {
                            let r = &flat.report;
                            ui.label(piece.patch.0.to_string());
                            ui.label(format!("{:.3}", r.min_ratio));
                            let stretch = format!("{:.2}", r.max_ratio);
                            if r.too_curved() {
                                ui.colored_label(super::pattern::CURVED, stretch);
                            } else {
                                ui.label(stretch);
                            }
                            ui.label(format!("{:.3}", r.area_ratio));
                            ui.label(format!("{} ({:.0} ms)", r.iterations, r.ms));
                            ui.end_row();
                        }
                    });
            });
    }
    too_curved(ui, workspace, status, splitting);
    for (piece, reason) in &status.failed {
        ui.colored_label(
            egui::Color32::from_rgb(255, 110, 100),
            format!("patch {}: {reason}", piece.patch.0),
        );
    }
}

/// Names the patches too curved to flatten well, says why, and offers to cut them.
fn too_curved(
    ui: &mut egui::Ui,
    workspace: &mut Workspace,
    status: &FlattenStatus,
    splitting: bool,
) {
    let stretched = status
        .done
        .iter()
        .filter(|(_, flat)| flat.report.too_curved());
    let folded = status
        .folded
        .iter()
        .map(|piece| format!("{} (folds)", piece.patch.0));
    let curved: Vec<String> = stretched
        .map(|(piece, flat)| format!("{} ({:.2}×)", piece.patch.0, flat.report.max_ratio))
        .chain(folded)
        .collect();
    if curved.is_empty() {
        return;
    }
    ui.colored_label(
        super::pattern::CURVED,
        format!(
            "too curved to flatten well: patch {}. Its pattern stretches an edge past {:.2}× its length, so the cloth bunches into big wrinkles there.",
            curved.join(", "),
            workspace.flatten.stretch_limit
        ),
    );
    ui.horizontal(|ui| {
        let split = ui
            .add_enabled(!splitting, egui::Button::new("Split"))
            .on_hover_text("Cut each in two through its most curved region, while it helps");
        if split.clicked() {
            workspace.pending_split = true;
        }
        if splitting {
            ui.spinner();
            ui.label("cutting…");
        }
    });
}

fn preview_section(
    ui: &mut egui::Ui,
    workspace: &mut Workspace,
    relax: &mut RelaxSettings,
    stats: &ClothStats,
    sync: &mut PreviewSync,
) {
    ui.checkbox(&mut workspace.preview, "preview (relax the sewn patterns)")
        .on_hover_text("The patterns sewn back together, relaxing against the hull");
    if !workspace.preview {
        return;
    }
    egui::CollapsingHeader::new("relaxation")
        .default_open(true)
        .show(ui, |ui| {
            let mut params = relax.0;
            preset_row(ui, "fabric", &mut params, &FABRICS);
            ui.add(egui::Slider::new(&mut params.iterations, 0..=20).text("passes per tick"));
            ui.add(egui::Slider::new(&mut params.stiffness, 0.0..=1.0).text("stiffness"));
            ui.add(egui::Slider::new(&mut params.max_stretch, 0.0..=0.3).text("max stretch"));
            ui.add(egui::Slider::new(&mut params.max_shrink, 0.0..=0.9).text("max shrink"))
                .on_hover_text("How far an edge shortens freely before the cloth pushes back");
            ui.add(egui::Slider::new(&mut params.shape, 0.0..=1.0).text("shape"));
            ui.add(egui::Slider::new(&mut params.bending, 0.0..=1.0).text("bending"));
            if params != relax.0 {
                relax.0 = params; // read by the next tick
            }
            ui.horizontal(|ui| {
                if ui.button("Reset to defaults").clicked() {
                    relax.0 = RelaxParams::default();
                }
                if ui
                    .button("Restart")
                    .on_hover_text("Sew anew from C0")
                    .clicked()
                {
                    sync.restart = true;
                }
            });
        });
    if stats.ticks > 0 {
        ui.label(format!(
            "tick {} · largest strain {:+.1}% · {} pushed out of the hull",
            stats.ticks,
            100.0 * stats.max_strain,
            stats.pushed
        ));
    } else {
        ui.label("waiting for the patterns…");
    }
}

/// A row of named presets for `value`: the one it equals is highlighted ("custom" when
/// none); clicking one puts it in place.
pub fn preset_row<T: PartialEq + Copy>(
    ui: &mut egui::Ui,
    what: &str,
    value: &mut T,
    presets: &[(&str, T)],
) {
    ui.horizontal_wrapped(|ui| {
        ui.label(what);
        for (name, preset) in presets {
            if ui.selectable_label(value == preset, *name).clicked() {
                *value = *preset;
            }
        }
        if !presets.iter().any(|(_, p)| p == value) {
            ui.weak("custom");
        }
    });
}

/// The Export step: the pattern is exported from its printed view, which this opens; the
/// last export's outcome.
fn export_section(ui: &mut egui::Ui, view: &mut PatternView, print: &mut PrintView, ready: bool) {
    if ui
        .add_enabled(ready, egui::Button::new("Print and export…"))
        .on_hover_text("The pattern as it prints, to export as SVG, PDF or DXF")
        .clicked()
    {
        view.open = true;
        print.on = true;
    }
    if let Some(message) = &print.message {
        ui.small(message);
    }
}

fn view_section(ui: &mut egui::Ui, view: &mut ViewOptions) {
    ui.strong("View");
    let mut next = view.clone();
    ui.checkbox(&mut next.show_model, "model");
    ui.checkbox(&mut next.cover_surface, "cover surface (see-through)");
    ui.checkbox(&mut next.cover_wireframe, "cover wireframe");
    ui.checkbox(&mut next.show_patches, "seams");
    ui.add(egui::Slider::new(&mut next.cover_opacity, 0.05..=1.0).text("opacity"));
    ui.small("Drag: orbit · right-drag: pan · wheel: zoom");
    if next != *view {
        *view = next;
    }
}
