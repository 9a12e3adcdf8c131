//! Background work: loading a model, building its cover, segmenting it, cutting its too curved
//! patches, and the native file dialog, each a task on `AsyncComputeTaskPool`, polled once a
//! frame so the window never waits for them.

use super::Workspace;
use crate::cover::{self, CoverGeometry, CoverParams};
use crate::flatten::split::{SplitCurved, split_curved};
use crate::mesh::io::{self, LoadOptions, Model};
use crate::project::CoverReport;
use crate::segment::Segmentation;
use crate::segment::auto::{AutoOptions, auto_segment};
use crate::segment::symmetry::{find_mirror, symmetrize};
use bevy::prelude::*;
use bevy::tasks::futures_lite::future::{block_on, poll_once};
use bevy::tasks::{AsyncComputeTaskPool, Task};
use std::path::PathBuf;

/// A background task that ends in a value or in the message the status line shows.
type Job<T> = Task<Result<T, String>>;

/// The tasks in flight.
#[derive(Resource, Default)]
pub struct Jobs {
    open: Option<Job<(PathBuf, Model)>>,
    build: Option<(CoverParams, u64, Job<(CoverGeometry, CoverReport)>)>,
    dialog: Option<Task<Option<PathBuf>>>,
    /// Segmenting: for which options and which cover.
    segment: Option<(AutoOptions, u64, Job<Segmentation>)>,
    /// Cutting the too curved patches: of which segmentation (its generation).
    split: Option<(u64, Job<SplitCurved>)>,
}

impl Jobs {
    /// True while a model is loading, a cover is being built, segmented or cut.
    pub fn busy(&self) -> bool {
        self.open.is_some()
            || self.build.is_some()
            || self.segment.is_some()
            || self.split.is_some()
    }

    /// True while the too curved patches are being cut.
    pub fn splitting(&self) -> bool {
        self.split.is_some()
    }

    /// True while a model is loading.
    pub fn loading(&self) -> bool {
        self.open.is_some()
    }

    /// True while a cover is being built.
    pub fn building(&self) -> bool {
        self.build.is_some()
    }

    /// True while a cover is being cut into patches.
    pub fn segmenting(&self) -> bool {
        self.segment.is_some()
    }

    /// Opens the native file dialog in the background (the chosen file is then opened).
    pub fn browse(&mut self) {
        if self.dialog.is_none() {
            self.dialog = Some(AsyncComputeTaskPool::get().spawn(async {
                rfd::AsyncFileDialog::new()
                    .set_title("Open a model")
                    .add_filter("3D models", &["obj", "stl", "ply", "gltf", "glb", "xyz"])
                    .pick_file()
                    .await
                    .map(|file| file.path().to_path_buf())
            }));
        }
    }
}

/// Starts loading a requested file, or building a stale cover when nothing else runs.
pub fn start_jobs(mut workspace: ResMut<Workspace>, mut jobs: ResMut<Jobs>) {
    let pool = AsyncComputeTaskPool::get();
    if jobs.open.is_none()
        && let Some(path) = workspace.pending_open.take()
    {
        let load: LoadOptions = workspace.load;
        jobs.open = Some(pool.spawn(async move {
            io::load(&path, &load)
                .map(|model| (path, model))
                .map_err(|e| e.to_string())
        }));
    }
    if !jobs.busy()
        && !workspace.cover_stale
        && workspace.segmentation_stale
        && let Some(geometry) = &workspace.geometry
    {
        let (auto, cover) = (workspace.auto.clone(), workspace.cover_generation);
        let mesh = geometry.target.clone();
        let task_auto = auto.clone();
        let mirror = workspace.mirror;
        jobs.segment = Some((
            auto,
            cover,
            pool.spawn(async move {
                let segmentation = auto_segment(&mesh, &task_auto).map_err(|e| e.to_string())?;
                Ok(match mirror {
                    Some(mirror) => symmetrize(&mesh, &segmentation, &mirror),
                    None => segmentation,
                })
            }),
        ));
        workspace.segmentation_stale = false;
    }
    if !jobs.busy()
        && std::mem::take(&mut workspace.pending_split)
        && let (Some(geometry), Some(segmentation)) = (&workspace.geometry, &workspace.segmentation)
    {
        let (mesh, segmentation) = (geometry.target.clone(), segmentation.clone());
        let (options, mirror) = (workspace.flatten, workspace.mirror);
        jobs.split = Some((
            workspace.segmentation_generation,
            pool.spawn(async move {
                let mut split =
                    split_curved(&mesh, &segmentation, &options).map_err(|e| e.to_string())?;
                // A cut on one side is made on the other side too.
                if let Some(mirror) = mirror {
                    split.segmentation = symmetrize(&mesh, &split.segmentation, &mirror);
                }
                Ok(split)
            }),
        ));
    }
    if jobs.busy() || !workspace.cover_stale || workspace.points.is_empty() {
        return;
    }
    workspace.cover_stale = false;
    let params = workspace.params.clone();
    let points = workspace.points.clone();
    let task_params = params.clone();
    jobs.build = Some((
        params,
        workspace.model_generation,
        pool.spawn(async move {
            let geometry = cover::build(&points, &task_params).map_err(|e| e.to_string())?;
            let report = CoverReport::new(&geometry, &task_params);
            Ok((geometry, report))
        }),
    ));
}

