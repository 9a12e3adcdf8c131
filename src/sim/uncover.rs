//! The uncovering test in the ECS: insert an [`OpenCover`] on the entity with the
//! [`CoverMesh`] and every `FixedUpdate` tick then runs the test's steps around the cloth's:
//! advance the opening, drag the cloth with it, (relax against the hull, measure,) detect.
//! The verdict arrives as an [`UncoverSucceeded`] or [`UncoverStuck`] message; the cloth keeps
//! relaxing where the test left it. [`UncoverSettings`] is read every tick.

use super::cloth::{ClothStats, CoverMesh, HullCollider, RelaxSettings};
use crate::cloth::opening::Opening;
use crate::cloth::uncover::{StuckReason, Uncover, UncoverParams, Verdict};
use bevy::app::{App, FixedUpdate, Plugin};
use bevy::ecs::prelude::*;

/// The opening to cut into this entity's cover and test: inserting it starts the test, once
/// the cloth has relaxed for `after_ticks` ticks since it was sewn ([`ClothStats::ticks`]).
#[derive(Component, Clone, Debug)]
pub struct OpenCover {
    /// The seams to cut open.
    pub opening: Opening,
    /// The tick to cut at: the same tick in the window, headless and in the plain test,
    /// however many ticks a frame runs.
    pub after_ticks: u64,
}

impl OpenCover {
    /// Cuts `opening` at the next tick.
    pub fn now(opening: Opening) -> Self {
        OpenCover {
            opening,
            after_ticks: 0,
        }
    }
}

/// The running (or finished) test of this entity's cover.
#[derive(Component, Clone, Debug)]
pub struct Uncovering(pub Uncover);

/// The test's parameters, read every tick.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct UncoverSettings(pub UncoverParams);

/// The object came out of this entity's cover.
#[derive(Message, Clone, Copy, Debug, PartialEq)]
pub struct UncoverSucceeded {
    /// The cover entity.
    pub entity: Entity,
    /// Iterations it took.
    pub iterations: usize,
}

/// The object is stuck in this entity's cover: the opening needs to be larger.
#[derive(Message, Clone, Copy, Debug, PartialEq)]
pub struct UncoverStuck {
    /// The cover entity.
    pub entity: Entity,
    /// Iterations run.
    pub iterations: usize,
    /// Why.
    pub reason: StuckReason,
}

/// The test could not run on this entity's cover (its cloth or G is degenerate); the test is
/// removed.
#[derive(Message, Clone, Debug, PartialEq)]
pub struct UncoverFailed {
    /// The cover entity.
    pub entity: Entity,
    /// What went wrong.
    pub error: String,
}

/// The test's steps of a tick; [`super::SimPlugin`] chains them around [`super::cloth::ClothSet`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UncoverSet {
    /// Cut new openings into their cloth and set their tests up.
    Start,
    /// Move the opening's vertices away from the opening along G.
    Advance,
    /// Move the rest of the cloth with them.
    Drag,
    /// Count what is still covered and judge.
    Detect,
}

/// Adds the uncovering systems, settings and messages.
pub struct UncoverPlugin;

impl Plugin for UncoverPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<UncoverSettings>()
            .add_message::<UncoverSucceeded>()
            .add_message::<UncoverStuck>()
            .add_message::<UncoverFailed>()
            .add_systems(
                FixedUpdate,
                (
                    start_uncovering.in_set(UncoverSet::Start),
                    advance_opening.in_set(UncoverSet::Advance),
                    drag_cloth.in_set(UncoverSet::Drag),
                    detect_uncovered.in_set(UncoverSet::Detect),
                ),
            );
    }
}

/// Cuts the cloth along a newly inserted opening, once it is due, and starts its test.
pub fn start_uncovering(
    mut commands: Commands,
    stats: Res<ClothStats>,
    settings: Res<UncoverSettings>,
    relax: Res<RelaxSettings>,
    hull: Option<Single<&HullCollider>>,
    mut covers: Query<(Entity, &OpenCover, &mut CoverMesh), Without<Uncovering>>,
    mut failed: MessageWriter<UncoverFailed>,
) {
    let Some(hull) = hull else { return };
    for (entity, open, mut cover) in &mut covers {
        if stats.ticks < open.after_ticks {
            continue;
        }
        let limit = settings.0.strain_limit(&relax.0);
        match Uncover::new(&mut cover.cloth, &open.opening, &hull.guide, limit) {
            Ok(test) => {
                cover.contact.follow_cut(&test.origin);
                commands.entity(entity).insert(Uncovering(test));
            }
            Err(e) => {
                failed.write(UncoverFailed {
                    entity,
                    error: format!("the uncovering test cannot start: {e}"),
                });
                commands.entity(entity).remove::<OpenCover>();
            }
        }
    }
}

/// Step 1 of every running test.
pub fn advance_opening(
    settings: Res<UncoverSettings>,
    hull: Single<&HullCollider>,
    mut tests: Query<(&mut Uncovering, &mut CoverMesh)>,
) {
    for (mut test, mut cover) in &mut tests {
        test.0
            .advance_opening(&mut cover.cloth, &hull.hull, &settings.0);
    }
}

