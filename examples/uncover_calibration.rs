//! The uncovering test against geometry: on generated convex shapes, where the verdict flips
//! for straight slits of 0.6 to 1.6 times the critical length (half the smallest girth), and
//! how often random zippers of whole seams come out, by the loop they open against the girth.
//!
//! `cargo run --release --example uncover_calibration -- [--random N] [--seed S]
//! [--set KEY=VALUE]...`: N random seam paths per shape (default 8). Every test runs as users
//! get it: the CLI's defaults and its 60 ticks of relaxation before the cut; `--set` changes
//! one of the test's parameters (as named in a design's `uncover.json`, e.g.
//! `--set settle_ticks=60`), which is how the defaults are chosen on these shapes and the demo.

use coverwright::cloth::opening::{OpenSeam, Opening};
use coverwright::cloth::relax::RelaxParams;
use coverwright::cloth::uncover::{Uncover, UncoverParams, Verdict};
use coverwright::cover::girth::smallest_girth;
use coverwright::segment::Seam;
use glam::Vec3;
use rand::{Rng, SeedableRng};

#[path = "../tests/suite/openings.rs"]
#[allow(dead_code)]
mod openings;
#[path = "../tests/suite/shapes.rs"]
#[allow(dead_code)]
mod shapes;

/// A shape's cover, sewn as `design` and `uncover` do with their defaults, and its girth.
struct Calibrated {
    sewn: openings::Sewn,
    girth: coverwright::cover::girth::Girth,
}

fn measured(points: &[Vec3]) -> Calibrated {
    let sewn = openings::sewn(points);
    let girth = smallest_girth(&sewn.geometry.guide.mesh.positions).expect("girth");
    Calibrated { sewn, girth }
}

impl Calibrated {
    /// A straight slit `length_mm` long across the end the object leaves by.
    fn slit(&self, length_mm: f32) -> Opening {
        let geometry = &self.sewn.geometry;
        openings::slit_across_end(
            &geometry.target,
            &geometry.guide.mesh.positions,
            self.girth.direction,
            length_mm,
        )
    }
}

