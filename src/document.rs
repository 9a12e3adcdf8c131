//! The design open in the window as a document: the [`Design`] (the same file the CLI
//! writes), where it is saved, whether it has unsaved changes, undo and redo over every edit,
//! and an autosave sidecar that a crash cannot take with it.
//!
//! Plain data and no window: the window records the design it shows every frame
//! ([`Document::record`]) and applies what undo, redo and open give back. Changes to the same
//! part of the design in quick succession (a slider being dragged, a stroke being drawn) are
//! one undo step.

use crate::project::{Design, DesignError};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Changes to the same parts of the design closer together than this (seconds) are one step.
pub const MERGE_SECONDS: f64 = 1.0;

/// How often unsaved changes are written to the autosave sidecar (seconds).
pub const AUTOSAVE_SECONDS: f64 = 30.0;

/// Undo steps kept.
pub const UNDO_DEPTH: usize = 200;

/// The extension design documents are saved with.
pub const EXTENSION: &str = "cover.json";

/// The open design and its history.
#[derive(Clone, Debug)]
pub struct Document {
    design: Design,
    path: Option<PathBuf>,
    saved: Design,
    undo: Vec<Design>,
    redo: Vec<Design>,
    /// The parts the last recorded change touched, and when.
    last: Option<(Vec<&'static str>, f64)>,
    /// When the sidecar was last written.
    autosaved: Option<f64>,
}

impl Document {
    /// A new, unsaved document holding `design` (not dirty: nothing was changed yet).
    pub fn new(design: Design) -> Self {
        Document {
            saved: design.clone(),
            design,
            path: None,
            undo: Vec::new(),
            redo: Vec::new(),
            last: None,
            autosaved: None,
        }
    }

    /// Opens the design saved at `path`.
    pub fn open(path: &Path) -> Result<Self, DesignError> {
        let design = Design::open(path)?;
        Ok(Document {
            path: Some(path.to_path_buf()),
            ..Document::new(design)
        })
    }

    /// The design as it stands.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// Where it is saved, if it has been.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Whether it differs from what was last saved or opened.
    pub fn is_dirty(&self) -> bool {
        self.design != self.saved
    }

    /// The window title: the file's name (or "untitled"), a dot when there are unsaved changes.
    pub fn title(&self) -> String {
        let name = self.path.as_deref().and_then(Path::file_name).map_or_else(
            || "untitled".to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let dirty = if self.is_dirty() { " •" } else { "" };
        format!("{name}{dirty} — Coverwright")
    }

    /// Records the design as it now is, at `now` seconds: a change becomes an undo step, merged
    /// into the previous one if it touched the same parts less than [`MERGE_SECONDS`] later.
    /// Returns whether anything changed.
    pub fn record(&mut self, design: Design, now: f64) -> bool {
        if design == self.design {
            return false;
        }
        let parts = changed_parts(&self.design, &design);
        // Continuous edits merge (parameters, dragged pieces); patches and openings are
        // edited in discrete strokes and clicks, one step each.
        let continuous = parts.iter().all(|p| !DISCRETE.contains(p));
        let merge = continuous
            && self.redo.is_empty()
            && matches!(&self.last, Some((last, at)) if *last == parts && now - at < MERGE_SECONDS);
        let before = std::mem::replace(&mut self.design, design);
        if !merge {
            self.undo.push(before);
            if self.undo.len() > UNDO_DEPTH {
                self.undo.remove(0);
            }
        }
        self.redo.clear();
        self.last = Some((parts, now));
        true
    }

    /// Steps back one edit; returns the design to show.
    pub fn undo(&mut self) -> Option<&Design> {
        let previous = self.undo.pop()?;
        self.redo
            .push(std::mem::replace(&mut self.design, previous));
        self.last = None;
        Some(&self.design)
    }

    /// Steps forward again after an undo; returns the design to show.
    pub fn redo(&mut self) -> Option<&Design> {
        let next = self.redo.pop()?;
        self.undo.push(std::mem::replace(&mut self.design, next));
        self.last = None;
        Some(&self.design)
    }

    /// Whether there is an edit to undo, and one to redo.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        (!self.undo.is_empty(), !self.redo.is_empty())
    }

