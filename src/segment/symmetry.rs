//! Mirror symmetry (asked for by the paper's test users): find a model's mirror plane, and
//! make a segmentation mirror-symmetric across it.
//!
//! G is not exactly symmetric (the remesher does not know about mirrors), so "symmetric" means
//! up to the mesh's resolution: each face on the negative side takes the patch of the face
//! nearest its mirror image. A patch that crosses the plane stays one patch; a patch wholly on
//! the positive side gets a mirrored twin with a new id.

use super::auto::repair_to_disks;
use super::{Patch, PatchId, Seam, SeamId, Segmentation};
use crate::mesh::parry_bridge::Surface;
use crate::mesh::{Aabb, TriMesh};
use glam::Vec3;
use std::collections::HashMap;

/// An axis-aligned mirror plane: `axis` (0 = x, 1 = y, 2 = z) = `offset`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mirror {
    /// Index of the axis normal to the plane.
    pub axis: usize,
    /// Where the plane cuts that axis, in millimetres.
    pub offset: f32,
}

impl Mirror {
    /// The reflection of `p` in the plane.
    pub fn reflect(&self, p: Vec3) -> Vec3 {
        let mut q = p;
        q[self.axis] = 2.0 * self.offset - p[self.axis];
        q
    }

    /// Signed distance of `p` from the plane.
    pub fn side(&self, p: Vec3) -> f32 {
        p[self.axis] - self.offset
    }
}

/// How far off a mirror image may land, as a share of the diagonal, to count as symmetric.
const SYMMETRY_TOLERANCE: f32 = 0.01;

/// The axis-aligned plane through the middle of `hull` that mirrors it best, if one mirrors it
/// within 1% of its diagonal (every reflected hull vertex that close to the hull); planes
/// normal to `only` when given.
pub fn find_mirror(hull: &TriMesh, only: Option<usize>) -> Option<Mirror> {
    let bbox = Aabb::of(&hull.positions)?;
    let surface = Surface::new(hull).ok()?;
    let centre = 0.5 * (bbox.min + bbox.max);
    let tolerance = SYMMETRY_TOLERANCE * bbox.diagonal();
    (0..3)
        .filter(|&axis| only.is_none_or(|a| a == axis))
        .map(|axis| {
            let mirror = Mirror {
                axis,
                offset: centre[axis],
            };
            let worst = hull
                .positions
                .iter()
                .map(|&p| surface.distance(mirror.reflect(p)))
                .fold(0.0f32, f32::max);
            (worst, mirror)
        })
        .filter(|(worst, _)| *worst <= tolerance)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, mirror)| mirror)
}

/// `segmentation` made symmetric across `mirror`: the positive side is kept, the negative side
/// copied from it, and any patch that is then not a disk split until it is.
pub fn symmetrize(mesh: &TriMesh, segmentation: &Segmentation, mirror: &Mirror) -> Segmentation {
    let centroids: Vec<Vec3> = (0..mesh.faces.len())
        .map(|f| mesh.triangle(f).iter().sum::<Vec3>() / 3.0)
        .collect();
    let positive: Vec<u32> = (0..mesh.faces.len() as u32)
        .filter(|&f| mirror.side(centroids[f as usize]) >= 0.0)
        .collect();
    let near_plane = 1e-3 * mesh.area().sqrt();
    // Patches that reach the negative side through the plane stay one patch across it.
    let crossing: std::collections::HashSet<PatchId> = positive
        .iter()
        .filter(|&&f| mirror.side(centroids[f as usize]).abs() < near_plane)
        .map(|&f| segmentation.labels[f as usize])
        .collect();
    let mut next = segmentation.next_free_id();
    // The face nearest a mirror image, found through a BVH over the positive side's faces.
    let positive_mesh = TriMesh {
        positions: mesh.positions.clone(),
        faces: positive.iter().map(|&f| mesh.faces[f as usize]).collect(),
    };
    let positive_side = Surface::new(&positive_mesh).ok();
    let mut twin: HashMap<PatchId, PatchId> = HashMap::new();
    let mut labels = segmentation.labels.clone();
    for f in 0..mesh.faces.len() {
        if mirror.side(centroids[f]) >= 0.0 {
            continue;
        }
        let image = mirror.reflect(centroids[f]);
        let Some(source) = positive_side
            .as_ref()
            .map(|surface| positive[surface.closest_point(image).1 as usize])
        else {
            continue;
        };
        let label = segmentation.labels[source as usize];
        labels[f] = if crossing.contains(&label) {
            label
        } else {
            *twin.entry(label).or_insert_with(|| {
                next += 1;
                PatchId(next - 1)
            })
        };
    }
    repair_to_disks(mesh, Segmentation { labels })
}

