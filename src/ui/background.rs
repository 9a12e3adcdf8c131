//! The uncovering test in the background (the paper's future work): whenever the opening, the
//! patches, their patterns or the test's parameters change, the whole test runs again on a
//! freshly sewn cover in a task on `AsyncComputeTaskPool`, and the Uncover section shows its
//! verdict within moments while the 3D view goes on relaxing. It runs the steps a Run in the
//! window runs ([`PrintedCover::test`], [`PREVIEW_TICKS`] ticks of relaxation, then the cut),
//! so the two verdicts agree.

use super::Workspace;
use super::opening::OpeningPanel;
use super::preview::PreviewSync;
use super::print::{Outlines, PrintView, printing};
use crate::cloth::opening::OpenSeam;
use crate::cloth::relax::RelaxParams;
use crate::cloth::uncover::{UncoverParams, Verdict};
use crate::cover::CoverKind;
use crate::pattern::printed::{FloorCheck, TOO_SHORT};
use crate::pattern::tested::PrintedCover;
use crate::segment::Seam;
use crate::sim::cloth::RelaxSettings;
use crate::sim::flattening::PatchPieces;
use crate::sim::uncover::{PREVIEW_TICKS, UncoverSettings};
use bevy::prelude::*;
use bevy::tasks::futures_lite::future::{block_on, poll_once};
use bevy::tasks::{AsyncComputeTaskPool, Task};
use bevy_egui::egui;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// How long the inputs must stay unchanged before a test starts (seconds), so dragging a
/// slider does not start a test per frame.
const SETTLE_SECONDS: f64 = 0.3;

/// What any test of the cover as it is depends on, besides the opening: a verdict (or the
/// advisor's suggestions) holds while these do.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverInputs {
    /// The segmentation generation.
    segmentation: u64,
    /// The patterns' generation (see [`PreviewSync::patterns`]).
    patterns: u64,
    /// The test's parameters.
    params: UncoverParams,
    /// The relaxation's parameters.
    relaxation: RelaxParams,
    /// The pattern's smoothing passes and hand edits: the cloth is sewn from the pieces as
    /// they will be cut.
    outlines: Outlines,
    /// The floor the printed pieces are checked against.
    floor: f64,
}

impl CoverInputs {
    /// The inputs as they are now.
    pub fn now(
        workspace: &Workspace,
        sync: &PreviewSync,
        relax: &RelaxSettings,
        uncover: &UncoverSettings,
        print: &PrintView,
    ) -> CoverInputs {
        CoverInputs {
            segmentation: workspace.segmentation_generation,
            patterns: sync.patterns(),
            params: uncover.0,
            relaxation: relax.0,
            outlines: print.outlines(),
            floor: workspace.flatten.min_ratio,
        }
    }

    /// The cover these inputs test, ready for any opening of the seams `seams`: `None`
    /// until the cover, its patches and every pattern are in place.
    pub fn printed_cover(
        &self,
        workspace: &Workspace,
        seams: &[Seam],
        pieces: &PatchPieces,
    ) -> Option<PrintedCover> {
        let (geometry, segmentation) = (
            workspace.geometry.as_ref()?,
            workspace.segmentation.as_ref()?,
        );
        let patterns = pieces.patterns(&segmentation.patches(&geometry.target))?;
        Some(PrintedCover {
            cover: geometry.target.clone(),
            guide: geometry.guide.mesh.clone(),
            patterns,
            seams: seams.to_vec(),
            options: printing(&self.outlines),
            floor: self.floor,
            uncover: self.params,
            relax: self.relaxation,
        })
    }
}

/// What a background verdict is for: it is current while these are.
#[derive(Clone, Debug, PartialEq)]
pub struct TestInputs {
    /// The cover as it is.
    cover: CoverInputs,
    /// The opening.
    open: Vec<OpenSeam>,
}

/// What a finished background test found.
#[derive(Clone, Debug, PartialEq)]
pub enum Finding {
    /// Its verdict and the iterations it took, and the printed pieces it sewed against the
    /// floor.
    Verdict(Verdict, usize, FloorCheck),
    /// Why it could not run.
    Failed(String),
}

/// The background test as the panel shows it.
#[derive(Clone, Debug, PartialEq)]
pub enum BackgroundStatus<'a> {
    /// Switched off, or nothing to test (no opening, a draping cover, patterns not ready).
    Idle,
    /// The inputs changed: a test starts once they settle.
    Waiting,
    /// Testing the current inputs; the iteration it has reached.
    Testing(usize),
    /// The finding for the current inputs.
    Found(&'a Finding),
}

/// A test in flight.
struct Running {
    inputs: TestInputs,
    task: Task<Finding>,
    /// Set to stop it early (its inputs are out of date).
    stop: Arc<AtomicBool>,
    /// The iteration it has reached.
    iteration: Arc<AtomicUsize>,
}

/// The background test's state.
#[derive(Resource)]
pub struct BackgroundTest {
    /// Test in the background whenever the inputs change.
    pub enabled: bool,
    /// The inputs as they are now (`None`: nothing to test), and since when (seconds).
    current: Option<(TestInputs, f64)>,
    running: Option<Running>,
    /// The latest finding and what it was for.
    latest: Option<(TestInputs, Finding)>,
}

impl Default for BackgroundTest {
    fn default() -> Self {
        BackgroundTest {
            enabled: true,
            current: None,
            running: None,
            latest: None,
        }
    }
}

