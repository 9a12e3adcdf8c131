//! The design as a document in the window ([`crate::document`]): the design the window shows
//! is recorded whenever the pipeline has settled, so every edit (patches, opening, any
//! parameter, pieces and outlines on the pattern) can be undone (Ctrl+Z) and redone
//! (Ctrl+Shift+Z, Ctrl+Y); Ctrl+S saves (asking where the first time), Ctrl+Shift+S saves
//! as, Ctrl+O opens a design; the title shows the file and a dot while there are unsaved
//! changes, which are autosaved beside the file and offered back when it is opened again;
//! opening another design or closing the window with unsaved changes asks first. The top bar
//! holds the same commands, the bottom bar says what is happening, F1 shows the keys.

use super::Workspace;
use super::jobs::Jobs;
use super::opening::OpeningPanel;
use super::print::PrintView;
use crate::document::{Document, EXTENSION};
use crate::project::{Design, SavedSegmentation};
use crate::segment::Segmentation;
use crate::sim::cloth::RelaxSettings;
use crate::sim::uncover::UncoverSettings;
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy::tasks::futures_lite::future::{block_on, poll_once};
use bevy::tasks::{AsyncComputeTaskPool, Task};
use bevy::window::{PrimaryWindow, WindowCloseRequested};
use bevy_egui::egui;
use std::path::PathBuf;

/// The open document and the window's file commands.
#[derive(Resource)]
pub struct DocumentState {
    /// The design and its history.
    pub doc: Document,
    /// A design from undo, redo or open is being put in place: nothing is recorded until
    /// the pipeline has settled on it.
    applying: bool,
    /// A question waiting for an answer.
    prompt: Option<Then>,
    /// An autosave newer than the opened file, offered back.
    recovery: Option<Design>,
    /// A file dialog in flight: what its answer is for.
    dialog: Option<(FileAction, Task<Option<PathBuf>>)>,
    /// The last file command's outcome, for the status bar.
    pub message: Option<String>,
    /// Show the keys and mouse help.
    pub help: bool,
    /// The design file field's text: where Save writes and what Open reads (the dialogs
    /// need a desktop portal, which not every machine has).
    pub path_text: String,
    /// A design to open at launch (`--design`).
    launch: Option<PathBuf>,
}

/// What a file dialog picks a file for.
#[derive(Clone, Copy, Debug, PartialEq)]
enum FileAction {
    Open,
    SaveAs,
}

/// What to do once the user has answered "save the changes?".
#[derive(Clone, Debug, PartialEq)]
enum Then {
    /// Pick a design to open.
    Open,
    /// Open this design.
    OpenPath(PathBuf),
    /// Close the window.
    Quit,
}

impl DocumentState {
    /// A new untitled document for the design the window starts with.
    pub fn new(design: Design) -> Self {
        DocumentState {
            doc: Document::new(design),
            applying: true,
            prompt: None,
            recovery: None,
            dialog: None,
            message: None,
            help: false,
            path_text: format!("design.{EXTENSION}"),
            launch: None,
        }
    }

    /// Opens the design at `path` once the window is up (a bad file shows its error there).
    pub fn opening_at_launch(mut self, path: Option<PathBuf>) -> Self {
        self.launch = path;
        self
    }
}

/// Everything the design is made of, as the window holds it.
#[derive(SystemParam)]
pub struct DesignParts<'w> {
    workspace: ResMut<'w, Workspace>,
    opening: ResMut<'w, OpeningPanel>,
    print: ResMut<'w, PrintView>,
    relax: ResMut<'w, RelaxSettings>,
    uncover: ResMut<'w, UncoverSettings>,
}

