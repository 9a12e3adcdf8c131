//! The sewn cover relaxing in the ECS: an entity with a [`CoverMesh`] (the cloth) and one with
//! the [`HullCollider`] (G); every `FixedUpdate` tick runs the chained [`ClothSet`]s: relax
//! with the [`RelaxSettings`] of that moment (so the UI can change them while it runs), push
//! out of G, then measure into [`ClothStats`]. The uncovering test will add its sets (advance
//! the opening, drag, detect) to the same chain.

use crate::cloth::Cloth;
use crate::cloth::relax::{Hull, RelaxParams, relax};
use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::SurfaceError;
use bevy::app::{App, FixedUpdate, Plugin};
use bevy::ecs::prelude::*;

/// The cover as cloth, with its contact cache against the hull.
#[derive(Component, Clone, Debug)]
pub struct CoverMesh {
    /// The cloth.
    pub cloth: Cloth,
    /// Per vertex, a hull face it was last outside of (see [`Hull::push_out`]).
    witness: Vec<u32>,
}

impl CoverMesh {
    /// The cloth as a component.
    pub fn new(cloth: Cloth) -> Self {
        CoverMesh {
            cloth,
            witness: Vec::new(),
        }
    }
}

/// The hull G the cloth may not enter.
#[derive(Component)]
pub struct HullCollider(pub Hull);

impl HullCollider {
    /// The collider of G.
    pub fn new(guide: &TriMesh) -> Result<Self, SurfaceError> {
        Hull::new(guide).map(HullCollider)
    }
}

/// The relaxation's parameters, read every tick.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct RelaxSettings(pub RelaxParams);

/// What the last tick measured.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct ClothStats {
    /// Ticks run since the cloth appeared.
    pub ticks: u64,
    /// Largest edge strain (length / rest length - 1) after the tick.
    pub max_strain: f32,
    /// Cloth vertices pushed back out of G in the tick.
    pub pushed: usize,
}

/// The steps of a cloth tick, chained in this order in `FixedUpdate`.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClothSet {
    /// Pull the cloth toward its rest shapes.
    Relax,
    /// Push it out of G.
    Collide,
    /// Measure it.
    Measure,
}

/// Adds the cloth resources and systems.
pub struct ClothPlugin;

impl Plugin for ClothPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<RelaxSettings>()
            .init_resource::<ClothStats>()
            .configure_sets(
                FixedUpdate,
                (ClothSet::Relax, ClothSet::Collide, ClothSet::Measure).chain(),
            )
            .add_systems(
                FixedUpdate,
                (
                    relax_cloth.in_set(ClothSet::Relax),
                    collide_cloth.in_set(ClothSet::Collide),
                    measure_cloth.in_set(ClothSet::Measure),
                ),
            );
    }
}

/// Relaxes every cloth with the current settings.
pub fn relax_cloth(settings: Res<RelaxSettings>, mut cloths: Query<&mut CoverMesh>) {
    for mut cloth in &mut cloths {
        relax(&mut cloth.cloth, &settings.0);
    }
}

/// Pushes every cloth out of the hull (there is one hull; without it nothing happens).
pub fn collide_cloth(
    hull: Option<Single<&HullCollider>>,
    mut cloths: Query<&mut CoverMesh>,
    mut stats: ResMut<ClothStats>,
) {
    let Some(hull) = hull else { return };
    stats.pushed = cloths
        .iter_mut()
        .map(|mut cover| {
            let CoverMesh { cloth, witness } = &mut *cover;
            hull.0.push_out(cloth, witness)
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