/// Step 2 of every running test.
pub fn drag_cloth(
    settings: Res<UncoverSettings>,
    mut tests: Query<(&mut Uncovering, &mut CoverMesh)>,
) {
    for (mut test, mut cover) in &mut tests {
        test.0.drag(&mut cover.cloth, &settings.0);
    }
}

/// Step 4: judges every running test and announces the verdicts reached this tick.
pub fn detect_uncovered(
    mut commands: Commands,
    settings: Res<UncoverSettings>,
    relaxation: Res<RelaxSettings>,
    mut tests: Query<(Entity, &mut Uncovering, &CoverMesh)>,
    mut succeeded: MessageWriter<UncoverSucceeded>,
    mut stuck: MessageWriter<UncoverStuck>,
    mut failed: MessageWriter<UncoverFailed>,
) {
    for (entity, mut test, cover) in &mut tests {
        let test = &mut test.0;
        if test.verdict.is_some() {
            continue;
        }
        let verdict = match test.detect(&cover.cloth, &settings.0, &relaxation.0) {
            Ok(verdict) => verdict,
            Err(e) => {
                failed.write(UncoverFailed {
                    entity,
                    error: format!("the uncovering test failed: {e}"),
                });
                commands.entity(entity).remove::<(Uncovering, OpenCover)>();
                continue;
            }
        };
        let iterations = test.iterations();
        match verdict {
            Some(Verdict::Success) => {
                succeeded.write(UncoverSucceeded { entity, iterations });
            }
            Some(Verdict::Stuck(reason)) => {
                stuck.write(UncoverStuck {
                    entity,
                    iterations,
                    reason,
                });
            }
            None => {}
        }
    }
}

pub use crate::cloth::uncover::PREVIEW_TICKS;

/// An uncovering test to run in an app of one's own, one `FixedUpdate` tick per update.
pub struct HeadlessTest<'a> {
    /// The sewn cover, before the cut.
    pub cloth: crate::cloth::Cloth,
    /// G.
    pub guide: &'a crate::mesh::TriMesh,
    /// The opening to cut.
    pub opening: Opening,
    /// Ticks of relaxation before the cut.
    pub preview_ticks: usize,
    /// The test's parameters.
    pub params: UncoverParams,
    /// The relaxation's.
    pub relaxation: crate::cloth::relax::RelaxParams,
}

impl HeadlessTest<'_> {
    /// Puts the test into `app` (which has [`super::SimPlugin`]): one tick per update, the
    /// settings, G's collider and the cover entity, due to be cut after the preview; runs the
    /// first update (which only starts the clock). Returns the cover entity and the updates
    /// within which the test reaches its verdict.
    pub fn set_up(self, app: &mut App) -> Result<(Entity, usize), String> {
        app.insert_resource(bevy::time::TimeUpdateStrategy::FixedTimesteps(1))
            .insert_resource(UncoverSettings(self.params))
            .insert_resource(RelaxSettings(self.relaxation));
        let collider = HullCollider::new(self.guide).map_err(|e| e.to_string())?;
        app.world_mut().spawn(collider);
        let open = OpenCover {
            opening: self.opening,
            after_ticks: self.preview_ticks as u64,
        };
        let cover = app
            .world_mut()
            .spawn((CoverMesh::new(self.cloth), open))
            .id();
        // A new app's first update only starts its clock: no fixed tick runs in it.
        app.update();
        // Every iteration may wait `settle_ticks` ticks; the test reaches its verdict within.
        let params = self.params;
        let cap = self.preview_ticks + (params.max_iterations + 1) * (params.settle_ticks + 1) + 2;
        Ok((cover, cap))
    }
}

/// Runs the uncovering test of `cloth` against G (`guide`) through `opening` in a headless
/// `App` (`MinimalPlugins` and [`super::SimPlugin`], one `FixedUpdate` tick per update), the
/// way the window runs it: `preview_ticks` ticks of relaxation, then the test to its verdict.
/// Returns the finished test and the cloth it left.
pub fn run_headless(
    cloth: crate::cloth::Cloth,
    guide: &crate::mesh::TriMesh,
    opening: Opening,
    preview_ticks: usize,
    params: UncoverParams,
    relaxation: crate::cloth::relax::RelaxParams,
) -> Result<(Uncover, crate::cloth::Cloth), String> {
    let mut app = App::new();
    app.add_plugins((bevy::MinimalPlugins, super::SimPlugin));
    let test = HeadlessTest {
        cloth,
        guide,
        opening,
        preview_ticks,
        params,
        relaxation,
    };
    let (cover, cap) = test.set_up(&mut app)?;
    for _ in 0..cap {
        app.update();
        let world = app.world();
        if let Some(error) = world
            .resource::<Messages<UncoverFailed>>()
            .iter_current_update_messages()
            .next()
        {
            return Err(error.error.clone());
        }
        if let Some(test) = world.get::<Uncovering>(cover)
            && test.0.verdict.is_some()
        {
            let cloth = world.get::<CoverMesh>(cover).map(|c| c.cloth.clone());
            return cloth
                .map(|cloth| (test.0.clone(), cloth))
                .ok_or_else(|| "the cover entity lost its cloth".to_string());
        }
    }
    Err(format!("no verdict after {cap} ticks"))
}
