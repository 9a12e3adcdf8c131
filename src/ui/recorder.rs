//! The window's record button: while the uncovering test runs, the 3D view (the window less
//! its panels and bars) is captured at every iteration of the test (or every few ticks of a
//! pull by hand), one simulation tick per frame so that none is skipped; recording stops at
//! the verdict (the object out of the hand) or a second press, and the
//! frames are stamped with the same overlay as the command line's and written in the
//! background by [`crate::video::VideoWriter`] (GIF, MP4 or PNG
//! frames, by the path's extension), as the command line's `uncover --record` writes them.

use super::document::BarSpace;
use super::opening::OpeningPanel;
use super::record::{PULL_TICKS_PER_FRAME, caption, pull_caption, stamp_caption, to_frame};
use super::scene::PanelWidth;
use crate::sim::pull::PullingOut;
use crate::sim::uncover::Uncovering;
use crate::video::{Frame, VideoWriter};
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::tasks::futures_lite::future::{block_on, poll_once};
use bevy::tasks::{AsyncComputeTaskPool, Task};
use bevy::time::TimeUpdateStrategy;
use bevy::window::PrimaryWindow;
use bevy_egui::egui;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// The frames per second a recording is written at.
const FPS: u32 = 10;

/// The record button's state.
#[derive(Resource)]
pub struct Recorder {
    /// Where the video goes (its extension picks the format).
    pub path: String,
    /// What the last recording did.
    pub message: Option<String>,
    state: State,
}

enum State {
    Idle,
    /// Capturing: the view's rectangle (physical pixels), the frames that arrived, how many
    /// were asked for, the iteration (or pull frame) of the last one asked for, and whether
    /// the last has been asked for (the verdict's, or the user's stop).
    Recording {
        rect: [u32; 4],
        frames: Arc<Mutex<Vec<Frame>>>,
        asked: usize,
        last: Option<usize>,
        stopping: bool,
    },
    /// Writing the video.
    Writing(Task<Result<String, String>>),
}

impl Default for Recorder {
    fn default() -> Self {
        Recorder {
            path: "uncover.gif".into(),
            message: None,
            state: State::Idle,
        }
    }
}

impl Recorder {
    /// Whether a recording is being captured.
    pub fn recording(&self) -> bool {
        matches!(self.state, State::Recording { .. })
    }

    /// The record row of the Uncover section: the path and the button (a second press stops).
    pub fn row(&mut self, ui: &mut egui::Ui, panel: &mut OpeningPanel, running: bool) {
        ui.horizontal(|ui| {
            let label = if self.recording() {
                "Stop recording"
            } else {
                "Record"
            };
            let idle = matches!(self.state, State::Idle);
            let button = ui
                .add_enabled(
                    !matches!(self.state, State::Writing(_)),
                    egui::Button::new(label),
                )
                .on_hover_text(
                    "Record the 3D view at every iteration of the test, to the file named here",
                );
            ui.add(egui::TextEdit::singleline(&mut self.path).desired_width(120.0));
            if button.clicked() {
                match &mut self.state {
                    State::Recording { stopping, .. } => *stopping = true,
                    _ if idle => {
                        self.state = State::Recording {
                            rect: [0; 4],
                            frames: Arc::default(),
                            asked: 0,
                            last: None,
                            stopping: false,
                        };
                        self.message = Some("recording…".into());
                        if !running {
                            panel.ask_run();
                        }
                    }
                    _ => {}
                }
            }
        });
        if let Some(message) = &self.message {
            ui.small(message);
        }
    }
}

/// Captures the view at every new iteration (or every few ticks of a pull by hand) while
/// recording, and writes the video once the test has its verdict (the object is out of the
/// hand) or the user stopped, and every frame asked for has arrived.
pub fn record_frames(
    mut commands: Commands,
    mut recorder: ResMut<Recorder>,
    tests: Query<&Uncovering>,
    pulls: Query<&PullingOut>,
    window: Single<&Window, With<PrimaryWindow>>,
    panel: Res<PanelWidth>,
    bars: Res<BarSpace>,
) {
    let recorder = &mut *recorder;
    if let State::Writing(task) = &mut recorder.state {
        if let Some(done) = block_on(poll_once(task)) {
            recorder.message = Some(done.unwrap_or_else(|e| e));
            recorder.state = State::Idle;
        }
        return;
    }
    let State::Recording {
        rect,
        frames,
        asked,
        last,
        stopping,
    } = &mut recorder.state
    else {
        return;
    };
    if *asked == 0 {
        // One tick a frame while recording, so every iteration is drawn.
        commands.insert_resource(TimeUpdateStrategy::FixedTimesteps(1));
        let scale = window.scale_factor();
        let (w, h) = (window.physical_width(), window.physical_height());
        let left = ((panel.0 * scale) as u32).min(w.saturating_sub(16));
        let top = ((bars.top * scale) as u32).min(h.saturating_sub(16));
        let bottom = ((bars.bottom * scale) as u32).min(h - top - 16);
        *rect = [left, top, w - left, h - top - bottom];
    }
    // What is shown now: which frame it is, its overlay, and whether it is the last. A test
    // (or pull) finished before the recording began is not the one to record.
    let test = tests.single().ok().map(|t| {
        let t = &t.0;
        (t.iterations(), caption(t), t.verdict.is_some())
    });
    let pull = pulls.single().ok().map(|p| {
        let p = &p.0;
        let out = p.is_out();
        (p.ticks / PULL_TICKS_PER_FRAME, pull_caption(p, out), out)
    });
    let shown = test.or(pull).filter(|s| *asked > 0 || !s.2);
    if let Some((frame, caption, _)) = &shown
        && *last != Some(*frame)
        && !*stopping
    {
        *last = Some(*frame);
        *asked += 1;
        let (frames, rect, caption) = (frames.clone(), *rect, caption.clone());
        commands.spawn(Screenshot::primary_window()).observe(
            move |captured: On<ScreenshotCaptured>| {
                let mut frame = to_frame(&captured.image).crop(rect);
                stamp_caption(&mut frame, caption.clone());
                frames.lock().expect("frames").push(frame);
            },
        );
    }
    // The last frame is asked for: no more (a pull ticks on after the object is out).
    *stopping |= shown.is_some_and(|s| s.2);
    let arrived = frames.lock().expect("frames").len();
    if !*stopping || arrived < *asked {
        return;
    }
    commands.insert_resource(TimeUpdateStrategy::Automatic);
    let frames = std::mem::take(&mut *frames.lock().expect("frames"));
    let path = PathBuf::from(recorder.path.trim());
    recorder.message = Some(format!("writing {} frames…", frames.len()));
    recorder.state = State::Writing(AsyncComputeTaskPool::get().spawn(async move {
        let first = frames.first().ok_or("no frame was recorded")?;
        let mut writer = VideoWriter::create(&path, first.width, first.height, FPS)
            .map_err(|e| e.to_string())?;
        for frame in &frames {
            writer.push(frame).map_err(|e| e.to_string())?;
        }
        let path = writer.finish().map_err(|e| e.to_string())?;
        Ok(format!(
            "wrote {} ({} frames)",
            path.display(),
            frames.len()
        ))
    }));
}
