//! The opening and the uncovering test in the window: pick the opening's seams (click them
//! with the opening tool, or tick them in the panel, each whole or its middle part), see it
//! highlighted on the cover, run, pause, step and reset the test on the sewn cover, and get
//! its verdict, with an alert that says to make the opening larger when the object is stuck;
//! the opening's verdict from the background test as it is picked.

use super::Workspace;
use super::background::{BackgroundTest, background_line};
use super::panel::preset_row;
use super::preview::PreviewSync;
use crate::cloth::opening::{OpenSeam, Opening};
use crate::cloth::uncover::{TEST_PRESETS, Uncover, UncoverParams, Verdict};
use crate::cover::CoverKind;
use crate::segment::{Seam, SeamId};
use crate::sim::cloth::{CoverMesh, SimControl};
use crate::sim::pull::{ObjectPose, PullingOut};
use crate::sim::uncover::{
    OpenCover, PREVIEW_TICKS, UncoverFailed, UncoverSettings, UncoverStuck, UncoverSucceeded,
    Uncovering,
};
use bevy::prelude::*;
use bevy_egui::egui;

/// The opening the user chose and the test's state as the panel shows it.
#[derive(Resource, Default)]
pub struct OpeningPanel {
    /// The seams (or middle parts of seams) to leave open.
    pub open: Vec<OpenSeam>,
    /// The current patches' seams.
    pub seams: Vec<Seam>,
    /// The segmentation generation `seams` belong to.
    seams_for: Option<u64>,
    /// An opening asked for at launch, applied to the first patches.
    launch: Option<Vec<OpenSeam>>,
    /// A run was asked for and its test has not started yet.
    pub run_requested: bool,
    /// Where that run is.
    stage: RunStage,
    /// The last verdict and the iterations it took.
    pub verdict: Option<(Verdict, usize)>,
    /// Show the stuck alert.
    pub alert: bool,
    /// Why the last test could not run.
    pub failure: Option<String>,
    /// An opening previewed in the 3D view in place of the chosen one (a suggestion the
    /// pointer is over).
    pub preview: Option<Vec<OpenSeam>>,
    /// The opening of the last run, as it was cut.
    ran: Vec<OpenSeam>,
}

/// The steps of a run before its test starts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
enum RunStage {
    /// Ask for a freshly sewn cover.
    #[default]
    Resew,
    /// Wait for it: this many had been sewn when it was asked for.
    Sewing(u64),
    /// The opening is on it, to be cut after [`PREVIEW_TICKS`] ticks.
    Due,
}

impl OpeningPanel {
    /// Asks for a run of the test.
    pub fn ask_run(&mut self) {
        self.run_requested = true;
        self.stage = RunStage::Resew;
    }

    /// The panel at launch: `open` applied to the first patches, the test started if `run`.
    pub fn at_launch(open: &[OpenSeam], run: bool) -> Self {
        OpeningPanel {
            launch: (!open.is_empty()).then(|| open.to_vec()),
            run_requested: run,
            ..Default::default()
        }
    }

    /// Whether the panel's seams are those of segmentation generation `generation`.
    pub fn follows(&self, generation: u64) -> bool {
        self.seams_for == Some(generation)
    }

    /// Opens `opening` on the next patches (a design being put in place whose patches are
    /// still to come), instead of none.
    pub fn open_with_next_patches(&mut self, opening: Vec<OpenSeam>) {
        self.launch = Some(opening);
    }

    /// Whether seam `id` is open (whole or in part).
    pub fn is_open(&self, id: SeamId) -> bool {
        self.open.iter().any(|o| o.seam == id)
    }

    /// Opens seam `id` whole (an open one stays as it is), or closes it.
    pub fn set_open(&mut self, id: SeamId, open: bool) {
        match (self.is_open(id), open) {
            (false, true) => self.open.push(OpenSeam::whole(id)),
            (true, false) => self.open.retain(|o| o.seam != id),
            _ => {}
        }
    }

    /// The opening on the cover with these vertex positions.
    pub fn opening(&self, cover: &[Vec3]) -> Result<Opening, String> {
        Opening::from_seams(cover, &self.seams, &self.open)
    }

