//! Grain lines: the direction of the fabric's threads on each piece. Woven fabric gives
//! differently along and across its threads, so every piece is cut with its grain line
//! parallel to the selvage (the sheet's length, its y axis). By default a piece's grain is
//! the cover's up axis carried into the piece (the grain runs down the sides of the cover);
//! a piece that lies flat (a top, a bottom) carries the front-to-back axis instead. A
//! [`GrainSetting`] turns one piece's grain from that default (bias is 45 degrees).

use crate::mesh::TriMesh;
use glam::{DVec2, Vec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// How the layout may turn a piece against the fabric: what the fabric allows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum GrainRule {
    /// A woven fabric: the grain line along the selvage, the piece either way up (turned
    /// half round if that packs better).
    #[default]
    Woven,
    /// A fabric with a nap or a one-way print (velvet, corduroy): the grain line along the
    /// selvage and every piece the same way up, never turned.
    Nap,
    /// A fabric without grain (felt, fleece): any turn.
    Free,
}

impl GrainRule {
    /// The rules, for choosers: name and rule.
    pub const ALL: [(&'static str, GrainRule); 3] = [
        ("woven", GrainRule::Woven),
        ("nap", GrainRule::Nap),
        ("free", GrainRule::Free),
    ];

    /// The rule's name, as the chooser and `--grain` spell it.
    pub fn name(self) -> &'static str {
        GrainRule::ALL
            .iter()
            .find(|(_, rule)| *rule == self)
            .map_or("woven", |(name, _)| name)
    }

    /// The turns (radians, counter-clockwise) that put a piece whose grain runs along
    /// `grain` (unit, in the piece's frame) on the sheet as the rule allows, the turn that
    /// sets the grain along the selvage first.
    pub fn turns(self, grain: DVec2) -> Vec<f64> {
        let along = FRAC_PI_2 - grain.y.atan2(grain.x);
        match self {
            GrainRule::Nap => vec![along],
            GrainRule::Woven => vec![along, along + PI],
            GrainRule::Free => (0..8).map(|k| along + k as f64 * FRAC_PI_4).collect(),
        }
    }

    /// The allowed turn nearest `turn` for a piece whose grain runs along `grain`: what a
    /// turn by hand becomes.
    pub fn nearest_turn(self, grain: DVec2, turn: f64) -> f64 {
        if self == GrainRule::Free {
            return turn;
        }
        let off = |t: f64| (t - turn + PI).rem_euclid(2.0 * PI) - PI;
        self.turns(grain)
            .into_iter()
            .min_by(|a, b| off(*a).abs().total_cmp(&off(*b).abs()))
            .map_or(turn, |t| turn + off(t))
    }
}

/// One piece's grain turned by hand from its default, counter-clockwise on the piece.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GrainSetting {
    /// The piece's patch.
    pub patch: crate::segment::PatchId,
    /// The turn from the default grain (radians): 0 straight grain, a quarter cross grain,
    /// an eighth bias.
    pub turn: f64,
}

/// Snaps a grain turn to straight, bias or cross grain (multiples of 45 degrees) when it is
/// within 5 degrees of one.
pub fn snap(turn: f64) -> f64 {
    let nearest = (turn / FRAC_PI_4).round() * FRAC_PI_4;
    if (turn - nearest).abs() <= 5f64.to_radians() {
        nearest
    } else {
        turn
    }
}

/// Share of a patch's area over which a carried axis must keep its length for it to be the
/// grain: below it the patch lies nearly across the axis.
const CARRIED_SHARE: f64 = 0.3;

/// The default grain of a patch flattened to `uv`: the cover's up axis (y) carried into the
/// pattern, or where the patch lies flat, its front-to-back axis (z); unit, in the
/// flattening's frame.
pub fn default_grain(mesh: &TriMesh, uv: &[DVec2]) -> DVec2 {
    [Vec3::Y, Vec3::Z, Vec3::X]
        .into_iter()
        .find_map(|axis| carried(mesh, uv, axis))
        .unwrap_or(DVec2::Y)
}

/// `axis` carried into the pattern: on every face, its part along the face mapped by the
/// face's own map from 3D to the pattern, averaged by area; `None` where that average is
/// short (the patch lies across the axis).
fn carried(mesh: &TriMesh, uv: &[DVec2], axis: Vec3) -> Option<DVec2> {
    let axis = axis.as_dvec3();
    let mut sum = DVec2::ZERO;
    let mut area = 0.0;
    for &[a, b, c] in &mesh.faces {
        let p = |v: u32| mesh.positions[v as usize].as_dvec3();
        let (e1, e2) = (p(b) - p(a), p(c) - p(a));
        let (f1, f2) = (
            uv[b as usize] - uv[a as usize],
            uv[c as usize] - uv[a as usize],
        );
        let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let det = g11 * g22 - g12 * g12;
        if det <= 0.0 {
            continue;
        }
        // The axis's part along the face as s e1 + t e2.
        let (r1, r2) = (axis.dot(e1), axis.dot(e2));
        let s = (g22 * r1 - g12 * r2) / det;
        let t = (g11 * r2 - g12 * r1) / det;
        let face_area = 0.5 * det.sqrt();
        sum += (f1 * s + f2 * t) * face_area;
        area += face_area;
    }
    (area > 0.0 && sum.length() >= CARRIED_SHARE * area).then(|| sum.normalize())
}