/// The patches and seams of a symmetric segmentation that are each other's mirror images: what
/// lets a pattern cut a pair from one piece on folded fabric.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MirrorPairs {
    /// Patches paired with their mirror image, smaller id first (a patch across the plane is
    /// its own image and in no pair).
    pub patches: Vec<[PatchId; 2]>,
    /// Each seam's mirror image (itself for a seam on the plane or joining a patch to its
    /// twin), by seam id; missing where none matches.
    pub seams: HashMap<SeamId, SeamId>,
}

impl MirrorPairs {
    /// The twin of `patch` where it is the first of a pair.
    pub fn twin_of(&self, patch: PatchId) -> Option<PatchId> {
        self.patches.iter().find(|p| p[0] == patch).map(|p| p[1])
    }

    /// The first of the pair whose twin is `patch`.
    pub fn paired_with(&self, patch: PatchId) -> Option<PatchId> {
        self.patches.iter().find(|p| p[1] == patch).map(|p| p[0])
    }

    /// The mirror image of `seam` (itself where none matched).
    pub fn image(&self, seam: SeamId) -> SeamId {
        self.seams.get(&seam).copied().unwrap_or(seam)
    }
}

/// The mirror pairs of the patches of `mesh` across `mirror`: a patch's image is the patch
/// where most of its faces' reflected centroids land (the nearest face), and two patches pair
/// when each is the other's image. A seam's image joins the images of its patches, the one
/// nearest its reflected middle where there are several.
pub fn mirror_pairs(
    mesh: &TriMesh,
    patches: &[Patch],
    seams: &[Seam],
    mirror: &Mirror,
) -> MirrorPairs {
    let Ok(surface) = Surface::new(mesh) else {
        return MirrorPairs::default();
    };
    let mut label = vec![PatchId(u32::MAX); mesh.faces.len()];
    for patch in patches {
        for &f in &patch.faces {
            label[f as usize] = patch.id;
        }
    }
    let image: HashMap<PatchId, PatchId> = patches
        .iter()
        .filter_map(|patch| {
            let mut votes: HashMap<PatchId, usize> = HashMap::new();
            for &f in &patch.faces {
                let centroid = mesh.triangle(f as usize).iter().sum::<Vec3>() / 3.0;
                let (_, face) = surface.closest_point(mirror.reflect(centroid));
                *votes.entry(label[face as usize]).or_default() += 1;
            }
            let best = votes
                .into_iter()
                .max_by_key(|&(id, count)| (count, std::cmp::Reverse(id.0)))?;
            Some((patch.id, best.0))
        })
        .collect();
    let patches: Vec<[PatchId; 2]> = image
        .iter()
        .filter(|&(a, b)| a.0 < b.0 && image.get(b) == Some(a))
        .map(|(&a, &b)| [a, b])
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let middle = |seam: &Seam| {
        let sum: Vec3 = seam
            .edges
            .iter()
            .map(|&[a, _]| mesh.positions[a as usize])
            .sum();
        sum / seam.edges.len().max(1) as f32
    };
    let seams = seams
        .iter()
        .filter_map(|seam| {
            let [a, b] = seam.patches.map(|p| image.get(&p).copied().unwrap_or(p));
            let wanted = if a.0 <= b.0 { [a, b] } else { [b, a] };
            let reflected = mirror.reflect(middle(seam));
            let twin = seams
                .iter()
                .filter(|s| s.patches == wanted)
                .min_by(|s, t| {
                    middle(s)
                        .distance(reflected)
                        .total_cmp(&middle(t).distance(reflected))
                })?;
            Some((seam.id, twin.id))
        })
        .collect();
    MirrorPairs { patches, seams }
}
