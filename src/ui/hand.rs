//! Pulling the object out of its cover by hand, in the window ([`crate::sim::pull`] does the
//! work). The **pull object** tool drags the model: a press starts a pull through the opening
//! (the cloth cut there), and the object follows the pointer in the plane facing the view, or
//! along one axis with Shift, as far as the cloth gives; where the cloth holds it back the
//! object stops and a line joins it to the pointer. The **hold** tool puts a hand on the cover
//! where it is clicked (click a hold again to take it away); with no hold the pull holds the
//! cloth farthest from the opening. While pulled the cloth is drawn by its strain, white at
//! rest to red at the fabric's limit, and the object and cover are drawn where the pose puts
//! them. The panel reads [`HandPull`] and asks for a reset through it.

use super::Workspace;
use super::opening::OpeningPanel;
use super::preview::PreviewSync;
use super::scene::{CoverSurface, CoverWireframe, ModelView, SeamLines};
use super::tools::{Pointer, Tool};
use crate::cover::CoverKind;
use crate::mesh::TriMesh;
use crate::mesh::parry_bridge::Surface;
use crate::sim::cloth::{ClothStats, CoverMesh, HullCollider};
use crate::sim::pull::{
    Hold, ObjectPose, PullFailed, PullSettings, PullTarget, PulledOut, PullingOut, StartPull,
};
use crate::sim::uncover::{OpenCover, Uncovering};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy_egui::egui;

/// The window's side of a pull by hand: what the panel shows and asks.
#[derive(Resource, Default)]
pub struct HandPull {
    /// Asked by the panel: put the object back and sew the cover anew.
    pub reset: bool,
    /// The object came out: how far it had moved (mm) and the largest strain on the way.
    pub outcome: Option<(f32, f32)>,
    /// Why the last press did not start a pull, or why the pull stopped.
    pub message: Option<String>,
    /// While dragging: where the pointer met the drag plane at the press, the target then,
    /// and the plane's depth along the view.
    drag: Option<(Vec3, Vec3, f32)>,
    /// The cover the holds were put on.
    holds_for: u64,
}

/// Whether a pull by hand is over, as a screenshot waits for it.
#[derive(SystemParam)]
pub struct HandState<'w, 's> {
    hand: Res<'w, HandPull>,
    pulls: Query<'w, 's, &'static PullingOut>,
    targets: Query<'w, 's, &'static PullTarget>,
    settings: Res<'w, PullSettings>,
}

impl HandState<'_, '_> {
    /// A pull has started, the pointer has let go, and the object is out, held back for
    /// good, or where the hand left it.
    pub fn over(&self) -> bool {
        let (Ok(pull), Ok(target)) = (self.pulls.single(), self.targets.single()) else {
            return false;
        };
        self.hand.drag.is_none() && pull.0.finished(target.0, &self.settings.0)
    }
}

/// What the panel shows of the pull under way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PullStatus {
    /// How far the object has moved (mm).
    pub moved_mm: f32,
    /// Whether the cloth holds it back this tick.
    pub resisting: bool,
    /// Whether what holds it back is the hand (the object would push into the held cloth).
    pub by_hand: bool,
    /// The largest strain of any edge so far, and the largest the pull judged the cloth by.
    pub largest_strain: f32,
    /// See `largest_strain`.
    pub judged_strain: f32,
    /// G vertices still covered, of how many.
    pub covered: (usize, usize),
}

impl PullStatus {
    /// The status of `pull`.
    pub fn of(pull: &crate::cloth::pull_out::PullOut) -> PullStatus {
        PullStatus {
            moved_mm: pull.offset.length(),
            resisting: pull.resisting > 0,
            by_hand: pull.resisting > 0 && pull.blocked_by_hand,
            largest_strain: pull.largest_strain,
            judged_strain: pull.judged_strain,
            covered: (pull.covered, pull.ray_count()),
        }
    }
}

/// The cover entity as the pull object tool reads it: whether a pull runs or is due, and
/// whether a test has cut it.
type CoverState = (Entity, Has<PullingOut>, Has<StartPull>, Has<OpenCover>);

