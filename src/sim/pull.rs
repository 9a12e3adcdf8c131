//! Pulling the object out by hand in the ECS: the object's [`ObjectPose`] and the hand's
//! [`PullTarget`] sit on the hull-collider entity, each [`Hold`] is an entity of its own, and
//! a [`StartPull`] on the cover entity cuts its opening and starts a [`PullingOut`]. Every
//! `FixedUpdate` tick then moves the object toward the target as far as the cloth gives
//! ([`crate::cloth::pull_out`]), relaxing the cloth with its held vertices pinned (the
//! plain relaxation leaves such a cloth alone), and writes the pose. A [`PulledOut`] message
//! says when the object is out.
//!
//! The cloth is simulated in the object's frame: the window draws the cover and the object
//! moved by the pose.

use super::cloth::{CoverMesh, HullCollider, RelaxSettings};
use super::uncover::UncoverSettings;
use crate::cloth::Cloth;
use crate::cloth::opening::Opening;
use crate::cloth::pull_out::{Holds, PullOut, PullParams};
use crate::mesh::TriMesh;
use bevy::app::{App, FixedUpdate, Plugin};
use bevy::ecs::prelude::*;
use glam::Vec3;

/// Where the object is: its translation from where it was when the pull started (mm). On the
/// hull-collider entity; the pull writes it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct ObjectPose(pub Vec3);

/// Where the hand wants the object (a translation like [`ObjectPose`], mm). On the
/// hull-collider entity; the pointer or a script sets it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct PullTarget(pub Vec3);

/// A hand holding the cover at this cover vertex (a disc of cloth around it). With none, the
/// pull holds the cloth farthest from the opening.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hold {
    /// The cover vertex.
    pub vertex: u32,
}

/// The opening to cut into this entity's cover and pull the object out through: inserting it
/// starts the pull, once the cloth has relaxed for `after_ticks` ticks since it was sewn.
#[derive(Component, Clone, Debug)]
pub struct StartPull {
    /// The seams to cut open.
    pub opening: Opening,
    /// The tick to cut at ([`super::cloth::ClothStats::ticks`]).
    pub after_ticks: u64,
}

/// The pull under way on this entity's cover.
#[derive(Component, Clone, Debug)]
pub struct PullingOut(pub PullOut);

/// How a pull moves, read when it starts.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct PullSettings(pub PullParams);

/// The object came out of this entity's cover by hand.
#[derive(Message, Clone, Copy, Debug, PartialEq)]
pub struct PulledOut {
    /// The cover entity.
    pub entity: Entity,
    /// How far the object had moved from where it was (mm).
    pub distance_mm: f32,
    /// The largest strain of any edge on the way.
    pub largest_strain: f32,
}

/// The pull could not start or went wrong; the pull is removed.
#[derive(Message, Clone, Debug, PartialEq)]
pub struct PullFailed {
    /// The cover entity.
    pub entity: Entity,
    /// What went wrong.
    pub error: String,
}

/// The pull's steps of a tick; [`super::SimPlugin`] chains them before the relaxation.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PullSet {
    /// Cut new openings and start their pulls.
    Start,
    /// Move the object and relax the held cloth.
    Move,
}

/// Adds the pull's systems, settings and messages.
pub struct PullPlugin;

impl Plugin for PullPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<PullSettings>()
            .add_message::<PulledOut>()
            .add_message::<PullFailed>()
            .add_systems(
                FixedUpdate,
                (
                    start_pulling.in_set(PullSet::Start),
                    pull_object.in_set(PullSet::Move),
                ),
            );
    }
}

/// Cuts the cloth along a newly inserted [`StartPull`] once it is due, holds it where the
/// [`Hold`]s say, and starts its pull with the object where it was (and the hand there too,
/// unless it already has a [`PullTarget`]).
pub fn start_pulling(
    mut commands: Commands,
    stats: Res<super::cloth::ClothStats>,
    settings: Res<PullSettings>,
    hull: Option<Single<(Entity, &HullCollider, Has<PullTarget>)>>,
    holds: Query<&Hold>,
    mut covers: Query<(Entity, &StartPull, &mut CoverMesh), Without<PullingOut>>,
    mut failed: MessageWriter<PullFailed>,
) {
    let Some(hull) = hull else { return };
    let (collider, hull, target) = *hull;
    let mut at: Vec<u32> = holds.iter().map(|h| h.vertex).collect();
    at.sort_unstable();
    let holds = if at.is_empty() {
        Holds::Auto
    } else {
        Holds::At(at)
    };
    for (entity, start, mut cover) in &mut covers {
        if stats.ticks < start.after_ticks {
            continue;
        }
        let CoverMesh { cloth, contact } = &mut *cover;
        match PullOut::new(
            cloth,
            contact,
            &start.opening,
            &hull.guide,
            &holds,
            &settings.0,
        ) {
            Ok(pull) => {
                commands.entity(entity).insert(PullingOut(pull));
                let mut collider = commands.entity(collider);
                collider.insert(ObjectPose::default());
                if !target {
                    collider.insert(PullTarget::default()); // the hand still, till it moves
                }
            }
            Err(e) => {
                failed.write(PullFailed {
                    entity,
                    error: format!("the pull cannot start: {e}"),
                });
                commands.entity(entity).remove::<StartPull>();
            }
        }
    }
}