impl BackgroundTest {
    /// What to show for the current inputs.
    pub fn status(&self) -> BackgroundStatus<'_> {
        let Some((current, _)) = self.current.as_ref().filter(|_| self.enabled) else {
            return BackgroundStatus::Idle;
        };
        match (&self.latest, &self.running) {
            (Some((inputs, finding)), _) if inputs == current => BackgroundStatus::Found(finding),
            (_, Some(running)) if running.inputs == *current => {
                BackgroundStatus::Testing(running.iteration.load(Ordering::Relaxed))
            }
            _ => BackgroundStatus::Waiting,
        }
    }

    /// Notes the inputs as they are at time `now` (seconds); a change restarts the settling
    /// time and stops a test of other inputs.
    fn observe(&mut self, inputs: Option<TestInputs>, now: f64) {
        if self.current.as_ref().map(|(i, _)| i) == inputs.as_ref() {
            return;
        }
        self.current = inputs.map(|i| (i, now));
        if let Some(running) = &self.running
            && self.current.as_ref().map(|(i, _)| i) != Some(&running.inputs)
        {
            running.stop.store(true, Ordering::Relaxed);
        }
    }

    /// The inputs to start a test for at time `now`, if one is due: current, settled, not
    /// tested yet, and nothing running.
    fn due(&self, now: f64) -> Option<&TestInputs> {
        let (inputs, since) = self.current.as_ref()?;
        let tested = self.latest.as_ref().is_some_and(|(i, _)| i == inputs);
        (self.enabled && !tested && self.running.is_none() && now - since >= SETTLE_SECONDS)
            .then_some(inputs)
    }
}

/// Collects a finished test, notes the inputs, and starts a test when one is due.
#[allow(clippy::too_many_arguments)]
pub fn run_background_test(
    time: Res<Time<Real>>,
    workspace: Res<Workspace>,
    panel: Res<OpeningPanel>,
    sync: Res<PreviewSync>,
    relax: Res<RelaxSettings>,
    uncover: Res<UncoverSettings>,
    print: Res<PrintView>,
    pieces: PatchPieces,
    mut background: ResMut<BackgroundTest>,
) {
    let background = &mut *background;
    if let Some(running) = &mut background.running
        && let Some(finding) = block_on(poll_once(&mut running.task))
    {
        let running = background.running.take().expect("polled above");
        if !running.stop.load(Ordering::Relaxed) {
            background.latest = Some((running.inputs, finding));
        }
    }
    let ready = pieces.ready();
    let inputs = (workspace.params.kind == CoverKind::Wrapping
        && ready
        && !panel.open.is_empty()
        && workspace.segmentation.is_some()
        && panel.follows(workspace.segmentation_generation))
    .then(|| TestInputs {
        cover: CoverInputs::now(&workspace, &sync, &relax, &uncover, &print),
        open: panel.open.clone(),
    });
    let now = time.elapsed_secs_f64();
    background.observe(inputs, now);
    let Some(inputs) = background.due(now).cloned() else {
        return;
    };
    let Some(bench) = inputs
        .cover
        .printed_cover(&workspace, &panel.seams, &pieces)
    else {
        return;
    };
    let (stop, iteration) = (
        Arc::new(AtomicBool::new(false)),
        Arc::new(AtomicUsize::new(0)),
    );
    let (task_stop, task_iteration) = (stop.clone(), Arc::clone(&iteration));
    let open = inputs.open.clone();
    let task = AsyncComputeTaskPool::get().spawn(async move {
        let keep_going = |test: &crate::cloth::uncover::Uncover| {
            task_iteration.store(test.iterations(), Ordering::Relaxed);
            !task_stop.load(Ordering::Relaxed)
        };
        match bench.test(&open, PREVIEW_TICKS, keep_going) {
            Ok(tested) => match tested.test.verdict {
                Some(verdict) => Finding::Verdict(verdict, tested.test.iterations(), tested.check),
                None => Finding::Failed("stopped".into()),
            },
            Err(e) => Finding::Failed(e.to_string()),
        }
    });
    background.running = Some(Running {
        inputs,
        task,
        stop,
        iteration,
    });
}

/// The background test's line in the Opening section: its switch and the verdict for the
/// opening as it is.
pub fn background_line(ui: &mut egui::Ui, background: &mut BackgroundTest) {
    let (green, red) = (
        egui::Color32::from_rgb(110, 220, 120),
        egui::Color32::from_rgb(255, 110, 100),
    );
    ui.horizontal(|ui| {
        ui.checkbox(&mut background.enabled, "test it")
            .on_hover_text(
                "Run the uncovering test in the background whenever the opening changes",
            );
        match background.status() {
            BackgroundStatus::Idle => {}
            BackgroundStatus::Waiting => {
                ui.label("testing soon…");
            }
            BackgroundStatus::Testing(iteration) => {
                ui.spinner();
                ui.label(format!("testing: iteration {iteration}"));
            }
            BackgroundStatus::Found(Finding::Verdict(Verdict::Success, n, _)) => {
                ui.colored_label(green, format!("comes out ({n} iterations)"));
            }
            BackgroundStatus::Found(Finding::Verdict(Verdict::Stuck(reason), n, _)) => {
                ui.colored_label(red, format!("stuck after {n} iterations: {reason}"));
            }
            BackgroundStatus::Found(Finding::Failed(why)) => {
                ui.colored_label(red, why);
            }
        }
    });
    // The test sews the pieces as printed; say where they fall below the floor.
    if let BackgroundStatus::Found(Finding::Verdict(_, _, check)) = background.status() {
        for line in check.lines() {
            ui.colored_label(
                egui::Color32::from_rgb(255, 190, 90),
                format!("printed {line}"),
            )
            .on_hover_text(format!("The test sews the pieces as printed: {TOO_SHORT}"));
        }
    }
}
