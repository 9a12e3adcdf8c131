//! Frame pacing: the window draws every frame it can only while something in it moves (the
//! sewn cover relaxing or under test, which it does until paused; the camera easing toward
//! where it was sent); otherwise it updates on every input and at least [`IDLE_WAIT`] apart,
//! often enough to poll background jobs and draw their progress, egui's own requests to draw
//! again (a spinner asks every frame) waiting for that too. A window waiting on a flattening,
//! the advisor's search or the user leaves the CPU to that work: on a laptop that is battery,
//! and where the view is drawn in software (as under Xvfb) the search ran 1.4 times as long
//! beside a window drawing flat out.

use crate::sim::cloth::{CoverMesh, SimControl};
use bevy::prelude::*;
use bevy::window::RequestRedraw;
use bevy::winit::{UpdateMode, WinitSettings};
use bevy_panorbit_camera::PanOrbitCamera;
use std::time::Duration;

/// The longest an idle window goes between updates (a job finishing shows within this).
pub const IDLE_WAIT: Duration = Duration::from_millis(100);

/// Sets how often the window updates: as Bevy's default while something moves, every input
/// and every [`IDLE_WAIT`] otherwise (focused or not), this frame's requests to draw again at
/// once dropped. Runs last in the frame, after egui has made its requests.
pub fn pace_frames(
    control: Res<SimControl>,
    cloths: Query<(), With<CoverMesh>>,
    cameras: Query<&PanOrbitCamera>,
    mut settings: ResMut<WinitSettings>,
    mut redraws: ResMut<Messages<RequestRedraw>>,
) {
    let moving = control.ticking() && !cloths.is_empty() || cameras.iter().any(easing);
    let wanted = if moving {
        WinitSettings::game()
    } else {
        redraws.clear();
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

/// How near its target the camera counts as there, as a share of its distance from its focus
/// (and in radians): it eases there over several frames and snaps only part of the way (its
/// focus's x alone), so the rest can stay a rounding error off for good.
const ARRIVED: f32 = 1e-4;

/// Whether the orbit camera is still on its way to where it was sent.
fn easing(camera: &PanOrbitCamera) -> bool {
    let off = |now: Option<f32>, target: f32, scale: f32| {
        now.is_none_or(|now| (now - target).abs() > ARRIVED * scale)
    };
    let scale = camera.target_radius.abs().max(f32::MIN_POSITIVE);
    !camera.initialized
        || camera.force_update
        || off(camera.yaw, camera.target_yaw, 1.0)
        || off(camera.pitch, camera.target_pitch, 1.0)
        || off(camera.radius, camera.target_radius, scale)
        || camera.focus.distance(camera.target_focus) > ARRIVED * scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth::Cloth;

    /// The modes (focused, unfocused) the app is left in after one update, whether the update
    /// changed them, and whether a request to draw again survived it.
    fn after_update(app: &mut App) -> ((UpdateMode, UpdateMode), bool, bool) {
        let written = |app: &App| {
            let settings = app.world().get_resource_ref::<WinitSettings>().unwrap();
            settings.last_changed()
        };
        let before = written(app);
        app.world_mut().write_message(RequestRedraw);
        app.update();
        let settings = app.world().resource::<WinitSettings>();
        let modes = (settings.focused_mode, settings.unfocused_mode);
        let redraw = !app.world().resource::<Messages<RequestRedraw>>().is_empty();
        (modes, written(app) != before, redraw)
    }

    /// Flat out while the cloth simulates or the camera eases, and otherwise every input
    /// and ten times a second, focused or not, a request to draw again dropped; the settings
    /// are written only when they change.
    #[test]
    fn the_window_draws_flat_out_only_while_something_moves() {
        let mut app = App::new();
        app.insert_resource(WinitSettings::game())
            .init_resource::<SimControl>()
            .add_message::<RequestRedraw>()
            .add_systems(Update, pace_frames);
        let tenth = UpdateMode::reactive(Duration::from_millis(100));
        let idle = ((tenth, tenth), false, false);
        let game = WinitSettings::game();
        let moving = ((game.focused_mode, game.unfocused_mode), false, true);
        assert_eq!(moving.0.0, UpdateMode::Continuous, "flat out when focused");
        let (modes, changed, _) = after_update(&mut app);
        assert_eq!((modes, changed), (idle.0, true), "nothing there: changed");
        assert_eq!(after_update(&mut app), idle, "still nothing: left alone");

        let empty = Cloth {
            positions: Vec::new(),
            faces: Vec::new(),
            rest: Vec::new(),
            piece: Vec::new(),
            edges: Vec::new(),
        };
        let cloth = app.world_mut().spawn(CoverMesh::new(empty)).id();
        after_update(&mut app);
        assert_eq!(after_update(&mut app), moving, "cloth relaxing");
        app.world_mut().resource_mut::<SimControl>().paused = true;
        after_update(&mut app);
        assert_eq!(after_update(&mut app), idle, "cloth paused");
        app.world_mut().resource_mut::<SimControl>().steps = 1;
        after_update(&mut app);
        assert_eq!(after_update(&mut app), moving, "a step pending");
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
            focus: Vec3::new(10.0, 20.0, 30.0),
            target_focus: Vec3::new(10.0, 20.0, 30.0),
            ..Default::default()
        };
        let camera = app.world_mut().spawn(still.clone()).id();
        after_update(&mut app);
        assert_eq!(after_update(&mut app), idle, "camera at rest");
        // What the camera's easing leaves: its focus a rounding error off in y and z.
        let nearly = PanOrbitCamera {
            focus: Vec3::new(10.0, 20.000002, 29.999998),
            ..still.clone()
        };
        *app.world_mut().get_mut::<PanOrbitCamera>(camera).unwrap() = nearly;
        assert_eq!(
            after_update(&mut app),
            idle,
            "camera there but for rounding"
        );
        let sent: [fn(&mut PanOrbitCamera); 6] = [
            |c| c.target_yaw += 0.1,
            |c| c.target_pitch += 0.1,
            |c| c.target_radius *= 0.9,
            |c| c.target_focus.z += 5.0,
            |c| c.initialized = false,
            |c| c.force_update = true,
        ];
        for (k, send) in sent.iter().enumerate() {
            let mut moved = still.clone();
            send(&mut moved);
            *app.world_mut().get_mut::<PanOrbitCamera>(camera).unwrap() = moved;
            after_update(&mut app);
            assert_eq!(after_update(&mut app), moving, "camera sent away ({k})");
            *app.world_mut().get_mut::<PanOrbitCamera>(camera).unwrap() = still.clone();
            after_update(&mut app);
            assert_eq!(after_update(&mut app), idle, "camera back ({k})");
        }
    }
}
