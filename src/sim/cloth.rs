//! The sewn cover relaxing in the ECS: an entity with a [`CoverMesh`] (the cloth) and one with
//! the [`HullCollider`] (G); every `FixedUpdate` tick relaxes the cloth with the
//! [`RelaxSettings`] of that moment (so the UI can change them while it runs), pushed out of G
//! after every pass, then measures it into [`ClothStats`]. [`super::SimPlugin`] chains these
//! sets with the uncovering test's in one place; [`SimControl`] pauses and steps them all.

use crate::cloth::Cloth;
use crate::cloth::pull::Grab;
use crate::cloth::relax::{Contact, Hull, RelaxParams, relax, relax_outside};
use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::SurfaceError;
use bevy::app::{App, FixedUpdate, Plugin};
use bevy::ecs::prelude::*;

/// The cover as cloth, with its contact cache against the hull.
#[derive(Component, Clone, Debug)]
pub struct CoverMesh {
    /// The cloth.
    pub cloth: Cloth,
    /// The hull's memory of each vertex: a face it was outside of, where it last was
    /// outside (see [`Hull::push_out`]).
    pub contact: Contact,
}

impl CoverMesh {
    /// The cloth as a component.
    pub fn new(cloth: Cloth) -> Self {
        CoverMesh {
            cloth,
            contact: Contact::default(),
        }
    }
}

/// The hull G the cloth may not enter, with G's mesh (the uncovering test casts its coverage
/// rays from G's vertices).
#[derive(Component)]
pub struct HullCollider {
    /// The obstacle.
    pub hull: Hull,
    /// G.
    pub guide: TriMesh,
}

impl HullCollider {
    /// The collider of G.
    pub fn new(guide: &TriMesh) -> Result<Self, SurfaceError> {
        Ok(HullCollider {
            hull: Hull::new(guide)?,
            guide: guide.clone(),
        })
    }
}

/// The relaxation's parameters, read every tick.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct RelaxSettings(pub RelaxParams);

/// Pause and single-step the simulation: while paused, a tick runs only for each pending step.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct SimControl {
    /// No ticks run (but pending steps).
    pub paused: bool,
    /// Ticks still to run while paused.
    pub steps: u32,
}

impl SimControl {
    /// Whether this tick runs.
    pub fn ticking(&self) -> bool {
        !self.paused || self.steps > 0
    }
}

/// The run condition of every simulation set.
pub fn sim_ticking(control: Res<SimControl>) -> bool {
    control.ticking()
}

/// What the last tick measured.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct ClothStats {
    /// Ticks run since the cloth appeared.
    pub ticks: u64,
    /// Largest edge strain (length / rest length - 1) after the tick.
    pub max_strain: f32,
    /// Cloth vertices pushed back out of G by the tick's last pass.
    pub pushed: usize,
}

/// The cloth's steps of a tick, in the order [`super::SimPlugin`] chains them in `FixedUpdate`.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClothSet {
    /// Draw grabbed points toward the pointer.
    Pull,
    /// Pull the cloth toward its rest shapes, out of G after every pass.
    Relax,
    /// Measure it.
    Measure,
}

/// Adds the cloth resources and systems.
pub struct ClothPlugin;

impl Plugin for ClothPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<RelaxSettings>()
            .init_resource::<ClothStats>()
            .init_resource::<SimControl>()
            .add_systems(
                FixedUpdate,
                (
                    pull_grabbed.in_set(ClothSet::Pull),
                    relax_cloth.in_set(ClothSet::Relax),
                    measure_cloth.in_set(ClothSet::Measure),
                ),
            );
    }
}

/// A point of this entity's cloth held by the pointer: pulling by hand, in the preview or in
/// a test pulled off by hand (remove it to let go).
#[derive(Component, Clone, Debug)]
pub struct Grabbed(pub Grab);

/// Draws every grabbed point (and the cloth around it) toward its target, as far as the
/// cloth gives: up to the strain the uncovering test still finds plausible.
pub fn pull_grabbed(
    relax: Res<RelaxSettings>,
    test: Res<super::uncover::UncoverSettings>,
    mut cloths: Query<(&mut CoverMesh, &Grabbed)>,
) {
    let limit = test.0.strain_limit(&relax.0);
    for (mut cover, grabbed) in &mut cloths {
        grabbed.0.pull(&mut cover.cloth, limit);
    }
}

/// Relaxes every cloth with the current settings, against the hull where there is one (but
/// a cloth held by a hand while its object is pulled out, which its pull relaxes).
pub fn relax_cloth(
    settings: Res<RelaxSettings>,
    hull: Option<Single<&HullCollider>>,
    mut cloths: Query<&mut CoverMesh, Without<super::pull::PullingOut>>,
    mut stats: ResMut<ClothStats>,
) {
    stats.pushed = cloths
        .iter_mut()
        .map(|mut cover| {
            let CoverMesh { cloth, contact } = &mut *cover;
            match &hull {
                Some(hull) => relax_outside(cloth, &settings.0, &hull.hull, contact),
                None => {
                    relax(cloth, &settings.0);
                    0
                }
            }
        })
        .sum();
}

/// Records the tick's strain.
pub fn measure_cloth(cloths: Query<&CoverMesh>, mut stats: ResMut<ClothStats>) {
    stats.ticks += 1;
    stats.max_strain = cloths
        .iter()
        .map(|c| c.cloth.max_strain())
        .fold(f32::NEG_INFINITY, f32::max);
}

/// Uses up a pending single step once a paused tick has run (the last system of a tick).
pub fn use_up_step(mut control: ResMut<SimControl>) {
    if control.paused {
        control.steps = control.steps.saturating_sub(1);
    }
}
