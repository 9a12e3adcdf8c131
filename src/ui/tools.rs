//! The tools on the 3D surface: draw a seam with a left-drag stroke, erase the seam nearest a
//! click (both mirrored when symmetry is on), paint the opening along the seams (a drag opens
//! every seam it passes, or closes them if it starts on an open one), and pull the sewn cover
//! by hand (a drag holds the cloth where it starts and draws it after the pointer while it
//! relaxes, during a test too); the tools that pull the object out by hand are `hand`'s. The
//! camera stays still while a tool is active, and nothing
//! happens while the pointer is over a panel. (Undo and redo are the document's.)

use super::Workspace;
use super::opening::OpeningPanel;
use crate::cloth::pull::Grab;
use crate::mesh::parry_bridge::Surface;
use crate::segment::edit::{draw_seam_mirrored, erase_seam_mirrored};
use crate::sim::cloth::{CoverMesh, Grabbed};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use bevy_egui::input::EguiWantsInput;
use bevy_panorbit_camera::PanOrbitCamera;

/// What a left-drag on the 3D view does.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tool {
    /// Orbit the camera.
    #[default]
    Orbit,
    /// Draw a seam along the stroke.
    Draw,
    /// Erase the seam nearest the click.
    Erase,
    /// Open the seams the drag passes (or close them, if it starts on an open one).
    Open,
    /// Hold the sewn cover and pull it.
    Pull,
    /// Put a hand on the cover, or take one away (see `hand`).
    Hold,
    /// Drag the object out of its cover, the cover held (see `hand`).
    PullObject,
}

/// The seam tools' working state: the stroke in progress and the cover's
/// ray-cast structure (rebuilt when the cover changes).
#[derive(Resource, Default)]
pub struct ToolState {
    /// Surface points of the stroke being drawn.
    pub stroke: Vec<Vec3>,
    picker: Option<(u64, Surface)>,
    /// While painting the opening: whether the drag opens seams (else it closes them).
    painting: Option<bool>,
    /// While pulling: the held point's depth along the view direction.
    pull_depth: Option<f32>,
}

impl ToolState {
    /// Whether a drag is drawing a seam or painting the opening: its edit is one step, so
    /// the document records it when the drag ends.
    pub fn mid_stroke(&self) -> bool {
        !self.stroke.is_empty() || self.painting.is_some()
    }
}

/// The mouse over the 3D view, as the tools read it.
#[derive(SystemParam)]
pub struct Pointer<'w, 's> {
    buttons: Res<'w, ButtonInput<MouseButton>>,
    wants: Option<Res<'w, EguiWantsInput>>,
    window: Single<'w, 's, &'static Window, With<PrimaryWindow>>,
    camera: Single<'w, 's, (&'static Camera, &'static GlobalTransform), With<PanOrbitCamera>>,
}

impl Pointer<'_, '_> {
    /// Whether the left button is down.
    pub(super) fn pressed(&self) -> bool {
        self.buttons.pressed(MouseButton::Left)
    }

    /// Whether the left button went down this frame.
    pub(super) fn just_pressed(&self) -> bool {
        self.buttons.just_pressed(MouseButton::Left)
    }

    /// Whether the pointer is over a panel (or egui has it).
    pub(super) fn over_panel(&self) -> bool {
        let wants = self.wants.as_ref();
        wants.is_some_and(|w| w.wants_pointer_input() || w.is_pointer_over_area())
    }

    /// The ray from the camera through the pointer: origin and direction.
    pub(super) fn ray(&self) -> Option<(Vec3, Vec3)> {
        let (camera, transform) = *self.camera;
        let cursor = self.window.cursor_position()?;
        let ray = camera.viewport_to_world(transform, cursor).ok()?;
        Some((ray.origin, *ray.direction))
    }

    /// The camera's view direction.
    pub(super) fn forward(&self) -> Vec3 {
        *self.camera.1.forward()
    }
}

/// Runs the active tool (undo and redo are the document's: see `document`).
pub fn use_tools(
    tool: Res<Tool>,
    mut state: ResMut<ToolState>,
    mut workspace: ResMut<Workspace>,
    pointer: Pointer,
    mut opening: ResMut<OpeningPanel>,
) {
    let (buttons, over_panel) = (&pointer.buttons, pointer.over_panel());
    let busy = !state.stroke.is_empty() || state.painting.is_some();
    let seam_tool = matches!(*tool, Tool::Draw | Tool::Erase | Tool::Open);
    if !seam_tool || over_panel && !busy {
        return;
    }
    let Some(geometry) = &workspace.geometry else {
        return;
    };
    if state
        .picker
        .as_ref()
        .is_none_or(|(generation, _)| *generation != workspace.cover_generation)
    {
        state.picker = Surface::new(&geometry.target)
            .ok()
            .map(|s| (workspace.cover_generation, s));
    }
    let hit = pointer.ray().and_then(|(origin, direction)| {
        let (_, picker) = state.picker.as_ref()?;
        picker
            .ray_hit(origin, direction, f32::MAX)
            .map(|t| origin + direction * t)
    });
    match *tool {
        Tool::Draw => {
            if buttons.pressed(MouseButton::Left)
                && let Some(p) = hit
            {
                let spacing = workspace
                    .report
                    .as_ref()
                    .map_or(1.0, |r| r.mean_edge_mm * 0.5);
                if state
                    .stroke
                    .last()
                    .is_none_or(|last| last.distance(p) > spacing)
                {
                    state.stroke.push(p);
                }
            }
            if buttons.just_released(MouseButton::Left) && !state.stroke.is_empty() {
                let stroke: Vec<Vec3> = state.stroke.drain(..).collect();
                let mirror = workspace.mirror;
                apply(&mut workspace, |mesh, seg| {
                    draw_seam_mirrored(mesh, seg, &stroke, mirror.as_ref())
                });
            }
        }
        Tool::Erase => {
            if buttons.just_pressed(MouseButton::Left)
                && let Some(p) = hit
            {
                let mirror = workspace.mirror;
                apply(&mut workspace, |mesh, seg| {
                    erase_seam_mirrored(mesh, seg, p, mirror.as_ref())
                });
            }
        }
        Tool::Open => {
            if !buttons.pressed(MouseButton::Left) {
                state.painting = None;
            }
            let reach = workspace
                .report
                .as_ref()
                .map_or(5.0, |r| 2.0 * r.mean_edge_mm);
            let seam = hit.and_then(|p| opening.seam_near(&geometry.target.positions, p, reach));
            if buttons.pressed(MouseButton::Left)
                && let Some(seam) = seam
            {
                let opens = *state.painting.get_or_insert(!opening.is_open(seam));
                opening.set_open(seam, opens);
            }
        }
        Tool::Orbit | Tool::Pull | Tool::Hold | Tool::PullObject => {}
    }
}