    /// The seam with an edge nearest to `p` on the cover, if one lies within `reach`.
    pub fn seam_near(&self, cover: &[Vec3], p: Vec3, reach: f32) -> Option<SeamId> {
        let distance = |[a, b]: [u32; 2]| {
            let (a, b) = (cover[a as usize], cover[b as usize]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared().max(f32::MIN_POSITIVE))
                .clamp(0.0, 1.0);
            p.distance(a + t * (b - a))
        };
        self.seams
            .iter()
            .flat_map(|s| s.edges.iter().map(move |&e| (distance(e), s.id)))
            .filter(|&(d, _)| d <= reach)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, id)| id)
    }
}

/// Keeps the seam list in step with the patches; new patches renumber the seams, so the
/// opening starts empty (or as asked at launch) and the last verdict is dropped.
pub fn follow_patches(workspace: Res<Workspace>, mut panel: ResMut<OpeningPanel>) {
    let generation = workspace.segmentation_generation;
    if panel.seams_for == Some(generation) {
        return;
    }
    let (Some(geometry), Some(segmentation)) = (&workspace.geometry, &workspace.segmentation)
    else {
        return;
    };
    panel.seams = crate::segment::seams(&geometry.target, segmentation);
    panel.seams_for = Some(generation);
    panel.open = panel.launch.take().unwrap_or_default();
    panel.verdict = None;
    panel.alert = false;
}

/// The preview's cloth entity, and whether a test was started on it.
type Covers<'w, 's> = Query<'w, 's, (Entity, Has<OpenCover>, Has<Uncovering>), With<CoverMesh>>;

/// Starts a requested test: turns the preview on, sews a fresh cloth, and has it cut after
/// [`PREVIEW_TICKS`] ticks of relaxation (the tick the background test cuts at, so a run
/// gives the background verdict).
pub fn start_requested_test(
    mut commands: Commands,
    mut workspace: ResMut<Workspace>,
    mut panel: ResMut<OpeningPanel>,
    mut sync: ResMut<PreviewSync>,
    covers: Covers,
) {
    if !panel.run_requested {
        return;
    }
    if panel.launch.is_some() {
        return; // the opening asked for at launch waits for the first patches
    }
    let draping = workspace.params.kind == CoverKind::Draping;
    if draping || panel.open.is_empty() {
        panel.run_requested = false;
        return;
    }
    if !workspace.preview {
        workspace.preview = true;
        return;
    }
    let Ok((entity, opened, started)) = covers.single() else {
        return;
    };
    match panel.stage {
        RunStage::Resew => {
            panel.stage = RunStage::Sewing(sync.sewings());
            sync.restart = true;
        }
        RunStage::Sewing(before) if sync.sewings() > before && !opened => {
            let Some(geometry) = &workspace.geometry else {
                return;
            };
            panel.verdict = None;
            panel.alert = false;
            match panel.opening(&geometry.target.positions) {
                Ok(opening) => {
                    panel.ran = panel.open.clone();
                    let after_ticks = PREVIEW_TICKS as u64;
                    commands.entity(entity).insert(OpenCover {
                        opening,
                        after_ticks,
                    });
                    panel.failure = None;
                    panel.stage = RunStage::Due;
                }
                Err(e) => {
                    panel.failure = Some(e);
                    panel.run_requested = false;
                }
            }
        }
        RunStage::Sewing(_) => {}
        RunStage::Due if started => panel.run_requested = false,
        // Sewn anew before the cut (the patterns changed): start over.
        RunStage::Due if !opened => panel.stage = RunStage::Resew,
        RunStage::Due => {}
    }
}

/// Records the verdicts the simulation announces; a stuck one raises the alert.
pub fn read_verdicts(
    mut succeeded: MessageReader<UncoverSucceeded>,
    mut stuck: MessageReader<UncoverStuck>,
    mut failed: MessageReader<UncoverFailed>,
    mut panel: ResMut<OpeningPanel>,
) {
    for m in succeeded.read() {
        panel.verdict = Some((Verdict::Success, m.iterations));
    }
    for m in stuck.read() {
        panel.verdict = Some((Verdict::Stuck(m.reason), m.iterations));
        panel.alert = true;
    }
    for m in failed.read() {
        panel.failure = Some(m.error.clone());
        panel.run_requested = false;
    }
}

