//! The seam tools on the 3D surface: draw a seam with a left-drag stroke, erase the seam
//! nearest a click (both mirrored when symmetry is on), open or close the seam nearest a click
//! for the opening. The camera stays still while a tool is active, and nothing happens while
//! the pointer is over a panel. (Undo and redo are the document's.)

use super::Workspace;
use super::opening::OpeningPanel;
use crate::mesh::parry_bridge::Surface;
use crate::segment::edit::{draw_seam_mirrored, erase_seam_mirrored};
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
    /// Open (or close again) the seam nearest the click.
    Open,
}

/// The seam tools' working state: the stroke in progress and the cover's
/// ray-cast structure (rebuilt when the cover changes).
#[derive(Resource, Default)]
pub struct ToolState {
    /// Surface points of the stroke being drawn.
    pub stroke: Vec<Vec3>,
    picker: Option<(u64, Surface)>,
}

/// Runs the active tool (undo and redo are the document's: see `document`).
pub fn use_tools(
    tool: Res<Tool>,
    mut state: ResMut<ToolState>,
    mut workspace: ResMut<Workspace>,
    buttons: Res<ButtonInput<MouseButton>>,
    wants: Option<Res<EguiWantsInput>>,
    window: Single<&Window, With<PrimaryWindow>>,
    camera: Single<(&Camera, &GlobalTransform), With<PanOrbitCamera>>,
    mut opening: ResMut<OpeningPanel>,
) {
    let over_panel = wants.is_some_and(|w| w.wants_pointer_input() || w.is_pointer_over_area());
    if *tool == Tool::Orbit || over_panel && state.stroke.is_empty() {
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
    let hit = window.cursor_position().and_then(|cursor| {
        let (camera, transform) = *camera;
        let ray = camera.viewport_to_world(transform, cursor).ok()?;
        let (origin, direction) = (ray.origin, *ray.direction);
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
            if buttons.just_pressed(MouseButton::Left)
                && let Some(p) = hit
            {
                let reach = workspace
                    .report
                    .as_ref()
                    .map_or(5.0, |r| 2.0 * r.mean_edge_mm);
                if let Some(seam) = opening.seam_near(&geometry.target.positions, p, reach) {
                    opening.toggle(seam);
                }
            }
        }
        Tool::Orbit => {}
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