/// Collects finished tasks into the workspace.
pub fn poll_jobs(mut workspace: ResMut<Workspace>, mut jobs: ResMut<Jobs>) {
    if let Some(task) = &mut jobs.dialog
        && let Some(chosen) = block_on(poll_once(task))
    {
        jobs.dialog = None;
        if let Some(path) = chosen {
            workspace.request_open(path);
        }
    }
    if let Some(task) = &mut jobs.open
        && let Some(result) = block_on(poll_once(task))
    {
        jobs.open = None;
        match result {
            Ok((path, model)) => {
                let name = path.file_name().map_or_else(
                    || path.display().to_string(),
                    |n| n.to_string_lossy().into(),
                );
                workspace.set_model(
                    name,
                    Some(path),
                    Some((model.format, model.unit)),
                    model.points,
                    model.triangles,
                );
            }
            Err(message) => workspace.error = Some(message),
        }
    }
    if let Some((params, generation, task)) = &mut jobs.build
        && let Some(result) = block_on(poll_once(task))
    {
        // The user moved on while it ran: other parameters, or another model (a design
        // opened at start-up replaces the demo while the demo's cover is building, and the
        // demo's cover would end the design's symmetry).
        let moved_on = *params != workspace.params || *generation != workspace.model_generation;
        jobs.build = None;
        if moved_on {
            workspace.cover_stale = true;
            return;
        }
        match result {
            Ok((geometry, report)) => {
                // Symmetry stays on only if the new cover still has the mirror plane.
                if workspace.mirror.is_some() {
                    workspace.mirror = find_mirror(&geometry.hull.mesh, None);
                }
                workspace.geometry = Some(geometry);
                workspace.report = Some(report);
                workspace.error = None;
            }
            Err(message) => {
                workspace.geometry = None;
                workspace.report = None;
                workspace.error = Some(message);
            }
        }
        workspace.cover_generation += 1;
        workspace.segmentation = None;
        // No cover, nothing to cut into patches.
        workspace.segmentation_stale = workspace.geometry.is_some();
        workspace.segmentation_generation += 1;
    }
    if let Some((auto, cover, task)) = &mut jobs.segment
        && let Some(result) = block_on(poll_once(task))
    {
        let current = *auto == workspace.auto && *cover == workspace.cover_generation;
        jobs.segment = None;
        if !current {
            workspace.segmentation_stale = true; // options or cover changed while it ran
            return;
        }
        match result {
            Ok(segmentation) => workspace.segmentation = Some(segmentation),
            Err(message) => workspace.error = Some(message),
        }
        workspace.segmentation_generation += 1;
    }
    if let Some((generation, task)) = &mut jobs.split
        && let Some(result) = block_on(poll_once(task))
    {
        // Patches edited while it ran: the cut no longer fits them.
        let current = *generation == workspace.segmentation_generation;
        jobs.split = None;
        match result {
            Ok(split) if current => apply_split(&mut workspace, split),
            Ok(_) => {
                workspace.error = Some("the patches changed while cutting: Split again".into())
            }
            Err(message) => workspace.error = Some(message),
        }
    }
}