/// The opening's colour in the 3D view.
const OPENING_COLOUR: Color = Color::srgb(1.0, 0.2, 0.45);

/// Draws the opening as thick lines: along the cut while a test or a pull by hand runs (there
/// moved with the object's pose), else along the chosen seams (or the previewed ones) on the
/// preview's cloth or on C0.
pub fn draw_opening(
    mut gizmos: Gizmos,
    workspace: Res<Workspace>,
    panel: Res<OpeningPanel>,
    covers: Query<(&CoverMesh, Option<&Uncovering>, Option<&PullingOut>)>,
    pose: Query<&ObjectPose>,
) {
    let Some(geometry) = &workspace.geometry else {
        return;
    };
    let cloth = covers.single().ok();
    if let Some((cover, test, pull)) = cloth
        && let Some(edges) = cut_of(test, pull)
    {
        let offset = pose.single().map_or(Vec3::ZERO, |p| p.0);
        cut_lines(&mut gizmos, cover, edges, offset);
        return;
    }
    let shown = match &panel.preview {
        Some(open) => Opening::from_seams(&geometry.target.positions, &panel.seams, open),
        None => panel.opening(&geometry.target.positions),
    };
    let Ok(opening) = shown else {
        return;
    };
    let p = cloth.map_or(&geometry.target.positions, |(c, _, _)| &c.cloth.positions);
    for [a, b] in &opening.edges {
        gizmos.line(p[*a as usize], p[*b as usize], OPENING_COLOUR);
    }
}

/// The edges of the cut cloth along the opening, where a test or a pull has cut it.
fn cut_of(test: Option<&Uncovering>, pull: Option<&PullingOut>) -> Option<Vec<[u32; 2]>> {
    match (test, pull) {
        (Some(test), _) => Some(test.0.opening_edges().collect()),
        (None, Some(pull)) => Some(pull.0.rim.clone()),
        (None, None) => None,
    }
}

/// The opening along the cut, moved by `offset`.
fn cut_lines(gizmos: &mut Gizmos, cover: &CoverMesh, edges: Vec<[u32; 2]>, offset: Vec3) {
    let p = &cover.cloth.positions;
    for [a, b] in edges {
        gizmos.line(
            p[a as usize] + offset,
            p[b as usize] + offset,
            OPENING_COLOUR,
        );
    }
}

/// Draws the opening along the cut of every running test or pull (a recording's view).
pub fn draw_cut(
    mut gizmos: Gizmos,
    cut: Query<(&CoverMesh, Option<&Uncovering>, Option<&PullingOut>)>,
    pose: Query<&ObjectPose>,
) {
    let offset = pose.single().map_or(Vec3::ZERO, |p| p.0);
    for (cover, test, pull) in &cut {
        if let Some(edges) = cut_of(test, pull) {
            cut_lines(&mut gizmos, cover, edges, offset);
        }
    }
}

/// Thick opening lines, drawn over the cover.
pub fn configure_gizmos(mut store: ResMut<GizmoConfigStore>) {
    let (config, _) = store.config_mut::<DefaultGizmoConfigGroup>();
    config.line.width = 5.0;
    config.depth_bias = -0.01;
}

