//! Frame pacing: the window draws every frame it can only while something on screen moves
//! (the sewn cover simulating, the camera easing toward where it was sent); otherwise it
//! updates on every input and at least [`IDLE_WAIT`] apart, often enough to poll background
//! jobs and draw their progress. A window waiting on a flattening, the advisor's search or the
//! user leaves the CPU to that work: on a laptop that is battery, and where the view is drawn
//! in software (as under Xvfb) the search ran twice as long beside a window drawing flat out.

use crate::sim::cloth::{CoverMesh, SimControl};
use bevy::prelude::*;
use bevy::winit::{UpdateMode, WinitSettings};
use bevy_panorbit_camera::PanOrbitCamera;
use std::time::Duration;

/// The longest an idle window goes between updates (a job finishing shows within this).
pub const IDLE_WAIT: Duration = Duration::from_millis(100);

/// Sets how often the window updates: as Bevy's default while something moves, every input
/// and every [`IDLE_WAIT`] otherwise (focused or not).
pub fn pace_frames(
    control: Res<SimControl>,
    cloths: Query<(), With<CoverMesh>>,
    cameras: Query<&PanOrbitCamera>,
    mut settings: ResMut<WinitSettings>,
) {
    let moving = control.ticking() && !cloths.is_empty() || cameras.iter().any(easing);
    let wanted = if moving {
        WinitSettings::game()
    } else {
        WinitSettings {
            focused_mode: UpdateMode::reactive(IDLE_WAIT),
            unfocused_mode: UpdateMode::reactive(IDLE_WAIT),
        }
    };
    // Set only on a change: a resource written every frame would read as changed every frame.
    if settings.focused_mode != wanted.focused_mode
        || settings.unfocused_mode != wanted.unfocused_mode
    {
        *settings = wanted;
    }
}

/// Whether the orbit camera is still on its way to where it was sent (it eases there over
/// several frames, and snaps once close).
fn easing(camera: &PanOrbitCamera) -> bool {
    !camera.initialized
        || camera.force_update
        || camera.yaw != Some(camera.target_yaw)
        || camera.pitch != Some(camera.target_pitch)
        || camera.radius != Some(camera.target_radius)
        || camera.focus != camera.target_focus
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::Cloth;

    /// The modes (focused, unfocused) the app is left in after one update.
    fn modes_after(app: &mut App) -> (UpdateMode, UpdateMode) {
        app.update();
        let settings = app.world().resource::<WinitSettings>();
        (settings.focused_mode, settings.unfocused_mode)
    }

    /// Flat out while the cloth simulates or the camera eases, and at most every
    /// [`IDLE_WAIT`] (and on input) when the cloth is paused, gone, and the camera still.
    #[test]
    fn the_window_draws_flat_out_only_while_something_moves() {
        let mut app = App::new();
        app.insert_resource(WinitSettings::game())
            .init_resource::<SimControl>()
            .add_systems(Update, pace_frames);
        let idle = (
            UpdateMode::reactive(IDLE_WAIT),
            UpdateMode::reactive(IDLE_WAIT),
        );
        let game = WinitSettings::game();
        let moving = (game.focused_mode, game.unfocused_mode);
        assert_eq!(moving.0, UpdateMode::Continuous, "flat out when focused");
        assert_eq!(modes_after(&mut app), idle, "nothing there");

        let empty = Cloth {
            positions: Vec::new(),
            faces: Vec::new(),
            rest: Vec::new(),
            piece: Vec::new(),
            edges: Vec::new(),
        };
        let cloth = app.world_mut().spawn(CoverMesh::new(empty)).id();
        assert_eq!(modes_after(&mut app), moving, "cloth relaxing");
        app.world_mut().resource_mut::<SimControl>().paused = true;
        assert_eq!(modes_after(&mut app), idle, "cloth paused");
        app.world_mut().resource_mut::<SimControl>().steps = 1;
        assert_eq!(modes_after(&mut app), moving, "a step pending");
        app.world_mut().resource_mut::<SimControl>().steps = 0;
        app.world_mut().despawn(cloth);

        let still = PanOrbitCamera {
            initialized: true,
            yaw: Some(0.5),
            target_yaw: 0.5,
            pitch: Some(0.2),
            target_pitch: 0.2,
            radius: Some(300.0),
            target_radius: 300.0,
            ..Default::default()
        };
        let camera = app.world_mut().spawn(still.clone()).id();
        assert_eq!(modes_after(&mut app), idle, "camera at rest");
        app.world_mut()
            .get_mut::<PanOrbitCamera>(camera)
            .unwrap()
            .target_yaw = 0.6;
        assert_eq!(modes_after(&mut app), moving, "camera easing");
        *app.world_mut().get_mut::<PanOrbitCamera>(camera).unwrap() = still;
        assert_eq!(modes_after(&mut app), idle, "camera there");
    }
}
