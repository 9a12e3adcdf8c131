//! The pipeline's state in the panel: each step's own condition read off the window's
//! resources, combined by [`crate::pipeline::states`] so that what an upstream change makes
//! out of date shows as stale, and drawn as a coloured badge in the step's header.

use super::Workspace;
use super::background::{BackgroundStatus, BackgroundTest, Finding};
use super::jobs::Jobs;
use super::opening::OpeningPanel;
use super::pattern::{FlattenStatus, PatchSync};
use super::print::PrintView;
use crate::cloth::uncover::Verdict;
use crate::cover::CoverKind;
use crate::pipeline::{Own, State, Step};
use bevy_egui::egui;

/// What the steps' conditions are read from.
pub struct StepFacts<'a> {
    /// The model, cover and patches.
    pub workspace: &'a Workspace,
    /// The background jobs.
    pub jobs: &'a Jobs,
    /// The patches' flattening.
    pub flat: &'a FlattenStatus<'a>,
    /// Which patches the pattern entities are for.
    pub patch_sync: &'a PatchSync,
    /// The opening.
    pub opening: &'a OpeningPanel,
    /// The background uncovering test.
    pub background: &'a BackgroundTest,
    /// The printed pattern and its export.
    pub print: &'a PrintView,
}

/// Each step's own condition, in [`crate::pipeline::STEPS`] order.
pub fn own_conditions(f: &StepFacts) -> [Own; 7] {
    let w = f.workspace;
    let model = if w.pending_open.is_some() || f.jobs.loading() {
        Own::Running
    } else if !w.points.is_empty() {
        Own::Done
    } else {
        Own::Absent
    };
    let cover = match (&w.geometry, f.jobs.building() || w.cover_stale) {
        (_, true) if f.jobs.building() => Own::Running,
        (Some(_), true) => Own::Outdated,
        (None, true) => Own::Running,
        (Some(_), false) => Own::Done,
        (None, false) if w.error.is_some() => Own::Failed,
        (None, false) => Own::Absent,
    };
    let redoing_patches = w.segmentation_stale || w.pending_labels.is_some();
    let patches = match (&w.segmentation, f.jobs.segmenting() || redoing_patches) {
        (_, true) if f.jobs.segmenting() => Own::Running,
        (Some(_), true) => Own::Outdated,
        (None, true) => Own::Running,
        (Some(_), false) => Own::Done,
        (None, false) => Own::Absent,
    };
    let for_patches = f.patch_sync.generation == Some(w.segmentation_generation);
    let pattern = if f.flat.running > 0 {
        Own::Running
    } else if !f.flat.failed.is_empty() {
        Own::Failed
    } else if f.flat.done.is_empty() {
        Own::Absent
    } else if for_patches {
        Own::Done
    } else {
        Own::Outdated
    };
    let draping = w.params.kind == CoverKind::Draping;
    let opening = if draping {
        Own::Skipped
    } else if f.opening.open.is_empty() {
        Own::Absent
    } else if f.opening.follows(w.segmentation_generation) {
        Own::Done
    } else {
        Own::Outdated
    };
    let uncover = match f.background.status() {
        _ if draping => Own::Skipped,
        BackgroundStatus::Idle => Own::Absent,
        BackgroundStatus::Waiting | BackgroundStatus::Testing(_) => Own::Running,
        BackgroundStatus::Found(Finding::Verdict(Verdict::Success, ..)) => Own::Done,
        BackgroundStatus::Found(_) => Own::Failed,
    };
    let export = f.print.export_condition(w, f.flat.done.len(), f.opening);
    [model, cover, patches, pattern, opening, uncover, export]
}

/// A word for a step's header more precise than its state's, where there is one.
pub fn detail(step: Step, state: State, background: &BackgroundTest) -> Option<&'static str> {
    match (step, state, background.status()) {
        (Step::Uncover, State::Ready, _) => Some("comes out"),
        (Step::Uncover, State::Failed, BackgroundStatus::Found(Finding::Verdict(..))) => {
            Some("stuck")
        }
        (Step::Uncover, State::Working, _) => Some("testing"),
        _ => None,
    }
}

/// The badge colour of a state.
fn colour(state: State) -> egui::Color32 {
    match state {
        State::Ready => egui::Color32::from_rgb(110, 220, 120),
        State::Working => egui::Color32::from_rgb(120, 180, 255),
        State::Stale => egui::Color32::from_rgb(240, 190, 80),
        State::Missing | State::NotNeeded => egui::Color32::from_gray(150),
        State::Failed => egui::Color32::from_rgb(255, 110, 100),
    }
}

/// A step's section: a header with its name and state badge (`word`, else the state's
/// label), open at first if `open`, around `add`.
pub fn section(
    ui: &mut egui::Ui,
    step: Step,
    state: State,
    word: Option<&str>,
    open: bool,
    add: impl FnOnce(&mut egui::Ui),
) {
    section_opened(ui, step, state, word, open, false, add);
}

/// [`section`], opened this frame whatever the user left it at when `reveal`.
pub fn section_opened(
    ui: &mut egui::Ui,
    step: Step,
    state: State,
    word: Option<&str>,
    open: bool,
    reveal: bool,
    add: impl FnOnce(&mut egui::Ui),
) {
    let mut header = egui::text::LayoutJob::default();
    let style = ui.style();
    let strong = egui::TextFormat {
        color: style.visuals.strong_text_color(),
        font_id: egui::TextStyle::Body.resolve(style),
        ..Default::default()
    };
    header.append(step.name(), 0.0, strong.clone());
    let badge = egui::TextFormat {
        color: colour(state),
        ..strong
    };
    header.append(word.unwrap_or(state.label()), 8.0, badge);
    egui::CollapsingHeader::new(header)
        .id_salt(step.name())
        .default_open(open)
        .open(reveal.then_some(true))
        .show(ui, add);
}