/// The panel's Opening section: the seams to leave open and the opening's length.
pub fn opening_section(
    ui: &mut egui::Ui,
    panel: &mut OpeningPanel,
    workspace: &Workspace,
    background: &mut BackgroundTest,
) {
    if workspace.params.kind == CoverKind::Draping {
        ui.label("A draping cover comes off through its open bottom: it needs no opening.");
        return;
    }
    if panel.seams.is_empty() {
        ui.label("Cut the cover into patches first.");
        return;
    }
    ui.small("Pick seams with the opening tool, or tick them here.");
    let mut changed = false;
    egui::ScrollArea::vertical()
        .id_salt("opening seams")
        .max_height(160.0)
        .show(ui, |ui| {
            for seam in &panel.seams {
                let chosen = panel.open.iter().position(|o| o.seam == seam.id);
                let mut on = chosen.is_some();
                let mut fraction = chosen.map_or(1.0, |i| panel.open[i].fraction);
                ui.horizontal(|ui| {
                    let label = format!(
                        "seam {} ({}–{}) {:.0} mm",
                        seam.id.0, seam.patches[0].0, seam.patches[1].0, seam.length_mm
                    );
                    changed |= ui.checkbox(&mut on, label).changed();
                    if on {
                        changed |= ui
                            .add(egui::Slider::new(&mut fraction, 0.05..=1.0).text("of it"))
                            .on_hover_text("Open only the middle part of the seam")
                            .changed();
                    }
                });
                if changed {
                    // The part keeps its end (a suggestion's trimmed end) as it is resized.
                    let part = chosen.map(|i| panel.open[i].part).unwrap_or_default();
                    let next = on.then_some(OpenSeam {
                        part,
                        ..OpenSeam::middle(seam.id, fraction)
                    });
                    apply_choice(&mut panel.open, chosen, next);
                    break;
                }
            }
        });
    if panel.open.is_empty() {
        ui.label("No seam open yet.");
    } else if let Some(geometry) = &workspace.geometry
        && let Ok(opening) = panel.opening(&geometry.target.positions)
    {
        ui.label(format!(
            "{} seams open, {:.0} mm",
            panel.open.len(),
            opening.length_mm
        ));
        background_line(ui, background);
    }
}

/// Puts the user's choice for one seam into the opening.
fn apply_choice(open: &mut Vec<OpenSeam>, at: Option<usize>, next: Option<OpenSeam>) {
    match (at, next) {
        (Some(i), Some(choice)) => open[i] = choice,
        (Some(i), None) => {
            open.remove(i);
        }
        (None, Some(choice)) => open.push(choice),
        (None, None) => {}
    }
}

/// The panel's Uncover section: run, pause, step and reset the test, its live parameters,
/// its progress and verdict.
pub fn uncover_section(
    ui: &mut egui::Ui,
    panel: &mut OpeningPanel,
    workspace: &Workspace,
    settings: &mut UncoverSettings,
    control: &mut SimControl,
    sync: &mut PreviewSync,
    running: Option<&Uncover>,
) {
    if workspace.params.kind == CoverKind::Draping {
        ui.label("A draping cover needs no uncovering test: it lifts off the object.");
        return;
    }
    ui.horizontal(|ui| {
        let can_run = !panel.open.is_empty() && workspace.segmentation.is_some();
        if ui
            .add_enabled(can_run, egui::Button::new("Run"))
            .on_hover_text("Sew the cover, cut the opening and pull the object out")
            .clicked()
        {
            panel.ask_run();
            control.paused = false;
        }
        let pause = if control.paused { "Resume" } else { "Pause" };
        if ui.button(pause).clicked() {
            control.paused = !control.paused;
        }
        if ui
            .button("Step")
            .on_hover_text("One tick, then pause")
            .clicked()
        {
            control.paused = true;
            control.steps += 1;
        }
        if ui
            .button("Reset")
            .on_hover_text("Sew the cover anew, without the opening")
            .clicked()
        {
            sync.restart = true;
            panel.run_requested = false;
            panel.verdict = None;
            panel.alert = false;
        }
    });
    egui::CollapsingHeader::new("test parameters").show(ui, |ui| {
        let mut params = settings.0;
        preset_row(ui, "preset", &mut params, &TEST_PRESETS);
        let mut slider = |value: &mut f32, range, text| {
            ui.add(egui::Slider::new(value, range).text(text));
        };
        slider(&mut params.step, 0.05..=2.0, "advance (edges per tick)");
        slider(&mut params.drag_radius, 0.05..=1.5, "drag reach");
        slider(
            &mut params.stretch_tolerance,
            0.0..=1.0,
            "stretch tolerance (share of the fabric's)",
        );
        ui.add(egui::Slider::new(&mut params.stuck_window, 3..=40).text("stuck after"));
        ui.add(egui::Slider::new(&mut params.settle_ticks, 0..=120).text("wait for tight cloth"));
        ui.add(egui::Slider::new(&mut params.max_iterations, 50..=2000).text("iteration cap"));
        if ui.button("Reset to defaults").clicked() {
            params = UncoverParams::default();
        }
        if params != settings.0 {
            settings.0 = params; // read by the next tick
        }
    });
    if panel.run_requested {
        ui.label("sewing and relaxing the cover…");
    }
    if let Some(test) = running {
        ui.label(format!(
            "iteration {} · {} of {} hull vertices covered · tick {}",
            test.iterations(),
            test.covered_history.last().copied().unwrap_or(0),
            test.ray_count(),
            test.ticks
        ));
    }
    match panel.verdict {
        Some((Verdict::Success, iterations)) => {
            ui.colored_label(
                egui::Color32::from_rgb(110, 220, 120),
                format!("The object comes out ({iterations} iterations)."),
            );
        }
        Some((Verdict::Stuck(reason), iterations)) => {
            ui.colored_label(
                egui::Color32::from_rgb(255, 110, 100),
                format!("Stuck after {iterations} iterations: {reason}. Make the opening larger."),
            );
        }
        None => {}
    }
    if let Some(failure) = &panel.failure {
        ui.colored_label(egui::Color32::from_rgb(255, 110, 100), failure);
    }
}

