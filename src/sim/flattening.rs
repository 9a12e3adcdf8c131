//! Flattening patches in the background: each patch is an entity with a [`PatchPiece`]; insert
//! a [`FlattenRequest`] and [`start_flattening`] spawns the work on `AsyncComputeTaskPool`;
//! [`poll_flattening`] stores the result ([`Flattened`] or [`FlattenFailed`]) on the entity and
//! writes a [`FlattenFinished`] message. Nothing waits for a task: the frame goes on.

use crate::flatten::{FlatPatch, FlattenError, FlattenOptions, extract_patch, flatten};
use crate::mesh::TriMesh;
use crate::segment::{PatchId, Segmentation};
use bevy::app::{App, Plugin, Update};
use bevy::ecs::prelude::*;
use bevy::tasks::futures::check_ready;
use bevy::tasks::{AsyncComputeTaskPool, Task};

/// One patch of the cover as its own mesh.
#[derive(Component, Clone, Debug)]
pub struct PatchPiece {
    /// The patch.
    pub patch: PatchId,
    /// Its faces in the cover mesh, in the order of `mesh`'s faces.
    pub faces: Vec<u32>,
    /// Its faces and vertices as a mesh of their own.
    pub mesh: TriMesh,
    /// Per vertex of `mesh`, its index in the cover mesh.
    pub cover_vertices: Vec<u32>,
    /// The edges of `mesh` with their 3D lengths, worked out once for whoever draws the
    /// pattern's length ratios every frame.
    pub edges: Vec<([u32; 2], f64)>,
}

impl PatchPiece {
    /// Patch `patch`: its cover faces, its own mesh (faces in the same order) and, per mesh
    /// vertex, the cover vertex.
    pub fn new(patch: PatchId, faces: Vec<u32>, mesh: TriMesh, cover_vertices: Vec<u32>) -> Self {
        let edges = mesh
            .edges()
            .into_iter()
            .map(|[a, b]| {
                let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
                ([a, b], pa.as_dvec3().distance(pb.as_dvec3()))
            })
            .collect();
        PatchPiece {
            patch,
            faces,
            mesh,
            cover_vertices,
            edges,
        }
    }
}

/// Asks for the patch to be flattened with these options.
#[derive(Component, Clone, Copy, Debug)]
pub struct FlattenRequest(pub FlattenOptions);

/// The flattening in flight.
#[derive(Component)]
pub struct FlattenTask(Task<Result<FlatPatch, FlattenError>>);

/// Query filter: patch entities whose flattening is asked for or running.
pub type StillFlattening = Or<(With<FlattenTask>, With<FlattenRequest>)>;

/// The patch's pattern piece.
#[derive(Component, Clone, Debug)]
pub struct Flattened(pub FlatPatch);

/// Why the patch could not be flattened.
#[derive(Component, Clone, Debug)]
pub struct FlattenFailed {
    /// The reason, as the panel shows it.
    pub reason: String,
    /// The pattern would fold over itself: the patch is too curved, and cutting it helps.
    pub folded: bool,
}

/// A patch's flattening finished, one way or the other.
#[derive(Message, Clone, Debug)]
pub struct FlattenFinished {
    /// The patch entity.
    pub entity: Entity,
    /// The patch.
    pub patch: PatchId,
    /// The reason, when it failed.
    pub error: Option<String>,
}

/// Adds the flattening message and systems (in `Update`, start before poll).
pub struct FlattenPlugin;

impl Plugin for FlattenPlugin {
    fn build(&self, app: &mut App) {
        app.add_message::<FlattenFinished>()
            .add_systems(Update, (start_flattening, poll_flattening).chain());
    }
}

/// Spawns one entity per patch of `segmentation`, each asking to be flattened with `options`.
pub fn spawn_patches(
    commands: &mut Commands,
    cover: &TriMesh,
    segmentation: &Segmentation,
    options: FlattenOptions,
) -> Vec<Entity> {
    segmentation
        .patches(cover)
        .iter()
        .map(|patch| {
            let (mesh, cover_vertices) = extract_patch(cover, patch);
            let piece = PatchPiece::new(patch.id, patch.faces.clone(), mesh, cover_vertices);
            commands.spawn((piece, FlattenRequest(options))).id()
        })
        .collect()
}