/// The pull object tool: a press starts a pull (once the preview is sewn), a drag moves the
/// hand's target.
#[expect(
    clippy::too_many_arguments,
    reason = "a Bevy system: the pointer, the keys, the document, the cover and the collider"
)]
pub fn pull_object_by_hand(
    tool: Res<Tool>,
    mut hand: ResMut<HandPull>,
    pointer: Pointer,
    keys: Res<ButtonInput<KeyCode>>,
    mut workspace: ResMut<Workspace>,
    opening: Res<OpeningPanel>,
    mut sync: ResMut<PreviewSync>,
    stats: Res<ClothStats>,
    covers: Query<CoverState, With<CoverMesh>>,
    mut collider: Query<(&HullCollider, Option<&ObjectPose>, Option<&mut PullTarget>)>,
    mut commands: Commands,
) {
    if *tool != Tool::PullObject || !pointer.pressed() {
        hand.drag = None;
        return;
    }
    let Some((origin, direction)) = pointer.ray() else {
        return;
    };
    let forward = pointer.forward();
    if let Some((from, start, depth)) = hand.drag {
        let to = origin + direction * (depth / direction.dot(forward).max(1e-3));
        let mut moved = to - from;
        if keys.pressed(KeyCode::ShiftLeft) || keys.pressed(KeyCode::ShiftRight) {
            moved = along_one_axis(moved);
        }
        if let Ok((_, _, Some(mut target))) = collider.single_mut() {
            target.0 = start + moved;
        }
        return;
    }
    if !pointer.just_pressed() || pointer.over_panel() {
        return;
    }
    let (Ok((cover, pulling, starting, tested)), Ok((hull, pose, target))) =
        (covers.single(), collider.single())
    else {
        workspace.preview = true; // the cover is sewn first; press again then
        hand.message = Some("Sewing the cover first: press again once it shows.".into());
        return;
    };
    if tested {
        sync.restart = true; // a test cut the cloth: sew it anew for the hand
        hand.message = Some("Sewing the cover anew (a test had cut it): press again.".into());
        return;
    }
    if !pulling && !starting {
        let wrapping = workspace.params.kind == CoverKind::Wrapping;
        if wrapping && opening.open.is_empty() {
            hand.message = Some("Open some seams first (the opening tool): a way out.".into());
            return;
        }
        let Some(geometry) = &workspace.geometry else {
            return;
        };
        match opening.opening(&geometry.target.positions) {
            Ok(opening) => {
                commands.entity(cover).insert(StartPull {
                    opening,
                    after_ticks: stats.ticks,
                });
                hand.outcome = None;
                hand.message = None;
            }
            Err(e) => {
                hand.message = Some(e);
                return;
            }
        }
    }
    let offset = pose.map_or(Vec3::ZERO, |p| p.0);
    let centre = middle(&hull.guide.positions) + offset;
    let depth = (centre - origin).dot(forward);
    let from = origin + direction * (depth / direction.dot(forward).max(1e-3));
    hand.drag = Some((from, target.map_or(offset, |t| t.0), depth));
}

/// `moved` kept to the one world axis it goes farthest along.
fn along_one_axis(moved: Vec3) -> Vec3 {
    let a = moved.abs();
    if a.x >= a.y && a.x >= a.z {
        Vec3::X * moved.x
    } else if a.y >= a.z {
        Vec3::Y * moved.y
    } else {
        Vec3::Z * moved.z
    }
}

/// The mean of `points`.
fn middle(points: &[Vec3]) -> Vec3 {
    points.iter().sum::<Vec3>() / points.len().max(1) as f32
}

/// The 3D view's layers a pull moves with the object.
type MovedLayers = Or<(
    With<ModelView>,
    With<CoverSurface>,
    With<CoverWireframe>,
    With<SeamLines>,
)>;