/// The pull tool: a press on the sewn cover holds the cloth vertex nearest the point hit
/// ([`Grabbed`]), a drag moves its target in the plane facing the view through that point,
/// a release lets go. A press turns the preview on if it is off.
pub fn pull_by_hand(
    tool: Res<Tool>,
    mut state: ResMut<ToolState>,
    mut workspace: ResMut<Workspace>,
    pointer: Pointer,
    mut cloths: Query<(Entity, &CoverMesh, Option<&mut Grabbed>)>,
    mut commands: Commands,
) {
    let buttons = &pointer.buttons;
    let Ok((entity, cover, grabbed)) = cloths.single_mut() else {
        if *tool == Tool::Pull && buttons.just_pressed(MouseButton::Left) {
            workspace.preview = true;
        }
        return;
    };
    if *tool != Tool::Pull || !buttons.pressed(MouseButton::Left) {
        if grabbed.is_some() {
            commands.entity(entity).remove::<Grabbed>();
        }
        state.pull_depth = None;
        return;
    }
    let Some((origin, direction)) = pointer.ray() else {
        return;
    };
    let forward = pointer.forward();
    match (grabbed, state.pull_depth) {
        (Some(mut grabbed), Some(depth)) => {
            // Where the ray meets the plane facing the view at the held point's depth.
            let t = depth / direction.dot(forward).max(1e-3);
            grabbed.0.target = origin + direction * t;
        }
        (None, None) if buttons.just_pressed(MouseButton::Left) && !pointer.over_panel() => {
            let cloth = &cover.cloth;
            let Some(hit) = Surface::new(&cloth.mesh())
                .ok()
                .and_then(|s| s.ray_hit(origin, direction, f32::MAX))
                .map(|t| origin + direction * t)
            else {
                return;
            };
            let nearest = (0..cloth.positions.len() as u32).min_by(|&a, &b| {
                let d = |v: u32| cloth.positions[v as usize].distance_squared(hit);
                d(a).total_cmp(&d(b))
            });
            let Some(vertex) = nearest else {
                return;
            };
            let size = crate::mesh::Aabb::of(&cloth.positions).map_or(100.0, |b| b.diagonal());
            commands
                .entity(entity)
                .insert(Grabbed(Grab::new(cloth, vertex, PULL_REACH * size)));
            state.pull_depth = Some((hit - origin).dot(forward));
        }
        _ => {}
    }
}

/// How far the cloth around a held point follows it, as a fraction of the cover's size.
const PULL_REACH: f32 = 0.12;

/// The rubber band from the held point to the pointer.
pub fn draw_pull(mut gizmos: Gizmos, cloths: Query<(&CoverMesh, &Grabbed)>) {
    for (cover, grabbed) in &cloths {
        let held = cover.cloth.positions[grabbed.0.vertex as usize];
        gizmos.line(held, grabbed.0.target, Color::srgb(1.0, 0.85, 0.2));
        gizmos.sphere(
            Isometry3d::from_translation(held),
            2.0,
            Color::srgb(1.0, 0.85, 0.2),
        );
    }
}

/// Applies an edit to the current segmentation (the document records it); a refused edit leaves
/// the patches as they were and shows why.
fn apply(
    workspace: &mut Workspace,
    edit: impl FnOnce(
        &crate::mesh::TriMesh,
        &crate::segment::Segmentation,
    ) -> Result<crate::segment::Segmentation, crate::segment::edit::EditError>,
) {
    let (Some(geometry), Some(current)) = (&workspace.geometry, &workspace.segmentation) else {
        return;
    };
    match edit(&geometry.target, current) {
        Ok(next) => {
            workspace.segmentation = Some(next);
            workspace.segmentation_generation += 1;
            workspace.error = None;
        }
        Err(error) => workspace.error = Some(error.to_string()),
    }
}

/// Keeps the orbit camera still while the pointer is over a panel or a seam tool is active.
pub fn hold_camera(
    tool: Res<Tool>,
    wants: Option<Res<EguiWantsInput>>,
    mut camera: Single<&mut PanOrbitCamera>,
) {
    let over_panel = wants.is_some_and(|w| w.wants_pointer_input() || w.is_pointer_over_area());
    let enabled = !over_panel && *tool == Tool::Orbit;
    if camera.enabled != enabled {
        camera.enabled = enabled;
    }
}