impl DesignParts<'_> {
    /// The design as the window shows it.
    fn gather(&self) -> Design {
        let w = &self.workspace;
        Design {
            model: w.model_path.clone(),
            load: w.load,
            cover: w.params.clone(),
            segmentation: w.segmentation.as_ref().map(|s| SavedSegmentation {
                auto: Some(w.auto.clone()),
                mirror: w.mirror,
                labels: s.labels.clone(),
            }),
            flatten: w.flatten,
            opening: self.opening.open.clone(),
            relax: self.relax.0,
            uncover: self.uncover.0,
            pattern: self.print.options.clone(),
            ..Design::default()
        }
    }

    /// Whether the pipeline has settled: nothing loading, building or segmenting, and the
    /// opening follows the current patches.
    fn settled(&self, jobs: &Jobs) -> bool {
        let w = &self.workspace;
        !jobs.busy()
            && w.pending_open.is_none()
            && w.pending_labels.is_none()
            && !w.cover_stale
            && !w.segmentation_stale
            && self.opening.follows(w.segmentation_generation)
    }

    /// Puts `design` in place: the model is opened again if it is another, the cover rebuilt
    /// if its parameters differ, the saved patches applied once it is.
    fn apply(&mut self, design: &Design) {
        let w = &mut self.workspace;
        if design.model != w.model_path || design.load != w.load {
            w.load = design.load;
            match &design.model {
                Some(path) => w.request_open(path.clone()),
                None => w.use_demo(),
            }
        }
        if design.cover != w.params {
            w.params = design.cover.clone();
            w.cover_stale = true;
        }
        w.flatten = design.flatten;
        let labels = w.segmentation.as_ref().map(|s| &s.labels);
        match &design.segmentation {
            Some(saved) if Some(&saved.labels) != labels || w.cover_stale => {
                if let Some(auto) = &saved.auto {
                    w.auto = auto.clone();
                }
                w.mirror = saved.mirror;
                w.pending_labels = Some(saved.labels.clone());
                self.opening.open_with_next_patches(design.opening.clone());
            }
            _ => self.opening.open = design.opening.clone(),
        }
        self.print.options = design.pattern.clone();
        self.relax.0 = design.relax;
        self.uncover.0 = design.uncover;
    }
}

/// Applies saved patches once the cover they were made on is in place (C0 is rebuilt from the
/// same parameters face for face); patches that do not fit it are dropped with a message.
pub fn apply_saved_patches(mut workspace: ResMut<Workspace>, jobs: Res<Jobs>) {
    if workspace.pending_labels.is_none()
        || jobs.busy()
        || workspace.cover_stale
        || workspace.pending_open.is_some()
    {
        return;
    }
    let Some(labels) = workspace.pending_labels.take() else {
        return;
    };
    let Some(geometry) = &workspace.geometry else {
        return;
    };
    let segmentation = Segmentation { labels };
    match crate::segment::validate(&geometry.target, &segmentation) {
        Ok(()) if segmentation.labels.len() == geometry.target.faces.len() => {
            workspace.segmentation = Some(segmentation);
            workspace.segmentation_stale = false;
            workspace.segmentation_generation += 1;
        }
        _ => {
            workspace.error =
                Some("the saved patches do not fit this cover: segmented anew".to_string());
            workspace.segmentation_stale = true;
        }
    }
}

/// Records the design once the pipeline has settled (one undo step per edit) and autosaves
/// unsaved changes.
pub fn record_edits(
    time: Res<Time<Real>>,
    mut state: ResMut<DocumentState>,
    parts: DesignParts,
    jobs: Res<Jobs>,
    tools: Res<super::tools::ToolState>,
) {
    if !parts.settled(&jobs) || tools.mid_stroke() {
        return;
    }
    let design = parts.gather();
    let now = time.elapsed_secs_f64();
    if std::mem::take(&mut state.applying) && design == *state.doc.design() {
        return;
    }
    let fresh = state.doc.path().is_none() && state.doc.can_undo_redo() == (false, false);
    if fresh && state.doc.design().segmentation.is_none() && design.segmentation.is_some() {
        // The first patches of the design the window starts with are where editing starts.
        state.doc = Document::new(design);
        return;
    }
    state.doc.record(design, now);
    if let Err(error) = state.doc.autosave(now) {
        state.message = Some(format!("autosave failed: {error}"));
    }
}

/// The file and history keys: Ctrl+Z, Ctrl+Shift+Z / Ctrl+Y, Ctrl+S, Ctrl+Shift+S, Ctrl+O,
/// F1 (read from egui, whose key events carry the modifiers held with them; not while a text
/// field has the keyboard, whose Ctrl+Z is its own).
fn shortcuts(ctx: &egui::Context, state: &mut DocumentState, parts: &mut DesignParts) {
    if ctx.text_edit_focused() {
        return;
    }
    use egui::{Key, KeyboardShortcut, Modifiers};
    let take = |modifiers, key| {
        ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(modifiers, key)))
    };
    let shifted = Modifiers::COMMAND | Modifiers::SHIFT;
    if take(Modifiers::NONE, Key::F1) {
        state.help = !state.help;
    }
    if take(shifted, Key::Z) || take(Modifiers::COMMAND, Key::Y) {
        step(state, parts, false);
    } else if take(Modifiers::COMMAND, Key::Z) {
        step(state, parts, true);
    } else if take(shifted, Key::S) {
        save(state, true);
    } else if take(Modifiers::COMMAND, Key::S) {
        save(state, false);
    } else if take(Modifiers::COMMAND, Key::O) {
        ask_open(state);
    }
}