/// The hold tool: a click on the cover puts a hold on the cover vertex under it, or takes
/// away the hold there. Holds go when the cover changes.
#[expect(
    clippy::too_many_arguments,
    reason = "a Bevy system: the pointer, the cloth, the pose and the holds"
)]
pub fn hold_by_hand(
    tool: Res<Tool>,
    mut hand: ResMut<HandPull>,
    pointer: Pointer,
    workspace: Res<Workspace>,
    cloth: Query<(&CoverMesh, Option<&PullingOut>, Option<&Uncovering>)>,
    pose: Query<&ObjectPose>,
    holds: Query<(Entity, &Hold)>,
    mut commands: Commands,
) {
    if hand.holds_for != workspace.cover_generation {
        hand.holds_for = workspace.cover_generation;
        holds.iter().for_each(|(e, _)| commands.entity(e).despawn());
    }
    if *tool != Tool::Hold || !pointer.just_pressed() || pointer.over_panel() {
        return;
    }
    let (Ok((cover, pull, test)), Some((origin, direction))) = (cloth.single(), pointer.ray())
    else {
        return;
    };
    let offset = pose.single().map_or(Vec3::ZERO, |p| p.0);
    let cloth = &cover.cloth;
    let shown: Vec<Vec3> = cloth.positions.iter().map(|&p| p + offset).collect();
    let mesh = TriMesh {
        positions: shown.clone(),
        faces: cloth.faces.clone(),
    };
    let Some(hit) = Surface::new(&mesh)
        .ok()
        .and_then(|s| s.ray_hit(origin, direction, f32::MAX))
        .map(|t| origin + direction * t)
    else {
        return;
    };
    let origin_of = cut_origin(pull, test);
    let cover_vertex = |v: usize| origin_of.map_or(v as u32, |o| o[v]);
    let used = cloth.vertices_in_use(); // a patch the cut set loose leaves its vertices behind
    let Some(nearest) = (0..shown.len()).filter(|&v| used[v]).min_by(|&a, &b| {
        let d = |v: usize| shown[v].distance(hit);
        d(a).total_cmp(&d(b))
    }) else {
        return;
    };
    let reach = 1.5 * cloth.mean_rest_edge();
    let near_hold = holds.iter().find(|(_, h)| {
        shown_vertex(&shown, origin_of, h.vertex).is_some_and(|p| p.distance(hit) < reach)
    });
    match near_hold {
        Some((entity, _)) => commands.entity(entity).despawn(),
        None => {
            commands.spawn(Hold {
                vertex: cover_vertex(nearest),
            });
        }
    }
}

/// Where `vertex` of the cover is among the cloth's `positions`: at the first cloth vertex
/// cut from it (`origin`, where the cloth was cut).
fn shown_vertex(positions: &[Vec3], origin: Option<&Vec<u32>>, vertex: u32) -> Option<Vec3> {
    let v = match origin {
        Some(origin) => origin.iter().position(|&o| o == vertex)?,
        None => vertex as usize,
    };
    positions.get(v).copied()
}

/// Per vertex of the cut cloth, the cover vertex it was, where a pull or a test cut it.
fn cut_origin<'a>(
    pull: Option<&'a PullingOut>,
    test: Option<&'a Uncovering>,
) -> Option<&'a Vec<u32>> {
    pull.map(|p| &p.0.origin).or(test.map(|t| &t.0.origin))
}

/// The holds as markers on the cover, and the line from the object to the hand's target where
/// the cloth holds the object back.
pub fn draw_hands(
    mut gizmos: Gizmos,
    cloth: Query<(&CoverMesh, Option<&PullingOut>, Option<&Uncovering>)>,
    collider: Query<(&HullCollider, Option<&ObjectPose>, Option<&PullTarget>)>,
    holds: Query<&Hold>,
) {
    let Ok((cover, pull, test)) = cloth.single() else {
        return;
    };
    let Ok((hull, pose, target)) = collider.single() else {
        return;
    };
    let offset = pose.map_or(Vec3::ZERO, |p| p.0);
    let origin = cut_origin(pull, test);
    let blue = Color::srgb(0.25, 0.55, 1.0);
    let radius = cover.cloth.mean_rest_edge();
    for hold in &holds {
        let at = shown_vertex(&cover.cloth.positions, origin, hold.vertex).map(|p| p + offset);
        if let Some(at) = at {
            gizmos.sphere(Isometry3d::from_translation(at), radius, blue);
        }
    }
    if let (Some(_), Some(target)) = (pull, target)
        && target.0.distance(offset) > 0.5 * radius
    {
        let centre = middle(&hull.guide.positions);
        let orange = Color::srgb(1.0, 0.55, 0.1);
        gizmos.line(centre + offset, centre + target.0, orange);
        gizmos.sphere(
            Isometry3d::from_translation(centre + target.0),
            radius,
            orange,
        );
    }
}