/// The hull collider as a pull moves it: G, the hand's target, the object's pose.
type PulledObject<'a> = (
    &'a HullCollider,
    Option<&'a PullTarget>,
    Option<&'a mut ObjectPose>,
);

/// Moves the object of every pull toward the hand's target, as far as its cloth gives, and
/// writes its pose; announces it once it is out.
#[allow(clippy::too_many_arguments)]
pub fn pull_object(
    mut commands: Commands,
    settings: Res<UncoverSettings>,
    relax: Res<RelaxSettings>,
    hull: Option<Single<PulledObject>>,
    mut pulls: Query<(Entity, &mut PullingOut, &mut CoverMesh)>,
    mut out: MessageWriter<PulledOut>,
    mut failed: MessageWriter<PullFailed>,
) {
    let Some(hull) = hull else { return };
    let (collider, target, mut pose) = hull.into_inner();
    for (entity, mut pull, mut cover) in &mut pulls {
        let pull = &mut pull.0;
        let target = target.map_or(pull.offset, |t| t.0);
        let was_out = pull.is_out();
        let CoverMesh { cloth, contact } = &mut *cover;
        if let Err(e) = pull.tick(
            cloth,
            &collider.hull,
            contact,
            target,
            &settings.0,
            &relax.0,
        ) {
            failed.write(PullFailed {
                entity,
                error: format!("the pull failed: {e}"),
            });
            commands.entity(entity).remove::<(PullingOut, StartPull)>();
            continue;
        }
        if let Some(pose) = pose.as_mut() {
            pose.0 = pull.offset;
        }
        if let (false, Some(distance_mm)) = (was_out, pull.out_at_mm) {
            out.write(PulledOut {
                entity,
                distance_mm,
                largest_strain: pull.largest_strain,
            });
        }
    }
}

/// A straight pull to run in an app of one's own, one `FixedUpdate` tick per update: what
/// `coverwright pull` runs, with or without a recording.
pub struct HeadlessPull<'a> {
    /// The sewn cover, before the cut.
    pub cloth: Cloth,
    /// G.
    pub guide: &'a TriMesh,
    /// The opening to cut.
    pub opening: Opening,
    /// Ticks of relaxation before the cut.
    pub preview_ticks: usize,
    /// Where the hand holds the cover.
    pub holds: Holds,
    /// Where the hand takes the object (its translation, mm).
    pub target: Vec3,
    /// How the pull moves.
    pub params: PullParams,
    /// The fabric's limit is the uncovering test's.
    pub test: crate::cloth::uncover::UncoverParams,
    /// The relaxation's parameters.
    pub relaxation: crate::cloth::relax::RelaxParams,
}

impl HeadlessPull<'_> {
    /// Puts the pull into `app` (which has [`super::SimPlugin`]): one tick per update, the
    /// settings, G's collider with the hand's target, the holds and the cover entity, due to
    /// be cut after the preview; runs the updates up to the cut (whose tick is the pull's
    /// first). Returns the cover and collider entities.
    pub fn set_up(self, app: &mut App) -> Result<(Entity, Entity), String> {
        app.insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1))
            .insert_resource(UncoverSettings(self.test))
            .insert_resource(RelaxSettings(self.relaxation))
            .insert_resource(PullSettings(self.params));
        let collider = HullCollider::new(self.guide).map_err(|e| e.to_string())?;
        let collider = app
            .world_mut()
            .spawn((collider, PullTarget(self.target)))
            .id();
        if let Holds::At(vertices) = &self.holds {
            for &vertex in vertices {
                app.world_mut().spawn(Hold { vertex });
            }
        }
        let start = StartPull {
            opening: self.opening,
            after_ticks: self.preview_ticks as u64,
        };
        let cover = app
            .world_mut()
            .spawn((CoverMesh::new(self.cloth), start))
            .id();
        // A new app's first update only starts its clock; the preview's ticks, then the cut's.
        for _ in 0..=self.preview_ticks + 1 {
            app.update();
        }
        Ok((cover, collider))
    }
}

/// Whether the straight pull of `cover` is over (see [`PullOut::finished`]), with the error
/// if it failed this update.
pub fn straight_pull_over(
    app: &App,
    cover: Entity,
    target: Vec3,
    params: &PullParams,
) -> Result<bool, String> {
    let world = app.world();
    if let Some(error) = world
        .resource::<Messages<PullFailed>>()
        .iter_current_update_messages()
        .next()
    {
        return Err(error.error.clone());
    }
    let pull = world
        .get::<PullingOut>(cover)
        .ok_or("the pull did not start")?;
    Ok(pull.0.finished(target, params))
}

/// Runs `pull` in a headless `App` (`MinimalPlugins` and [`super::SimPlugin`], one tick per
/// update) to its end: out, held back for good, or at its target. Returns the pull and the
/// cloth it left (in the object's frame).
pub fn run_headless(pull: HeadlessPull) -> Result<(PullOut, Cloth), String> {
    let mut app = App::new();
    app.add_plugins((bevy::MinimalPlugins, super::SimPlugin));
    let (target, params) = (pull.target, pull.params);
    let (cover, _) = pull.set_up(&mut app)?;
    while !straight_pull_over(&app, cover, target, &params)? {
        app.update();
    }
    let world = app.world();
    let pull = world.get::<PullingOut>(cover).ok_or("the pull vanished")?;
    let cloth = world.get::<CoverMesh>(cover).ok_or("the cloth vanished")?;
    Ok((pull.0.clone(), cloth.cloth.clone()))
}
