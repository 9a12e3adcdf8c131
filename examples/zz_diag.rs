use coverwright::cloth::opening::OpenSeam;
use coverwright::cloth::relax::RelaxParams;
use coverwright::cloth::uncover::{UncoverParams, test_cover};
use coverwright::segment::SeamId;
use coverwright::sim::uncover::PREVIEW_TICKS;
use std::collections::HashMap;
#[path = "../tests/suite/openings.rs"]
#[allow(dead_code)]
mod openings;
#[path = "../tests/suite/shapes.rs"]
#[allow(dead_code)]
mod shapes;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let points = match args[0].as_str() {
        "cyl" => shapes::cylinder_points(40.0, 100.0, 48),
        "cyl60" => shapes::cylinder_points(60.0, 40.0, 48),
        _ => shapes::box_points(glam::Vec3::new(120.0, 60.0, 80.0), 3),
    };
    let seams: Vec<OpenSeam> = args[1..]
        .iter()
        .map(|s| OpenSeam {
            seam: SeamId(s.parse().unwrap()),
            fraction: 1.0,
        })
        .collect();
    let s = openings::sewn(&points);
    let opening = s.opening(&seams);
    let mut degree: HashMap<u32, usize> = HashMap::new();
    for e in &opening.edges {
        for v in e {
            *degree.entry(*v).or_default() += 1;
        }
    }
    let ends: Vec<u32> = degree
        .iter()
        .filter(|(_, d)| **d == 1)
        .map(|(v, _)| *v)
        .collect();
    let endpos: Vec<glam::Vec3> = ends
        .iter()
        .map(|&v| s.geometry.target.positions[v as usize])
        .collect();
    println!("ends {:?} at {:?}", ends, endpos);
    let limit = UncoverParams::default().strain_limit(&RelaxParams::default());
    let (test, _cloth) = test_cover(
        s.cloth.clone(),
        &s.geometry.guide.mesh,
        &opening,
        PREVIEW_TICKS,
        &UncoverParams::default(),
        &RelaxParams::default(),
        |t, c| {
            let mut over = Vec::new();
            for e in c.edges.iter() {
                let [a, b] = e.vertices;
                let st = c.positions[a as usize].distance(c.positions[b as usize]) / e.rest - 1.0;
                if st > limit {
                    let o = [t.origin[a as usize], t.origin[b as usize]];
                    let near_end = o
                        .iter()
                        .map(|v| {
                            endpos
                                .iter()
                                .map(|p| p.distance(s.geometry.target.positions[*v as usize]))
                                .fold(f32::MAX, f32::min)
                        })
                        .fold(f32::MAX, f32::min);
                    over.push((st, near_end));
                }
            }
            over.sort_by(|a, b| b.0.total_cmp(&a.0));
            if !over.is_empty() {
                println!(
                    "tick {} it {} over {}: {:?}",
                    t.ticks,
                    t.iterations(),
                    over.len(),
                    &over[..over.len().min(4)]
                );
            }
            true
        },
    )
    .unwrap();
    println!("{:?}", test.verdict);
}