/// Draws the model and the cover where the object's pose puts them (a pull simulates the
/// cloth in the object's frame).
pub fn follow_object_pose(
    pose: Query<&ObjectPose, With<HullCollider>>,
    mut shown: Query<&mut Transform, MovedLayers>,
) {
    let offset = pose.single().map_or(Vec3::ZERO, |p| p.0);
    for mut transform in &mut shown {
        if transform.translation != offset {
            transform.translation = offset;
        }
    }
}

/// Takes the pull's messages for the panel, and its reset: the cover sewn anew (which puts
/// the object back, with a new collider).
pub fn follow_pull(
    mut hand: ResMut<HandPull>,
    mut out: MessageReader<PulledOut>,
    mut failed: MessageReader<PullFailed>,
    mut sync: ResMut<PreviewSync>,
) {
    if let Some(out) = out.read().last() {
        hand.outcome = Some((out.distance_mm, out.largest_strain));
    }
    if let Some(failed) = failed.read().last() {
        hand.message = Some(failed.error.clone());
    }
    if hand.reset {
        hand.reset = false;
        hand.outcome = None;
        hand.message = None;
        sync.restart = true;
    }
}

/// The panel's "By hand" part: how to pull, what the pull reached, and Reset.
pub fn hand_section(
    ui: &mut egui::Ui,
    hand: &mut HandPull,
    tool: &mut Tool,
    status: Option<PullStatus>,
    limit: f32,
) {
    ui.horizontal(|ui| {
        ui.selectable_value(tool, Tool::PullObject, "pull object")
            .on_hover_text(
                "Drag the model out of its cover through the opening (Shift: along one axis)",
            );
        ui.selectable_value(tool, Tool::Hold, "hold")
            .on_hover_text("Click the cover to hold it there; click a hold to let go");
        if ui
            .button("Reset")
            .on_hover_text("Put the object back and sew the cover anew")
            .clicked()
        {
            hand.reset = true;
        }
    });
    ui.small("With no hold, the hand holds the cloth farthest from the opening. Holds apply from the next pull.");
    if let Some(s) = status {
        let line = format!(
            "pulled {:.0} mm · strain up to {:.1}% of the {:.1}% the fabric gives (the most \
             stretched edge {:.1}%) · covered {} of {}",
            s.moved_mm,
            100.0 * s.judged_strain,
            100.0 * limit,
            100.0 * s.largest_strain,
            s.covered.0,
            s.covered.1
        );
        ui.label(line);
        if s.resisting && hand.outcome.is_none() {
            let why = if s.by_hand {
                "The hand is in the way: pull the other way, or hold the cover elsewhere."
            } else {
                "The cloth holds the object back here: it is at its limit."
            };
            ui.colored_label(egui::Color32::from_rgb(255, 170, 80), why);
        }
    }
    if let Some((mm, strain)) = hand.outcome {
        ui.colored_label(
            egui::Color32::from_rgb(120, 220, 120),
            format!(
                "It came out by hand after {mm:.0} mm; the most stretched edge reached {:.1}%.",
                100.0 * strain
            ),
        );
    }
    if let Some(message) = &hand.message {
        ui.small(message);
    }
}

/// The pull's state over the 3D view, in place of the test's while a pull is under way.
pub fn hand_overlay(ctx: &egui::Context, hand: &HandPull, status: PullStatus) {
    let (text, colour) = match hand.outcome {
        Some((mm, strain)) => (
            format!(
                "By hand: it came out after {mm:.0} mm (most stretched edge {:.1}%)",
                100.0 * strain
            ),
            egui::Color32::from_rgb(110, 220, 120),
        ),
        None if status.resisting => (
            format!(
                "By hand: held back after {:.0} mm, {}",
                status.moved_mm,
                if status.by_hand {
                    "the hand in the way"
                } else {
                    "the cloth at its limit"
                }
            ),
            egui::Color32::from_rgb(255, 170, 80),
        ),
        None => (
            format!(
                "By hand: pulled {:.0} mm, {} of {} hull vertices covered",
                status.moved_mm, status.covered.0, status.covered.1
            ),
            egui::Color32::from_rgb(230, 230, 230),
        ),
    };
    egui::Area::new("pull status".into())
        .anchor(egui::Align2::RIGHT_TOP, [-12.0, 12.0])
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.colored_label(colour, egui::RichText::new(text).size(16.0));
            });
        });
}