/// Puts the cut patches in place (one undo step, as any edit of the patches), saying which
/// patches no cut could help.
fn apply_split(workspace: &mut Workspace, split: SplitCurved) {
    if !split.still_curved.is_empty() {
        let ids: Vec<String> = split.still_curved.iter().map(|p| p.0.to_string()).collect();
        workspace.error = Some(format!(
            "no cut helped patch(es) {}, or they took the most cuts a patch may: draw a seam through them by hand",
            ids.join(", ")
        ));
    }
    if !split.cuts.is_empty() {
        workspace.segmentation = Some(split.segmentation);
        workspace.segmentation_generation += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flatten::{FlattenOptions, extract_patch, flatten};

    /// Split in the window: the panel's intent is taken by the job system, cut in the
    /// background, and put in place as a new segmentation whose patches all flatten well.
    #[test]
    fn split_cuts_the_too_curved_patches_in_the_background() {
        let camera = crate::mesh::demo::camera();
        let params = CoverParams {
            kind: cover::CoverKind::Draping,
            ..Default::default()
        };
        let geometry = cover::build(&camera.positions, &params).unwrap();
        let auto = AutoOptions {
            patches: 2,
            ..Default::default()
        };
        let segmentation = auto_segment(&geometry.target, &auto).unwrap();
        let mesh = geometry.target.clone();
        let mut app = App::new();
        app.add_plugins(MinimalPlugins)
            .init_resource::<Jobs>()
            .insert_resource(Workspace {
                geometry: Some(geometry),
                segmentation: Some(segmentation.clone()),
                auto,
                flatten: FlattenOptions::default(),
                pending_split: true,
                ..Default::default()
            })
            .add_systems(Update, (start_jobs, poll_jobs).chain());
        for _ in 0..2000 {
            app.update();
            if app.world().resource::<Workspace>().segmentation_generation > 0 {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let workspace = app.world().resource::<Workspace>();
        assert!(!workspace.pending_split, "the intent was taken");
        assert_eq!(workspace.segmentation_generation, 1, "one new segmentation");
        let cut = workspace.segmentation.as_ref().unwrap();
        let before = segmentation.patches(&mesh).len();
        let patches = cut.patches(&mesh);
        assert!(
            patches.len() > before,
            "{} patches, {before} before",
            patches.len()
        );
        for patch in &patches {
            let (piece, _) = extract_patch(&mesh, patch);
            let flat = flatten(&piece, &FlattenOptions::default()).unwrap();
            let stretch = piece
                .edges()
                .iter()
                .map(|&[a, b]| {
                    let (a, b) = (a as usize, b as usize);
                    flat.uv[a].distance(flat.uv[b])
                        / f64::from(piece.positions[a].distance(piece.positions[b]))
                })
                .fold(0.0, f64::max);
            assert!(
                stretch <= 1.5,
                "patch {:?} stretches {stretch:.3}x",
                patch.id
            );
        }
    }

    /// A design opened at start-up replaces the demo while the demo's cover is still
    /// building: that cover is dropped, the design's model gets its own, and the design's
    /// symmetry survives (the demo's cover has no mirror plane, and used to end it).
    #[test]
    fn a_cover_built_for_a_replaced_model_is_dropped_and_symmetry_kept() {
        let corners = (0..8).map(|i| {
            let bit = |b: u32, s: f32| if i & b != 0 { s } else { -s };
            Vec3::new(bit(1, 80.0), bit(2, 45.0), bit(4, 30.0))
        });
        let faces = (0..200).map(|k| {
            let t = k as f32 / 200.0;
            Vec3::new(160.0 * t - 80.0, 45.0, 60.0 * (t * 7.0).fract() - 30.0)
        });
        let model: Vec<Vec3> = corners.chain(faces).collect();
        let params = CoverParams::default();
        let mirror = find_mirror(&cover::build(&model, &params).unwrap().hull.mesh, None);
        assert!(mirror.is_some(), "the box is symmetric");
        let mut workspace = Workspace::default();
        workspace.use_demo();
        let mut app = App::new();
        app.add_plugins(MinimalPlugins)
            .init_resource::<Jobs>()
            .insert_resource(workspace)
            .add_systems(Update, (start_jobs, poll_jobs).chain());
        app.update();
        assert!(
            app.world().resource::<Jobs>().building(),
            "the demo's cover is building"
        );
        // The design is opened: its model installed, its mirror plane set.
        {
            let mut w = app.world_mut().resource_mut::<Workspace>();
            w.set_model("box".into(), None, None, model.clone(), Vec::new());
            w.mirror = mirror;
        }
        for _ in 0..4000 {
            app.update();
            let w = app.world().resource::<Workspace>();
            if w.geometry.is_some() && !w.cover_stale && !app.world().resource::<Jobs>().building()
            {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let w = app.world().resource::<Workspace>();
        let built = w.geometry.as_ref().expect("a cover");
        let extent = built
            .hull
            .mesh
            .positions
            .iter()
            .map(|p| p.x.abs())
            .fold(0.0, f32::max);
        assert!(
            (extent - 80.0).abs() < 1.0,
            "the cover is the box's, not the demo's ({extent})"
        );
        assert_eq!(w.mirror, mirror, "the design's symmetry was ended");
    }
}
