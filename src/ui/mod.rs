//! The designer window (feature `gui`): a 3D view with an orbit camera showing the model and
//! its cover, and an egui side panel to open a model and set the cover's parameters.
//!
//! [`UiPlugin`] adds:
//! - resources [`Workspace`] (the loaded model and the current cover) and [`ViewOptions`];
//! - systems that start background jobs (loading, cover building, the file dialog) on
//!   `AsyncComputeTaskPool` and poll them, so the window never freezes;
//! - the scene systems that turn the current cover into meshes, and the panel;
//! - the seam tools (draw, erase, undo, redo) on the 3D surface;
//! - the patch entities of [`crate::sim`], flattened in the background, and the 2D pattern view;
//! - the sewn-cover preview: the patterns sewn into cloth that relaxes every fixed tick;
//! - the opening (picked on the seams) and the uncovering test run on the sewn cover, and
//!   again in the background whenever the opening changes; the advisor that suggests where
//!   the zipper should go; the object pulled out by hand, the cover held (`hand`);
//! - [`record`]: videos of the uncovering test and of a pull rendered without a window, and the record
//!   button that captures the window's view;
//! - the design as a document: save, open, undo and redo of every edit, autosave, the top
//!   and bottom bars and the help window;
//! - `pacing`: frames drawn flat out only while something moves.

mod advisor;
mod background;
mod document;
mod hand;
mod jobs;
mod nesting;
mod opening;
mod pacing;
mod panel;
mod pattern;
mod preview;
mod print;
pub mod record;
mod recorder;
mod scene;
mod screenshot;
mod steps;
mod tools;

use crate::cover::{CoverGeometry, CoverParams};
use crate::flatten::FlattenOptions;
use crate::mesh::io::{Format, LoadOptions, Unit};
use crate::project::CoverReport;
use crate::segment::Segmentation;
use crate::segment::auto::AutoOptions;
use crate::segment::symmetry::Mirror;
use crate::sim::SimPlugin;
use bevy::prelude::*;
use bevy_egui::{EguiPlugin, EguiPrimaryContextPass};
use bevy_panorbit_camera::{PanOrbitCameraPlugin, PanOrbitCameraSystemSet};
use std::path::PathBuf;

/// How the window was asked to start.
#[derive(Clone, Debug, Default)]
pub struct Launch {
    /// A model file to open instead of the demo camera.
    pub model: Option<PathBuf>,
    /// Save a screenshot here after `frames` frames, then quit.
    pub screenshot: Option<PathBuf>,
    /// Frames to wait before the screenshot.
    pub frames: u32,
    /// The cover parameters to start with.
    pub cover: CoverParams,
    /// Open the pattern view at start.
    pub pattern: bool,
    /// How to flatten the patches at start.
    pub flatten: FlattenOptions,
    /// Show the sewn-cover preview at start.
    pub preview: bool,
    /// The opening to start with (seams of the first patches).
    pub open: Vec<crate::cloth::opening::OpenSeam>,
    /// Run the uncovering test at start.
    pub uncover: bool,
    /// Open the pattern view as printed at start.
    pub printed: bool,
    /// Suggest openings at start.
    pub suggest: bool,
    /// Start with the pull object tool (and the preview).
    pub pull_object: bool,
    /// A saved design to open at start (in place of the model and options above).
    pub design: Option<PathBuf>,
}

/// Opens the designer window and runs until it is closed.
pub fn run(launch: Launch) {
    App::new()
        .insert_resource(ClearColor(Color::srgb(0.16, 0.17, 0.19)))
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "Coverwright".into(),
                resolution: (1280, 800).into(),
                ..default()
            }),
            // Closing with unsaved changes asks first (see `document`).
            close_when_requested: false,
            ..default()
        }))
        .add_plugins((
            EguiPlugin::default(),
            PanOrbitCameraPlugin,
            SimPlugin,
            UiPlugin { launch },
        ))
        .run();
}

/// The designer's systems and resources (see the module docs).
pub struct UiPlugin {
    /// How the window was asked to start.
    pub launch: Launch,
}

