use coverwright::cloth::Cloth;
use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cloth::relax::{Contact, Hull, RelaxParams, relax_outside};
use coverwright::cloth::uncover::{Uncover, UncoverParams};
use coverwright::cover::{self, CoverParams};
use coverwright::flatten::{FlattenOptions, flatten_patches};
use coverwright::segment;
use coverwright::segment::auto::{AutoOptions, auto_segment};
use coverwright::sim::uncover::PREVIEW_TICKS;
use glam::Vec3;
#[path = "../tests/suite/shapes.rs"]
#[allow(dead_code)]
mod shapes;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let points = shapes::box_points(Vec3::new(150.0, 12.0, 100.0), 9);
    let geometry = cover::build(&points, &CoverParams::default()).unwrap();
    let seg = auto_segment(&geometry.target, &AutoOptions::default()).unwrap();
    let patterns = flatten_patches(&geometry.target, &seg, &FlattenOptions::default()).unwrap();
    let mut cloth = Cloth::from_patterns(&geometry.target, &patterns).unwrap();
    let seams = segment::seams(&geometry.target, &seg);
    let open: Vec<OpenSeam> = args.iter().map(|s| s.parse().unwrap()).collect();
    let opening = Opening::from_seams(&geometry.target.positions, &seams, &open).unwrap();
    for s in &seams {
        if open.iter().any(|o| o.seam == s.id) {
            let a = geometry.target.positions[s.edges[0][0] as usize];
            let b = geometry.target.positions[s.edges[s.edges.len() - 1][1] as usize];
            println!(
                "seam {} patches {:?} from {:.0?} to {:.0?}",
                s.id.0, s.patches, a, b
            );
        }
    }
    let guide = &geometry.guide.mesh;
    let hull = Hull::new(guide).unwrap();
    let relaxation = RelaxParams::default();
    let params = UncoverParams::default();
    let mut contact = Contact::default();
    for _ in 0..PREVIEW_TICKS {
        relax_outside(&mut cloth, &relaxation, &hull, &mut contact);
    }
    let mut test = Uncover::new(&mut cloth, &opening, guide).unwrap();
    contact.follow_cut(&test.origin);
    println!(
        "opening {:.1} mm, cloth faces {} of {}",
        opening.length_mm,
        cloth.faces.len(),
        geometry.target.faces.len()
    );
    let gn = guide.vertex_normals();
    loop {
        let v = test
            .step(&mut cloth, &hull, &mut contact, &params, &relaxation)
            .unwrap();
        if v.is_some() {
            let cov = test.covered(&cloth).unwrap();
            let mut bins = std::collections::BTreeMap::new();
            for &c in &cov {
                *bins
                    .entry(format!("{:.0?}", gn[c as usize].round()))
                    .or_insert(0) += 1;
            }
            let mut all = std::collections::BTreeMap::new();
            for n in &gn {
                *all.entry(format!("{:.0?}", n.round())).or_insert(0) += 1;
            }
            println!(
                "{v:?} tick {} it {} covered {} by normal {:?}\n all {:?}",
                test.ticks,
                test.iterations(),
                cov.len(),
                bins,
                all
            );
            break;
        }
    }
}