/// Undoes (or redoes) one edit and puts the design it gives in place.
fn step(state: &mut DocumentState, parts: &mut DesignParts, back: bool) {
    let design = if back {
        state.doc.undo().cloned()
    } else {
        state.doc.redo().cloned()
    };
    match design {
        Some(design) => {
            parts.apply(&design);
            state.applying = true;
            state.message = Some(if back { "undone" } else { "redone" }.into());
        }
        None => state.message = Some(format!("nothing to {}", if back { "undo" } else { "redo" })),
    }
}

/// Saves to the file in the design file field (the document's own file unless it was
/// changed), or asks where with the file dialog (`ask`: "save as").
fn save(state: &mut DocumentState, ask: bool) {
    let typed = state.path_text.trim();
    if ask || typed.is_empty() {
        dialog(state, FileAction::SaveAs);
        return;
    }
    let path = with_extension(PathBuf::from(typed));
    save_to(state, &path);
}

/// Saves to `path` and says how it went.
fn save_to(state: &mut DocumentState, path: &std::path::Path) {
    state.message = Some(match state.doc.save_as(path) {
        Ok(()) => {
            state.path_text = path.display().to_string();
            format!("saved {}", path.display())
        }
        Err(error) => error.to_string(),
    });
}

/// Opens a design, asking first if there are unsaved changes.
fn ask_open(state: &mut DocumentState) {
    if state.doc.is_dirty() {
        state.prompt = Some(Then::Open);
    } else {
        dialog(state, FileAction::Open);
    }
}

/// Starts a native file dialog for `action` in the background.
fn dialog(state: &mut DocumentState, action: FileAction) {
    if state.dialog.is_some() {
        return;
    }
    let folder = state.doc.path().and_then(|p| p.parent()).map(PathBuf::from);
    let task = AsyncComputeTaskPool::get().spawn(async move {
        let mut picker = rfd::AsyncFileDialog::new().add_filter("Coverwright design", &["json"]);
        if let Some(folder) = folder {
            picker = picker.set_directory(folder);
        }
        let file = match action {
            FileAction::Open => picker.set_title("Open a design").pick_file().await,
            FileAction::SaveAs => {
                picker
                    .set_title("Save the design")
                    .set_file_name(format!("design.{EXTENSION}"))
                    .save_file()
                    .await
            }
        };
        file.map(|f| f.path().to_path_buf())
    });
    state.dialog = Some((action, task));
}

/// Opens the design at `path` in place of the current one (whose unsaved changes the user
/// has already been asked about).
pub fn open_design(state: &mut DocumentState, parts: &mut DesignParts, path: &std::path::Path) {
    match Document::open(path) {
        Ok(doc) => {
            parts.apply(doc.design());
            state.recovery = doc.recovery();
            state.path_text = path.display().to_string();
            state.doc = doc;
            state.applying = true;
            state.message = Some(format!("opened {}", path.display()));
        }
        // Kept with the file commands' outcome: the model's own errors clear once it builds.
        Err(error) => state.message = Some(format!("cannot open the design: {error}")),
    }
}

/// Collects file dialog answers, keeps the title, and handles the window's close button.
pub fn file_tasks(
    mut state: ResMut<DocumentState>,
    mut parts: DesignParts,
    mut closing: MessageReader<WindowCloseRequested>,
    mut window: Single<(Entity, &mut Window), With<PrimaryWindow>>,
    mut commands: Commands,
) {
    if let Some(path) = state.launch.take() {
        open_design(&mut state, &mut parts, &path);
    }
    if let Some((action, task)) = &mut state.dialog
        && let Some(answer) = block_on(poll_once(task))
    {
        let action = *action;
        state.dialog = None;
        match (action, answer) {
            (FileAction::Open, Some(path)) => open_design(&mut state, &mut parts, &path),
            (FileAction::SaveAs, Some(path)) => {
                save_to(&mut state, &with_extension(path));
                if state.prompt == Some(Then::Quit) && !state.doc.is_dirty() {
                    commands.entity(window.0).despawn();
                }
            }
            (_, None) => {}
        }
    }
    if closing.read().count() > 0 {
        if state.doc.is_dirty() {
            state.prompt = Some(Then::Quit);
        } else {
            commands.entity(window.0).despawn();
        }
    }
    let title = state.doc.title();
    if window.1.title != title {
        window.1.title = title;
    }
}