/// The test's progress and verdict over the 3D view, where it can be watched.
pub fn status_overlay(ctx: &egui::Context, panel: &OpeningPanel, running: Option<&Uncover>) {
    let (text, colour) = match (panel.verdict, running) {
        (Some((Verdict::Success, n)), _) => (
            format!("Uncovering: the object comes out ({n} iterations)"),
            egui::Color32::from_rgb(110, 220, 120),
        ),
        (Some((Verdict::Stuck(_), n)), _) => (
            format!("Uncovering: stuck after {n} iterations"),
            egui::Color32::from_rgb(255, 110, 100),
        ),
        (None, Some(test)) => (
            format!(
                "Uncovering: iteration {}, {} of {} hull vertices covered",
                test.iterations(),
                test.covered_history.last().copied().unwrap_or(0),
                test.ray_count()
            ),
            egui::Color32::from_rgb(230, 230, 230),
        ),
        (None, None) if panel.run_requested => (
            "Uncovering: sewing and relaxing the cover…".to_string(),
            egui::Color32::from_rgb(230, 230, 230),
        ),
        (None, None) => return,
    };
    egui::Area::new("uncover status".into())
        .anchor(egui::Align2::RIGHT_TOP, [-12.0, 12.0])
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.colored_label(colour, egui::RichText::new(text).size(16.0));
            });
        });
}

/// The alert shown when the object is stuck, until dismissed; returns, when the user asks
/// for a larger opening, the stuck one's length (mm) if it is known.
pub fn stuck_alert(
    ctx: &egui::Context,
    panel: &mut OpeningPanel,
    cover: &[Vec3],
) -> Option<Option<f32>> {
    let Some((Verdict::Stuck(reason), iterations)) = panel.verdict else {
        return None;
    };
    if !panel.alert {
        return None;
    }
    let mut larger = None;
    egui::Window::new("The object is stuck")
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::RIGHT_BOTTOM, [-16.0, -16.0])
        .show(ctx, |ui| {
            ui.label(format!("Stuck after {iterations} iterations: {reason}."));
            ui.strong("Make the opening larger: open more seams, or more of each.");
            ui.horizontal(|ui| {
                if ui
                    .button("Suggest a larger opening")
                    .on_hover_text("Find the shortest longer openings that let the object out")
                    .clicked()
                {
                    let ran = Opening::from_seams(cover, &panel.seams, &panel.ran);
                    larger = Some(ran.ok().map(|o| o.length_mm));
                    panel.alert = false;
                }
                if ui.button("OK").clicked() {
                    panel.alert = false;
                }
            });
        });
    larger
}