fn verdict_text(test: &Uncover) -> String {
    match test.verdict {
        Some(Verdict::Success) => format!("out ({})", test.iterations()),
        Some(Verdict::Stuck(r)) => format!("stuck: {r} ({})", test.iterations()),
        None => "none".into(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |name: &str, default: u64| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let (random, seed) = (flag("--random", 8) as usize, flag("--seed", 1));
    let params = with_settings(&args);
    let limit = RelaxParams::default().max_stretch;
    let started = std::time::Instant::now();

    println!("## Slits against the critical length\n");
    let ratios: Vec<f32> = (6..=16).map(|k| k as f32 / 10.0).collect();
    print!("| shape | girth (mm) |");
    ratios.iter().for_each(|r| print!(" {r:.1} |"));
    println!(" flips at |");
    println!("|---|---:|{}---:|", "---|".repeat(ratios.len()));
    let calibrated: [(&str, Vec<Vec3>); 3] = [
        ("sphere r 50", shapes::sphere_points(50.0, 1500, 4)),
        (
            "box 120 x 60 x 80",
            shapes::box_points(Vec3::new(120.0, 60.0, 80.0), 3),
        ),
        (
            "cylinder r 40 h 100",
            shapes::cylinder_points(40.0, 100.0, 48),
        ),
    ];
    let mut flips = Vec::new();
    for (name, points) in &calibrated {
        let s = measured(points);
        let critical = 0.5 * s.girth.perimeter_mm;
        print!("| {name} | {:.0} |", s.girth.perimeter_mm);
        let mut flip: Option<f32> = None;
        for &r in &ratios {
            let opening = s.slit(r * critical);
            let test = s.sewn.test_with(&opening, &params);
            let ratio = opening.length_mm / critical;
            let out = test.verdict == Some(Verdict::Success);
            print!(" {} {ratio:.2} |", if out { "out" } else { "stuck" });
            match (out, flip) {
                (true, None) => flip = Some(ratio),
                (false, Some(_)) => flip = None,
                _ => {}
            }
        }
        let flip = flip.map_or("never".to_string(), |f| format!("{f:.2}"));
        println!(" {flip} |");
        flips.push(flip);
    }

    println!("\n## Random zippers of whole seams\n");
    println!("| shape | seams | 2L / girth | verdict | judged strain | largest strain |");
    println!("|---|---|---:|---|---:|---:|");
    let swept: Vec<(&str, Vec<Vec3>)> = vec![
        ("sphere r 50", shapes::sphere_points(50.0, 1500, 4)),
        (
            "box 120 x 60 x 80",
            shapes::box_points(Vec3::new(120.0, 60.0, 80.0), 3),
        ),
        ("cube 100", shapes::box_points(Vec3::splat(100.0), 5)),
        (
            "pencil case 200 x 60 x 35",
            shapes::box_points(Vec3::new(200.0, 35.0, 60.0), 7),
        ),
        (
            "plate 150 x 100 x 12",
            shapes::box_points(Vec3::new(150.0, 12.0, 100.0), 9),
        ),
        (
            "cylinder r 40 h 100",
            shapes::cylinder_points(40.0, 100.0, 48),
        ),
        (
            "cylinder r 60 h 40",
            shapes::cylinder_points(60.0, 40.0, 64),
        ),
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (mut large, mut large_out, mut small, mut small_out) = (0, 0, 0, 0);
    for (name, points) in &swept {
        let s = measured(points);
        let mut tried: Vec<Vec<OpenSeam>> = Vec::new();
        for _ in 0..random {
            let path = seam_path(&s.sewn.seams, 4, &mut rng);
            if path.is_empty() || tried.contains(&path) {
                continue;
            }
            tried.push(path.clone());
            let opening = s.sewn.opening(&path);
            let loop_ratio = 2.0 * opening.length_mm / s.girth.perimeter_mm;
            let test = s.sewn.test_with(&opening, &params);
            let out = test.verdict == Some(Verdict::Success);
            if loop_ratio >= 1.25 {
                large += 1;
                large_out += out as usize;
            }
            if loop_ratio * (1.0 + limit) < 1.0 {
                small += 1;
                small_out += out as usize;
            }
            let most = |history: &[f32]| 100.0 * history.iter().fold(0.0f32, |a, &b| a.max(b));
            let ids: Vec<String> = path.iter().map(|o| o.seam.0.to_string()).collect();
            println!(
                "| {name} | {} | {loop_ratio:.2} | {} | {:+.1}% | {:+.1}% |",
                ids.join(" "),
                verdict_text(&test),
                most(&test.strain_history),
                most(&test.largest_history)
            );
        }
    }
    println!("\n## The demo camera's openings\n");
    let demo = openings::sewn(&coverwright::mesh::demo::camera().positions);
    let mut demo_out = 0;
    for (what, open) in openings::TABLE_OPENINGS {
        let test = demo.test_with(&demo.opening(&open(&demo)), &params);
        demo_out += (test.verdict == Some(Verdict::Success)) as usize;
        println!("- {what}: {}", verdict_text(&test));
    }
    println!("\nflips at {}; demo: {demo_out} of 4 out", flips.join(", "));
    println!(
        "loop at least 1.25 x the girth: {large_out} of {large} came out; \
         loop stretched to the limit still under the girth: {small_out} of {small} came out \
         ({:.0} s)",
        started.elapsed().as_secs_f64()
    );
}

/// The test's defaults with every `--set KEY=VALUE` of `args` applied (a key of
/// [`UncoverParams`], a number).
fn with_settings(args: &[String]) -> UncoverParams {
    let mut json = serde_json::to_value(UncoverParams::default()).expect("params");
    for pair in args.windows(2).filter(|w| w[0] == "--set") {
        let (key, value) = pair[1].split_once('=').expect("--set KEY=VALUE");
        let number: serde_json::Value = serde_json::from_str(value).expect("a number");
        assert!(json.get(key).is_some(), "no parameter {key}");
        json[key] = number;
    }
    let params = serde_json::from_value(json).expect("params");
    println!("parameters: {params:?}\n");
    params
}

/// A random simple path of up to `most` whole seams along the seam graph (seams meet at the
/// vertices where three or more patches do), as one continuous zipper: a seam picked at
/// random, extended at either end by a random seam that does not come back to a vertex the
/// path already visits. Closed seams (a ring between two patches) are never picked.
pub fn seam_path(seams: &[Seam], most: usize, rng: &mut impl Rng) -> Vec<OpenSeam> {
    let ends = |s: &Seam| [s.edges[0][0], s.edges[s.edges.len() - 1][1]];
    let open: Vec<&Seam> = seams
        .iter()
        .filter(|s| !s.edges.is_empty() && ends(s)[0] != ends(s)[1])
        .collect();
    if open.is_empty() {
        return Vec::new();
    }
    let first = open[rng.random_range(0..open.len())];
    let mut path = vec![first];
    let [mut head, mut tail] = ends(first);
    let mut visited: Vec<u32> = vec![head, tail];
    let target = rng.random_range(1..=most.max(1));
    while path.len() < target {
        let candidates: Vec<(&Seam, bool)> = open
            .iter()
            .filter(|s| !path.iter().any(|p| p.id == s.id))
            .filter_map(|&s| {
                let [a, b] = ends(s);
                let at_tail =
                    (a == tail && !visited.contains(&b)) || (b == tail && !visited.contains(&a));
                let at_head =
                    (a == head && !visited.contains(&b)) || (b == head && !visited.contains(&a));
                match (at_tail, at_head) {
                    (true, _) => Some((s, true)),
                    (false, true) => Some((s, false)),
                    _ => None,
                }
            })
            .collect();
        if candidates.is_empty() {
            break;
        }
        let (next, at_tail) = candidates[rng.random_range(0..candidates.len())];
        let [a, b] = ends(next);
        let joint = if at_tail { tail } else { head };
        let far = if a == joint { b } else { a };
        visited.push(far);
        if at_tail {
            tail = far;
        } else {
            head = far;
        }
        path.push(next);
    }
    path.iter().map(|s| OpenSeam::whole(s.id)).collect()
}
