//! The simulation side of the designer as Bevy ECS, without a renderer: the same plugins run
//! in the window, in the command line (a headless `App` with `MinimalPlugins`) and in tests.
//! Systems here are thin; the work is done by the plain functions of the pipeline modules.
//!
//! - [`flattening`]: one entity per patch; a [`flattening::FlattenRequest`] on it starts the
//!   flattening on `AsyncComputeTaskPool`, and a [`flattening::FlattenFinished`] message says
//!   when its result is in place;
//! - [`cloth`]: the sewn cover relaxing against the hull every `FixedUpdate` tick.

pub mod cloth;
pub mod flattening;

use bevy::app::{App, Plugin};

/// Everything in [`sim`](self).
pub struct SimPlugin;

impl Plugin for SimPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins((flattening::FlattenPlugin, cloth::ClothPlugin));
    }
}