impl Plugin for UiPlugin {
    fn build(&self, app: &mut App) {
        let mut workspace = Workspace {
            auto: AutoOptions {
                patches: panel::default_patches(self.launch.cover.kind),
                ..Default::default()
            },
            params: self.launch.cover.clone(),
            flatten: self.launch.flatten,
            preview: self.launch.preview || self.launch.uncover || self.launch.pull_object,
            ..Default::default()
        };
        // The demo stays in place if the requested model cannot be opened.
        workspace.use_demo();
        if let Some(path) = &self.launch.model {
            workspace.request_open(path.clone());
        }
        app.insert_resource(workspace)
            .insert_resource(opening::OpeningPanel::at_launch(
                &self.launch.open,
                self.launch.uncover,
            ))
            .insert_resource(pattern::PatternView::new(
                self.launch.pattern || self.launch.printed,
            ))
            .init_resource::<pattern::PatchSync>()
            .insert_resource(print::PrintView::new(self.launch.printed))
            .init_resource::<preview::PreviewSync>()
            .init_resource::<ViewOptions>()
            .init_resource::<jobs::Jobs>()
            .init_resource::<background::BackgroundTest>()
            .insert_resource(advisor::AdvisorPanel::at_launch(self.launch.suggest))
            .init_resource::<recorder::Recorder>()
            .insert_resource(
                document::DocumentState::new(Default::default())
                    .opening_at_launch(self.launch.design.clone()),
            )
            .init_resource::<document::BarSpace>()
            .add_systems(Startup, (scene::setup, opening::configure_gizmos))
            // After egui has asked to draw again (in PostUpdate).
            .add_systems(Last, pacing::pace_frames)
            .add_systems(
                Update,
                (
                    jobs::start_jobs,
                    jobs::poll_jobs,
                    document::apply_saved_patches,
                    pattern::sync_patches,
                    pattern::report_failures,
                    preview::sync_preview,
                    opening::follow_patches,
                    opening::start_requested_test,
                    opening::read_verdicts,
                    background::run_background_test,
                    advisor::run_advisor,
                    recorder::record_frames,
                    scene::show_model,
                    scene::show_cover,
                    (
                        preview::show_preview,
                        hand::follow_object_pose,
                        hand::follow_pull,
                    )
                        .chain(),
                    opening::draw_opening,
                    scene::apply_view_options,
                    document::record_edits,
                    document::file_tasks,
                )
                    .chain(),
            )
            .insert_resource(if self.launch.pull_object {
                tools::Tool::PullObject
            } else {
                tools::Tool::default()
            })
            .init_resource::<tools::ToolState>()
            .init_resource::<hand::HandPull>()
            .add_systems(
                Update,
                (
                    tools::hold_camera.before(PanOrbitCameraSystemSet),
                    tools::use_tools,
                    tools::pull_by_hand,
                    tools::draw_pull,
                    hand::pull_object_by_hand,
                    hand::hold_by_hand,
                    hand::draw_hands,
                ),
            )
            .add_systems(
                EguiPrimaryContextPass,
                (document::bars, panel::side_panel, pattern::pattern_window).chain(),
            );
        if let Some(path) = &self.launch.screenshot {
            app.insert_resource(screenshot::ScreenshotPlan::new(
                path.clone(),
                self.launch.frames,
                self.launch.uncover,
                self.launch.suggest,
                self.launch.pull_object,
            ))
            .add_systems(Update, screenshot::take_screenshot);
        }
    }
}

/// The model being designed for and its current cover: what the panel edits and the scene shows.
#[derive(Resource, Default)]
pub struct Workspace {
    /// Display name of the model.
    pub model_name: String,
    /// The model file, `None` for the demo.
    pub model_path: Option<PathBuf>,
    /// How the model file is read.
    pub load: LoadOptions,
    /// The model's points (mm, y up).
    pub points: Vec<Vec3>,
    /// The format and unit the model file was read in (`None` for the demo), so the panel can
    /// say how large it would be in each unit.
    pub read_as: Option<(Format, Unit)>,
    /// The model's triangles, for display.
    pub triangles: Vec<[u32; 3]>,
    /// Bumped whenever a new model is in place, so the scene reframes.
    pub model_generation: u64,
    /// The cover parameters as the user set them.
    pub params: CoverParams,
    /// The cover built for `params`, once ready.
    pub geometry: Option<CoverGeometry>,
    /// Its measurements.
    pub report: Option<CoverReport>,
    /// Bumped whenever `geometry` changes.
    pub cover_generation: u64,
    /// A path to open, set by the panel and picked up by the job system.
    pub pending_open: Option<PathBuf>,
    /// Cut the patches too curved to flatten well: set by the panel's Split, picked up by the
    /// job system.
    pub pending_split: bool,
    /// The path field's text.
    pub path_text: String,
    /// True when the cover no longer matches `params`.
    pub cover_stale: bool,
    /// How to segment the cover automatically.
    pub auto: AutoOptions,
    /// The cover's patches, once segmented.
    pub segmentation: Option<Segmentation>,
    /// True when the patches no longer match the cover or `auto`.
    pub segmentation_stale: bool,
    /// Bumped whenever `segmentation` changes.
    pub segmentation_generation: u64,
    /// The mirror plane patches and hand edits are kept symmetric across, when symmetry is on.
    pub mirror: Option<Mirror>,
    /// How the patches are flattened.
    pub flatten: FlattenOptions,
    /// Show the sewn cover relaxing instead of C0.
    pub preview: bool,
    /// Patch labels of a design being put in place, applied once its cover is built.
    pub pending_labels: Option<Vec<crate::segment::PatchId>>,
    /// The last error, shown in the panel.
    pub error: Option<String>,
}

impl Workspace {
    /// Puts the built-in demo camera in place.
    pub fn use_demo(&mut self) {
        let demo = crate::mesh::demo::camera();
        self.set_model("demo camera".into(), None, None, demo.positions, demo.faces);
    }

    /// Asks for `path` to be loaded in the background.
    pub fn request_open(&mut self, path: PathBuf) {
        self.path_text = path.display().to_string();
        self.pending_open = Some(path);
    }

    /// Installs a loaded model and marks its cover for rebuilding.
    pub fn set_model(
        &mut self,
        name: String,
        path: Option<PathBuf>,
        read_as: Option<(Format, Unit)>,
        points: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
    ) {
        self.model_name = name;
        self.model_path = path;
        self.read_as = read_as;
        self.points = points;
        self.triangles = triangles;
        self.model_generation += 1;
        self.geometry = None;
        self.report = None;
        self.cover_stale = true;
        self.error = None;
    }
}

/// What the 3D view shows.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct ViewOptions {
    /// Draw the model.
    pub show_model: bool,
    /// Draw the cover C0 as a see-through surface.
    pub cover_surface: bool,
    /// Draw the cover's triangle edges.
    pub cover_wireframe: bool,
    /// Opacity of the cover surface, 0 to 1.
    pub cover_opacity: f32,
    /// Colour the cover by patch and draw the seams.
    pub show_patches: bool,
}

impl Default for ViewOptions {
    fn default() -> Self {
        ViewOptions {
            show_model: true,
            cover_surface: true,
            cover_wireframe: false,
            cover_opacity: 0.55,
            show_patches: true,
        }
    }
}
