//! `--screenshot PATH`: after a number of frames (and once the cover is built, or a step has failed, and with
//! `--uncover` once the test has its verdict, with `--suggest` once the advisor's search ends,
//! with `--pull-object` once a pull by hand is over), save the window to a PNG and quit. Used for the README and to check the GUI under Xvfb.

use super::Workspace;
use super::advisor::AdvisorPanel;
use super::hand::HandState;
use super::jobs::Jobs;
use super::opening::OpeningPanel;
use super::pattern::PatchSync;
use crate::sim::cloth::ClothStats;
use crate::sim::flattening::StillFlattening;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use std::path::PathBuf;

/// When and where to take the screenshot.
#[derive(Resource)]
pub struct ScreenshotPlan {
    path: PathBuf,
    frames_left: u32,
    taken_at: Option<u32>,
    /// Wait for the uncovering test's verdict.
    verdict: bool,
    /// Wait for the advisor's search to end.
    advice: bool,
    /// Wait for a pull by hand to be over.
    hand: bool,
}

impl ScreenshotPlan {
    /// A screenshot to `path` after `frames` frames (and the test's verdict, if `verdict`;
    /// the advisor's suggestions, if `advice`; a pull by hand over, if `hand`).
    pub fn new(path: PathBuf, frames: u32, verdict: bool, advice: bool, hand: bool) -> Self {
        ScreenshotPlan {
            path,
            frames_left: frames,
            taken_at: None,
            verdict,
            advice,
            hand,
        }
    }
}

/// With the preview on, the screenshot waits for this many relaxation ticks.
const PREVIEW_TICKS: u64 = 120;

/// Counts frames down, takes the screenshot when the cover is ready, and exits a few frames
/// later, once it has been written.
#[expect(
    clippy::too_many_arguments,
    reason = "a Bevy system: it waits on every stage the screenshot shows"
)]
pub fn take_screenshot(
    mut plan: ResMut<ScreenshotPlan>,
    workspace: Res<Workspace>,
    jobs: Res<Jobs>,
    mut commands: Commands,
    mut exit: MessageWriter<AppExit>,
    sync: Res<PatchSync>,
    flattening: Query<(), StillFlattening>,
    cloth: Res<ClothStats>,
    opening: Res<OpeningPanel>,
    advisor: Res<AdvisorPanel>,
    pull: HandState,
) {
    if let Some(frames_since) = plan.taken_at.as_mut() {
        *frames_since += 1;
        if *frames_since > 20 && plan.path.exists() {
            exit.write(AppExit::Success);
        }
        return;
    }
    plan.frames_left = plan.frames_left.saturating_sub(1);
    // A step that failed (a cover refused, say) shows its reason: nothing more will come.
    let failed = !jobs.busy() && flattening.is_empty() && workspace.error.is_some();
    let ready = failed
        || !jobs.busy()
            && !workspace.cover_stale
            && !workspace.segmentation_stale
            && sync.generation == Some(workspace.segmentation_generation)
            && flattening.is_empty()
            && (!workspace.preview || cloth.ticks >= PREVIEW_TICKS)
            && !opening.run_requested
            && (!plan.verdict || opening.verdict.is_some())
            && (!plan.advice || advisor.finished())
            && (!plan.hand || pull.over());
    if plan.frames_left == 0 && ready {
        let _ = std::fs::remove_file(&plan.path);
        commands
            .spawn(Screenshot::primary_window())
            .observe(save_to_disk(plan.path.clone()));
        plan.taken_at = Some(0);
    }
}