/// `path`, ending in `.cover.json` unless it already ends in `.json`.
fn with_extension(path: PathBuf) -> PathBuf {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        return path;
    }
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{EXTENSION}"));
    path.with_file_name(name)
}

/// The height the top and bottom bars take, for the side panel to start below and end
/// above.
#[derive(Resource, Default, Clone, Copy)]
pub struct BarSpace {
    /// The top bar's height (points).
    pub top: f32,
    /// The bottom bar's height (points).
    pub bottom: f32,
}

/// Draws the top and bottom bars, the unsaved-changes question and the help window; closes
/// the window when the user has answered the question that way.
pub fn bars(
    mut contexts: bevy_egui::EguiContexts,
    mut state: ResMut<DocumentState>,
    mut parts: DesignParts,
    (jobs, background): (Res<Jobs>, Res<super::background::BackgroundTest>),
    mut space: ResMut<BarSpace>,
    window: Single<Entity, With<PrimaryWindow>>,
    mut commands: Commands,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let mut root = egui::Ui::new(
        ctx.clone(),
        "bars".into(),
        egui::UiBuilder::new()
            .layer_id(egui::LayerId::background())
            .max_rect(ctx.viewport_rect()),
    );
    shortcuts(ctx, &mut state, &mut parts);
    let mut quit = false;
    space.top = document_bar(&mut root, &mut state, &mut parts, &mut quit);
    space.bottom = status_bar(&mut root, &state, &parts, &jobs, &background);
    help_window(ctx, &mut state);
    if quit {
        commands.entity(*window).despawn();
    }
    Ok(())
}

/// The top bar: the file, its commands, undo and redo, help; the recovery offer; the
/// unsaved-changes question. Returns the bar's height.
fn document_bar(
    root: &mut egui::Ui,
    state: &mut DocumentState,
    parts: &mut DesignParts,
    quit: &mut bool,
) -> f32 {
    let bar = egui::Panel::top("document").show(root, |ui| {
        ui.horizontal(|ui| {
            ui.strong(state.doc.title().trim_end_matches(" — Coverwright"));
            ui.separator();
            ui.add(
                egui::TextEdit::singleline(&mut state.path_text)
                    .desired_width(220.0)
                    .hint_text(format!("design.{EXTENSION}")),
            )
            .on_hover_text("The design file Save writes and Open reads");
            if ui
                .button("Open")
                .on_hover_text("Open the design file named here")
                .clicked()
            {
                let path = PathBuf::from(state.path_text.trim());
                if state.doc.is_dirty() {
                    state.prompt = Some(Then::OpenPath(path));
                } else {
                    open_design(state, parts, &path);
                }
            }
            if ui
                .button("Save")
                .on_hover_text("Ctrl+S: to the file named here")
                .clicked()
            {
                save(state, false);
            }
            if ui
                .button("Open…")
                .on_hover_text("Ctrl+O: pick a design to open")
                .clicked()
            {
                ask_open(state);
            }
            if ui
                .button("Save as…")
                .on_hover_text("Ctrl+Shift+S")
                .clicked()
            {
                save(state, true);
            }
            ui.separator();
            let (undo, redo) = state.doc.can_undo_redo();
            if ui
                .add_enabled(undo, egui::Button::new("Undo"))
                .on_hover_text("Ctrl+Z")
                .clicked()
            {
                step(state, parts, true);
            }
            if ui
                .add_enabled(redo, egui::Button::new("Redo"))
                .on_hover_text("Ctrl+Shift+Z")
                .clicked()
            {
                step(state, parts, false);
            }
            ui.separator();
            if ui.button("Help").on_hover_text("F1").clicked() {
                state.help = !state.help;
            }
        });
        if let Some(recovered) = state.recovery.clone() {
            ui.horizontal(|ui| {
                ui.colored_label(
                    egui::Color32::from_rgb(240, 190, 80),
                    "An autosave has changes that were never saved.",
                );
                if ui.button("Restore them").clicked() {
                    parts.apply(&recovered);
                    state.doc.restore(recovered, 0.0);
                    state.applying = true;
                    state.recovery = None;
                }
                if ui.button("Discard").clicked() {
                    state.recovery = None;
                }
            });
        }
    });
    let height = bar.response.rect.height();
    let Some(then) = state.prompt.clone() else {
        return height;
    };
    egui::Window::new("Unsaved changes")
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .show(root.ctx(), |ui| {
            ui.label("The design has changes that are not saved. Save them first?");
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() {
                    save(state, false);
                    if !state.doc.is_dirty() {
                        state.prompt = None;
                        go_on(state, parts, then.clone(), quit);
                    }
                }
                if ui.button("Discard them").clicked() {
                    state.prompt = None;
                    go_on(state, parts, then.clone(), quit);
                }
                if ui.button("Cancel").clicked() {
                    state.prompt = None;
                }
            });
        });
    height
}