/// Starts a task for every new request (a newer request replaces a running one).
pub fn start_flattening(
    mut commands: Commands,
    requests: Query<(Entity, &PatchPiece, &FlattenRequest)>,
) {
    let pool = AsyncComputeTaskPool::get();
    for (entity, piece, request) in &requests {
        let (mesh, options) = (piece.mesh.clone(), request.0);
        let task = pool.spawn(async move { flatten(&mesh, &options) });
        commands
            .entity(entity)
            .remove::<FlattenRequest>()
            .insert(FlattenTask(task));
    }
}

/// Moves finished results onto their entities and announces them.
pub fn poll_flattening(
    mut commands: Commands,
    mut tasks: Query<(Entity, &PatchPiece, &mut FlattenTask)>,
    mut finished: MessageWriter<FlattenFinished>,
) {
    for (entity, piece, mut task) in &mut tasks {
        let Some(result) = check_ready(&mut task.0) else {
            continue;
        };
        let mut entity_commands = commands.entity(entity);
        entity_commands.remove::<FlattenTask>();
        let error = match result {
            Ok(flat) => {
                entity_commands
                    .remove::<FlattenFailed>()
                    .insert(Flattened(flat));
                None
            }
            Err(why) => {
                let reason = why.to_string();
                let folded = matches!(why, FlattenError::Unsewable { .. });
                entity_commands.remove::<Flattened>().insert(FlattenFailed {
                    reason: reason.clone(),
                    folded,
                });
                Some(reason)
            }
        };
        finished.write(FlattenFinished {
            entity,
            patch: piece.patch,
            error,
        });
    }
}

/// The patch entities and whether any is still flattening: what the tests sew their cover from.
#[derive(bevy::ecs::system::SystemParam)]
pub struct PatchPieces<'w, 's> {
    pieces: Query<'w, 's, (&'static PatchPiece, Option<&'static Flattened>)>,
    pending: Query<'w, 's, (), StillFlattening>,
}

impl PatchPieces<'_, '_> {
    /// Whether there are patches and every one is flattened (or failed).
    pub fn ready(&self) -> bool {
        self.pending.is_empty() && !self.pieces.is_empty()
    }

    /// Every patch's pattern (see [`patterns_of`]).
    pub fn patterns(&self, patches: &[crate::segment::Patch]) -> Option<crate::flatten::Patterns> {
        patterns_of(patches, self.pieces.iter())
    }
}

/// Every patch's pattern, gathered from the flattened patch entities `pieces` (of the patches
/// `patches`): `None` until every entity has its pattern and is one of `patches` (after a new
/// segmentation, until the entities follow).
pub fn patterns_of<'a>(
    patches: &[crate::segment::Patch],
    pieces: impl IntoIterator<Item = (&'a PatchPiece, Option<&'a Flattened>)>,
) -> Option<crate::flatten::Patterns> {
    let mut patterns = crate::flatten::Patterns {
        patches: Vec::new(),
        meshes: Vec::new(),
        flats: Vec::new(),
    };
    for (piece, flat) in pieces {
        let patch = patches.iter().find(|p| p.id == piece.patch)?;
        patterns.patches.push(patch.clone());
        patterns.meshes.push(piece.mesh.clone());
        patterns.flats.push(flat?.0.clone());
    }
    Some(patterns)
}

/// The sewn cloth of `cover` from the pieces as they will be cut: the flattened patch entities'
/// patterns (see [`patterns_of`]), carried onto the outlines the pattern `options` print with
/// `opening` as hems (smoothing and hand edits included), so the uncovering test judges what
/// gets cut; and those pieces against the floor `floor`. `None` until every patch entity has
/// its pattern; an error when the outlines cannot be made or the pieces do not fit the cover.
pub fn sew_printed<'a>(
    cover: &TriMesh,
    patches: &[crate::segment::Patch],
    pieces: impl IntoIterator<Item = (&'a PatchPiece, Option<&'a Flattened>)>,
    seams: &[crate::segment::Seam],
    opening: &std::collections::BTreeSet<[u32; 2]>,
    options: &crate::pattern::PatternOptions,
    floor: f64,
) -> Option<Result<(crate::cloth::Cloth, crate::pattern::printed::FloorCheck), String>> {
    let patterns = patterns_of(patches, pieces)?;
    let sewn = crate::pattern::tested::sew(cover, &patterns, seams, opening, options, floor);
    Some(sewn.map_err(|e| e.to_string()))
}
