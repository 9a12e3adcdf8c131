//! The sewn-cover preview: once every patch is flattened, the patterns are sewn back into one
//! cloth ([`crate::sim::cloth`]) that relaxes against the hull every fixed tick, and the 3D
//! view shows it in place of C0. The panel tunes the relaxation live.

use super::Workspace;
use super::opening::OpeningPanel;
use super::print::{Outlines, PrintView, printing};
use super::scene::{CoverSurface, CoverWireframe, SeamLines, lines, patch_mesh, strain_mesh};
use crate::sim::cloth::RelaxSettings;
use crate::sim::cloth::{ClothStats, CoverMesh, HullCollider};
use crate::sim::flattening::{
    FlattenFinished, Flattened, PatchPiece, StillFlattening, sew_printed,
};
use crate::sim::pull::PullingOut;
use crate::sim::uncover::{UncoverSettings, Uncovering};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

/// Which patterns the preview was sewn from.
#[derive(Resource, Default)]
pub struct PreviewSync {
    /// Bumped whenever a flattening finishes.
    patterns: u64,
    /// What the current cloth was sewn from: the segmentation generation, the patterns', and
    /// the pattern's smoothing and hand edits (the preview sews the pieces as printed).
    sewn: Option<(u64, u64, Outlines)>,
    /// Set by the panel's reset button: sew anew from C0.
    pub restart: bool,
    /// Cloths sewn so far.
    sewings: u64,
}

impl PreviewSync {
    /// The patterns' generation: bumped whenever a flattening finishes.
    pub fn patterns(&self) -> u64 {
        self.patterns
    }

    /// How many times a cloth has been sewn: a new one is in place once this has grown.
    pub fn sewings(&self) -> u64 {
        self.sewings
    }
}

/// The patch entities, as the preview reads them.
#[derive(SystemParam)]
pub struct Patterns<'w, 's> {
    finished: MessageReader<'w, 's, FlattenFinished>,
    pieces: Query<'w, 's, (&'static PatchPiece, Option<&'static Flattened>)>,
    pending: Query<'w, 's, (), StillFlattening>,
}

/// The preview's own entities: the cloth and the hull collider.
type PreviewEntities<'w, 's> = Query<'w, 's, Entity, Or<(With<CoverMesh>, With<HullCollider>)>>;

/// Sews the cloth when the preview is on and the patterns are ready (again after any
/// change), and removes it when the preview is off.
pub fn sync_preview(
    mut commands: Commands,
    workspace: Res<Workspace>,
    mut sync: ResMut<PreviewSync>,
    print: Res<PrintView>,
    opening: Res<OpeningPanel>,
    mut patterns: Patterns,
    existing: PreviewEntities,
    mut stats: ResMut<ClothStats>,
) {
    let Patterns {
        finished,
        pieces,
        pending,
    } = &mut patterns;
    if finished.read().count() > 0 {
        sync.patterns += 1;
    }
    let wanted = (
        workspace.segmentation_generation,
        sync.patterns,
        print.outlines(),
    );
    // While an outline is dragged, the cloth sewn before the drag stays (sewn anew after).
    let same = sync.sewn.as_ref() == Some(&wanted) || (sync.sewn.is_some() && print.editing());
    let current = workspace.preview && same && !sync.restart;
    if current {
        return;
    }
    if sync.sewn.is_some() {
        existing.iter().for_each(|e| commands.entity(e).despawn());
        sync.sewn = None;
    }
    let ready = pending.is_empty() && !pieces.is_empty();
    if !workspace.preview || !ready {
        return;
    }
    let (Some(geometry), Some(segmentation)) = (&workspace.geometry, &workspace.segmentation)
    else {
        return;
    };
    if !opening.follows(workspace.segmentation_generation) {
        return; // the seams of these patches are not known yet
    }
    // The pieces as printed, before any opening is cut (the test hems it).
    let options = printing(&wanted.2);
    let sewn = sew_printed(
        &geometry.target,
        &segmentation.patches(&geometry.target),
        pieces.iter(),
        &opening.seams,
        &Default::default(),
        &options,
        workspace.flatten.min_ratio,
    );
    let Some(Ok((cloth, _))) = sewn else {
        return;
    };
    let Ok(collider) = HullCollider::new(&geometry.guide.mesh) else {
        return;
    };
    commands.spawn(CoverMesh::new(cloth));
    commands.spawn(collider);
    *stats = ClothStats::default();
    sync.sewn = Some(wanted);
    sync.restart = false;
    sync.sewings += 1;
}

/// The cover's mesh entities: surface, wireframe and seam lines.
type CoverLayers<'w, 's> = Query<
    'w,
    's,
    (
        &'static Mesh3d,
        Has<CoverSurface>,
        Has<CoverWireframe>,
        Has<SeamLines>,
    ),
>;

/// The cloth as the preview draws it, with the test or pull that cut it.
type ShownCloth<'a> = (
    &'a CoverMesh,
    Option<&'a Uncovering>,
    Option<&'a PullingOut>,
);

/// Draws the relaxing cloth in place of C0 (the cover's surface, wireframe and seams follow
/// it every frame); once a test has cut it, each face keeps the colour of the patch it came
/// from; while the object is pulled out by hand, the surface shows the cloth's strain.
pub fn show_preview(
    workspace: Res<Workspace>,
    cloth: Option<Single<ShownCloth>>,
    limit: (Res<UncoverSettings>, Res<RelaxSettings>),
    mut meshes: ResMut<Assets<Mesh>>,
    layers: CoverLayers,
) {
    let (Some(cloth), Some(segmentation)) = (cloth, &workspace.segmentation) else {
        return;
    };
    let (cover, test, pull) = *cloth;
    let cloth = &cover.cloth;
    let labels = &segmentation.labels;
    let cut = test
        .map(|t| &t.0.face_origin)
        .or(pull.map(|p| &p.0.face_origin));
    let face_labels: Vec<_> = match cut {
        Some(face_origin) => face_origin.iter().map(|&f| labels[f as usize]).collect(),
        None if cloth.faces.len() == labels.len() => labels.clone(),
        None => return,
    };
    let mesh = cloth.mesh();
    for (handle, surface, wireframe, seam_lines) in &layers {
        let Some(mut asset) = meshes.get_mut(&handle.0) else {
            continue;
        };
        if surface && pull.is_some() {
            *asset = strain_mesh(cloth, limit.0.0.strain_limit(&limit.1.0));
        } else if surface {
            *asset = patch_mesh(&mesh, face_labels.iter().copied());
        } else if wireframe {
            let edges: Vec<[u32; 2]> = cloth.edges.iter().map(|e| e.vertices).collect();
            *asset = lines(&mesh, &edges);
        } else if seam_lines {
            let seams: Vec<[u32; 2]> = cloth
                .edges
                .iter()
                .filter(|e| e.seam)
                .map(|e| e.vertices)
                .collect();
            *asset = lines(&mesh, &seams);
        }
    }
}
