//! The print view's true-shape nesting in the background: the pattern laid out by the quick
//! skyline shows at once, and the nested one replaces it when the task ends; meanwhile the
//! view shows the nesting's progress and best length, and Stop ends it, keeping its best.

use crate::flatten::Patterns;
use crate::mesh::TriMesh;
use crate::pattern::{Pattern, PatternOptions, build_with_progress};
use crate::segment::Seam;
use bevy::tasks::futures_lite::future::{block_on, poll_once};
use bevy::tasks::{AsyncComputeTaskPool, Task};
use std::collections::BTreeSet;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};

/// A nesting under way.
pub struct Nesting {
    task: Task<Result<Pattern, String>>,
    progress: Arc<Progress>,
}

/// What the task tells the window, and the window the task.
#[derive(Default)]
struct Progress {
    /// The share of the search used, in thousandths.
    permille: AtomicU32,
    /// The best length so far (f64 bits, mm).
    best: AtomicU64,
    /// Set to stop the search.
    stop: AtomicBool,
}

impl Nesting {
    /// Starts nesting the pattern of `patterns` (with `opening`'s edges as hems) laid out by
    /// `options`.
    pub fn start(
        cover: TriMesh,
        patterns: Patterns,
        seams: Vec<Seam>,
        opening: BTreeSet<[u32; 2]>,
        options: PatternOptions,
    ) -> Nesting {
        let progress = Arc::new(Progress::default());
        let told = progress.clone();
        let task = AsyncComputeTaskPool::get().spawn(async move {
            let mut tell = |fraction: f64, best: f64| {
                told.permille
                    .store((fraction * 1000.0) as u32, Ordering::Relaxed);
                told.best.store(best.to_bits(), Ordering::Relaxed);
                !told.stop.load(Ordering::Relaxed)
            };
            build_with_progress(&cover, &patterns, &seams, &opening, &options, &mut tell)
                .map_err(|e| e.to_string())
        });
        Nesting { task, progress }
    }

    /// The nested pattern, once the task has ended.
    pub fn poll(&mut self) -> Option<Result<Pattern, String>> {
        block_on(poll_once(&mut self.task))
    }

    /// The share of the search used (0 to 1), and the best length so far (mm; 0 before the
    /// first layout).
    pub fn progress(&self) -> (f32, f64) {
        let permille = self.progress.permille.load(Ordering::Relaxed);
        let best = f64::from_bits(self.progress.best.load(Ordering::Relaxed));
        ((permille as f32 / 1000.0).min(1.0), best)
    }

    /// Asks the search to stop; it ends with its best layout.
    pub fn stop(&self) {
        self.progress.stop.store(true, Ordering::Relaxed);
    }
}

impl Drop for Nesting {
    fn drop(&mut self) {
        // A nesting no longer wanted stops instead of running out its time.
        self.stop();
    }
}
