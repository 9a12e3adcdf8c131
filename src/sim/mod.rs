//! The simulation side of the designer as Bevy ECS, without a renderer: the same plugins run
//! in the window, in the command line (a headless `App` with `MinimalPlugins`) and in tests.
//! Systems here are thin; the work is done by the plain functions of the pipeline modules.
//!
//! - [`flattening`]: one entity per patch; a [`flattening::FlattenRequest`] on it starts the
//!   flattening on `AsyncComputeTaskPool`, and a [`flattening::FlattenFinished`] message says
//!   when its result is in place;
//! - [`cloth`]: the sewn cover relaxing against the hull every `FixedUpdate` tick;
//! - [`uncover`]: the uncovering test, run by the same ticks;
//! - [`pull`]: the object pulled out of the cover by hand, the cloth held.
//!
//! A tick's sets, chained here in one place: start tests, advance openings, drag the cloth,
//! pull grabbed points, start pulls and move their objects, relax the cloth, measure it,
//! detect verdicts; then a paused single step is used up.

pub mod cloth;
pub mod flattening;
pub mod pull;
pub mod uncover;

use bevy::app::{App, FixedUpdate, Plugin};
use bevy::ecs::prelude::*;
use bevy::ecs::schedule::SingleThreadedExecutor;
use cloth::{ClothSet, sim_ticking, use_up_step};
use pull::PullSet;
use uncover::UncoverSet;

/// Everything in [`sim`](self).
pub struct SimPlugin;

impl Plugin for SimPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins((
            flattening::FlattenPlugin,
            cloth::ClothPlugin,
            uncover::UncoverPlugin,
            pull::PullPlugin,
        ))
        .configure_sets(
            FixedUpdate,
            (
                UncoverSet::Start,
                UncoverSet::Advance,
                UncoverSet::Drag,
                ClothSet::Pull,
                PullSet::Start,
                PullSet::Move,
                ClothSet::Relax,
                ClothSet::Measure,
                UncoverSet::Detect,
            )
                .chain()
                .run_if(sim_ticking),
        )
        .add_systems(FixedUpdate, use_up_step.after(UncoverSet::Detect))
        // A tick's sets are chained: nothing in it can run in parallel, so it runs on the
        // calling thread, off the task pools. Apps sharing the global compute pool (tests
        // side by side) were seen to hang in the multi-threaded executor's scope.
        .edit_schedule(FixedUpdate, |tick| {
            tick.set_executor(SingleThreadedExecutor::new());
        });
    }
}