/// Does what waited for the unsaved-changes question.
fn go_on(state: &mut DocumentState, parts: &mut DesignParts, then: Then, quit: &mut bool) {
    match then {
        Then::Open => dialog(state, FileAction::Open),
        Then::OpenPath(path) => open_design(state, parts, &path),
        Then::Quit => *quit = true,
    }
}

/// The keys and mouse, as the help window lists them.
pub const HELP: &[(&str, &str)] = &[
    ("3D view: drag", "orbit (with the orbit tool)"),
    ("3D view: right-drag / wheel", "pan / zoom"),
    ("draw seam tool: drag", "cut a patch from seam to seam"),
    ("erase seam tool: click", "merge the two patches of a seam"),
    (
        "opening tool: drag along seams",
        "open them (start on an open seam to close instead)",
    ),
    (
        "pull tool: drag the sewn cover",
        "hold it there and pull; it follows as far as the cloth gives",
    ),
    (
        "pull object tool: drag / Shift+drag",
        "pull the object out through the opening / along one axis",
    ),
    (
        "hold tool: click the cover",
        "hold it there (click a hold to let go)",
    ),
    ("pattern view: drag a piece / R", "move it / turn it 15°"),
    (
        "pattern view: drag a stitch point / S",
        "bend the outline / smooth it there",
    ),
    ("pattern view: drag elsewhere / wheel", "pan / zoom"),
    ("Ctrl+Z / Ctrl+Shift+Z, Ctrl+Y", "undo / redo any edit"),
    ("Ctrl+S / Ctrl+Shift+S", "save / save as"),
    ("Ctrl+O", "open a design"),
    ("F1", "this help"),
];

/// The help window, while it is asked for.
fn help_window(ctx: &egui::Context, state: &mut DocumentState) {
    let mut open = state.help;
    egui::Window::new("Keys and mouse")
        .open(&mut open)
        .collapsible(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
        .show(ctx, |ui| {
            egui::Grid::new("help").striped(true).show(ui, |ui| {
                for (keys, what) in HELP {
                    ui.strong(*keys);
                    ui.label(*what);
                    ui.end_row();
                }
            });
        });
    state.help = open;
}

/// The bottom bar: what is happening, the last file command, the last error. Returns its
/// height.
fn status_bar(
    root: &mut egui::Ui,
    state: &DocumentState,
    parts: &DesignParts,
    jobs: &Jobs,
    background: &super::background::BackgroundTest,
) -> f32 {
    let w = &parts.workspace;
    let doing = if w.pending_open.is_some() || jobs.loading() {
        "loading the model…".to_string()
    } else if jobs.building() || w.cover_stale {
        "building the cover…".to_string()
    } else if jobs.segmenting() || w.segmentation_stale || w.pending_labels.is_some() {
        "cutting the cover into patches…".to_string()
    } else if let Some(s) = &w.segmentation {
        let patches = s
            .labels
            .iter()
            .collect::<std::collections::BTreeSet<_>>()
            .len();
        format!("ready · {} · {patches} patches", w.model_name)
    } else {
        format!("ready · {}", w.model_name)
    };
    let bar = egui::Panel::bottom("status").show(root, |ui| {
        ui.horizontal(|ui| {
            ui.label(doing);
            if let super::background::BackgroundStatus::Testing(iteration) = background.status() {
                ui.separator();
                ui.label(format!("testing the opening: iteration {iteration}…"));
            }
            if let Some(message) = &state.message {
                ui.separator();
                ui.label(message);
            }
            if let Some(error) = &w.error {
                ui.separator();
                ui.colored_label(egui::Color32::from_rgb(235, 90, 80), error);
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                ui.small("F1: keys and mouse");
            });
        });
    });
    bar.response.rect.height()
}
