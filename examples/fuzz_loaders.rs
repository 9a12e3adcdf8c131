//! Fuzzes the model loaders for a while: `cargo run --release --example fuzz_loaders --
//! --minutes N [--loader obj|stl|ply|gltf|xyz]` mutates valid files of each loader (bit flips,
//! cut lengths, huge counts, swapped tokens) for N minutes per loader, loads every mutant, and
//! prints per loader the inputs tried, how they ended, the slowest load and the most memory one
//! held at once. Exits 1 on any panic, on a load over 5 s or over 256 MiB.

use rand::SeedableRng;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

#[path = "../tests/suite/fuzz_inputs.rs"]
mod fuzz_inputs;

/// The system allocator, counting the bytes held and the most held since the last reset.
struct Counting;

static HELD: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let held = HELD.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(held, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        HELD.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// A load slower than this, or holding more than this, fails the run.
const TIME_BOUND: Duration = Duration::from_secs(5);
const MEMORY_BOUND: usize = 256 << 20;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let minutes: f64 = value("--minutes").map_or(1.0, |m| m.parse().expect("--minutes N"));
    let only = value("--loader");
    // Panics are counted, not printed one by one.
    std::panic::set_hook(Box::new(|_| {}));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5EED);
    let mut failed = false;
    println!("| loader | inputs | loaded | refused | panics | slowest | most memory held |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (loader, seeds) in fuzz_inputs::seeds() {
        if only.as_deref().is_some_and(|o| o != loader) {
            continue;
        }
        let (mut tried, mut loaded, mut refused, mut panics) = (0u64, 0u64, 0u64, 0u64);
        let (mut slowest, mut most) = (Duration::ZERO, 0usize);
        let end = Instant::now() + Duration::from_secs_f64(minutes * 60.0);
        // Hostile files first, then mutants of the seeds (and of earlier mutants) until time is up.
        let mut inputs: Vec<fuzz_inputs::File> = fuzz_inputs::hostile()
            .into_iter()
            .filter(|(name, _)| {
                name.contains(loader) || (loader == "gltf" && name.ends_with(".glb"))
            })
            .collect();
        let mut pool: Vec<fuzz_inputs::File> = seeds.clone();
        while Instant::now() < end {
            let (name, bytes) = inputs.pop().unwrap_or_else(|| {
                let (name, parent) = &pool[rand::Rng::random_range(&mut rng, 0..pool.len())];
                (name, fuzz_inputs::mutate(parent, &mut rng))
            });
            let before = HELD.load(Ordering::Relaxed);
            PEAK.store(before, Ordering::Relaxed);
            let (outcome, took) = fuzz_inputs::load_once(name, &bytes);
            let held = PEAK.load(Ordering::Relaxed).saturating_sub(before);
            tried += 1;
            slowest = slowest.max(took);
            most = most.max(held);
            match outcome {
                fuzz_inputs::Outcome::Loaded => {
                    loaded += 1;
                    // A mutant that still loads is a good parent for further mutants.
                    if pool.len() < 64 {
                        pool.push((name, bytes));
                    }
                }
                fuzz_inputs::Outcome::Refused => refused += 1,
                fuzz_inputs::Outcome::Panicked(message) => {
                    panics += 1;
                    let file = std::env::temp_dir().join(format!("fuzz-panic-{tried}-{name}"));
                    let _ = std::fs::write(&file, &bytes);
                    eprintln!(
                        "{loader}: panic ({message}), input kept in {}",
                        file.display()
                    );
                }
            }
            if took > TIME_BOUND || held > MEMORY_BOUND {
                eprintln!("{loader}: {name} took {took:?} and held {held} bytes");
                failed = true;
            }
        }
        failed |= panics > 0;
        println!(
            "| {loader} | {tried} | {loaded} | {refused} | {panics} | {:.1} ms | {:.1} MiB |",
            slowest.as_secs_f64() * 1000.0,
            most as f64 / (1 << 20) as f64
        );
    }
    if failed {
        std::process::exit(1);
    }
}