    /// Saves to `path` (atomically: a failed write leaves the earlier file whole), which
    /// becomes the document's path, and removes the autosave sidecar.
    pub fn save_as(&mut self, path: &Path) -> Result<(), DesignError> {
        self.design.save(path)?;
        let sidecar = self.autosave_path();
        self.path = Some(path.to_path_buf());
        self.saved = self.design.clone();
        for stale in [sidecar, self.autosave_path()] {
            let _ = std::fs::remove_file(stale);
        }
        Ok(())
    }

    /// Where unsaved changes are autosaved: beside the document (`NAME.autosave`), or for an
    /// untitled one in the user's data folder.
    pub fn autosave_path(&self) -> PathBuf {
        match &self.path {
            Some(path) => {
                let mut name = path.file_name().unwrap_or_default().to_os_string();
                name.push(".autosave");
                path.with_file_name(name)
            }
            None => data_dir().join(format!("untitled.{EXTENSION}.autosave")),
        }
    }

    /// Writes the design to the autosave sidecar when it has unsaved changes and the last
    /// autosave is [`AUTOSAVE_SECONDS`] old; returns the file written, if one was.
    pub fn autosave(&mut self, now: f64) -> Result<Option<PathBuf>, DesignError> {
        let due = self.autosaved.is_none_or(|at| now - at >= AUTOSAVE_SECONDS);
        if !self.is_dirty() || !due {
            return Ok(None);
        }
        let path = self.autosave_path();
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder).map_err(|source| DesignError::Io {
                path: folder.to_path_buf(),
                source,
            })?;
        }
        self.design.save(&path)?;
        self.autosaved = Some(now);
        Ok(Some(path))
    }

    /// An autosaved design newer than the document's file (or, untitled, any) and different
    /// from it: what a crash left unsaved, to offer back.
    pub fn recovery(&self) -> Option<Design> {
        let sidecar = self.autosave_path();
        let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        let newer = match &self.path {
            Some(path) => modified(&sidecar)? >= modified(path).unwrap_or(SystemTime::UNIX_EPOCH),
            None => sidecar.exists(),
        };
        let design = newer.then(|| Design::open(&sidecar).ok()).flatten()?;
        (design != self.design).then_some(design)
    }

    /// Takes the recovered design as the current one (an undoable, unsaved change).
    pub fn restore(&mut self, design: Design, now: f64) {
        self.record(design, now);
        self.last = None;
    }
}

/// Parts of the design whose every change is an undo step of its own.
const DISCRETE: [&str; 3] = ["model", "segmentation", "opening"];

/// The parts of the design that differ between `a` and `b`, by field name.
pub fn changed_parts(a: &Design, b: &Design) -> Vec<&'static str> {
    let mut parts = Vec::new();
    let mut check = |name, differs: bool| {
        if differs {
            parts.push(name);
        }
    };
    check("model", a.model != b.model || a.load != b.load);
    check("cover", a.cover != b.cover);
    check("segmentation", a.segmentation != b.segmentation);
    check("flatten", a.flatten != b.flatten);
    check("opening", a.opening != b.opening);
    check("relax", a.relax != b.relax);
    check("uncover", a.uncover != b.uncover);
    check("pattern", a.pattern != b.pattern);
    parts
}

/// The user's data folder for Coverwright (`$XDG_DATA_HOME/coverwright`, else
/// `~/.local/share/coverwright`, else the temporary folder).
fn data_dir() -> PathBuf {
    let home = std::env::var_os("XDG_DATA_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")));
    home.unwrap_or_else(std::env::temp_dir).join("coverwright")
}
