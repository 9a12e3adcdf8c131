//! The opening advisor in the window. In the Opening section, **Suggest** (with the kind of
//! opening and the side wanted) searches in the background for the shortest openings that let
//! the object out, each judged by the uncovering test on the pieces as printed, and lists them
//! as they pass, with the search's progress and the least opening any design could have;
//! each is then trimmed at its ends while it still passes.
//! Hovering one previews it on the cover; clicking one makes it the opening (one undo step, as
//! any edit); **Watch** also runs its uncovering in the 3D view. The stuck alert asks here for
//! a larger opening than the stuck one.
//!
//! The section only notes what the user asks ([`AdvisorPanel`]'s intents); [`run_advisor`]
//! starts and polls the search and puts a chosen suggestion on the [`OpeningPanel`].

use super::Workspace;
use super::background::CoverInputs;
use super::opening::OpeningPanel;
use super::preview::PreviewSync;
use super::print::PrintView;
use crate::cloth::advisor::{self, Advice, Kind, SIDES, Wishes};
use crate::cloth::opening::OpenSeam;
use crate::cover::CoverKind;
use crate::pattern::tested::{self, PrintedCover};
use crate::sim::cloth::{RelaxSettings, SimControl};
use crate::sim::flattening::PatchPieces;
use crate::sim::uncover::UncoverSettings;
use bevy::prelude::*;
use bevy::tasks::futures_lite::future::{block_on, poll_once};
use bevy::tasks::{AsyncComputeTaskPool, Task};
use bevy_egui::egui;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// What a search's suggestions are for: they hold while the cover, its patterns and the
/// test's and fabric's parameters do.
type Basis = CoverInputs;

/// A search in flight.
struct Search {
    /// What it searches for.
    basis: Basis,
    task: Task<Result<Advice, String>>,
    /// Set to stop it (the user's Stop, or its patches changed).
    stop: Arc<AtomicBool>,
    /// The advice the search has shown (after a round of tests) since a frame last took it.
    so_far: Arc<Mutex<Option<Advice>>>,
}

/// The advisor's choices, intents and findings.
#[derive(Resource)]
pub struct AdvisorPanel {
    /// The kind of opening to look for.
    pub kind: Kind,
    /// The side wanted (an index into [`SIDES`]), or any.
    pub side: Option<usize>,
    /// A search asked for and not started yet: its wishes.
    asked: Option<Wishes>,
    /// Stop the search running.
    stop_asked: bool,
    /// A suggestion chosen in the list (its rank), and whether to watch its uncovering.
    picked: Option<(usize, bool)>,
    /// The suggestion the pointer is over (its rank).
    hovered: Option<usize>,
    search: Option<Search>,
    /// The advice of the search running or last run, and what it is for.
    advice: Option<(Basis, Advice)>,
    /// Why the last search could not run.
    failure: Option<String>,
}

impl Default for AdvisorPanel {
    fn default() -> Self {
        AdvisorPanel {
            kind: Kind::Zipper,
            side: None,
            asked: None,
            stop_asked: false,
            picked: None,
            hovered: None,
            search: None,
            advice: None,
            failure: None,
        }
    }
}

impl AdvisorPanel {
    /// The panel at launch, with a search asked for if `suggest`.
    pub fn at_launch(suggest: bool) -> Self {
        AdvisorPanel {
            asked: suggest.then(Wishes::default),
            ..Default::default()
        }
    }

    /// The wishes the panel's choices make.
    fn wishes(&self) -> Wishes {
        Wishes {
            kind: self.kind,
            prefer: self.side.map(|i| SIDES[i].1),
            ..Wishes::default()
        }
    }

    /// Asks for openings longer than `stuck_mm` (the stuck alert's offer; any length when
    /// that is not known).
    pub fn ask_larger_than(&mut self, stuck_mm: Option<f32>) {
        self.asked = Some(Wishes {
            min_length_mm: stuck_mm,
            ..self.wishes()
        });
    }

    /// Whether a search is asked for or running.
    pub fn busy(&self) -> bool {
        self.asked.is_some() || self.search.is_some()
    }

    /// Whether a search has finished with advice.
    pub fn finished(&self) -> bool {
        !self.busy() && (self.advice.is_some() || self.failure.is_some())
    }
}

/// How many suggestions the window lists.
const LISTED: usize = 3;

/// Starts an asked-for search, polls the running one, drops advice whose cover or parameters
/// changed, and previews the suggestion under the pointer and puts a chosen one on the
/// opening.
#[allow(clippy::too_many_arguments)]
pub fn run_advisor(
    workspace: Res<Workspace>,
    sync: Res<PreviewSync>,
    relax: Res<RelaxSettings>,
    uncover: Res<UncoverSettings>,
    print: Res<PrintView>,
    pieces: PatchPieces,
    mut opening: ResMut<OpeningPanel>,
    mut control: ResMut<SimControl>,
    mut advisor: ResMut<AdvisorPanel>,
) {
    let advisor = &mut *advisor;
    let basis = CoverInputs::now(&workspace, &sync, &relax, &uncover, &print);
    if let Some(search) = &mut advisor.search {
        // Taken, not copied: a frame copies the advice only when the search has shown more.
        let so_far = search.so_far.lock().ok().and_then(|mut a| a.take());
        if let Some(so_far) = so_far {
            advisor.advice = Some((search.basis.clone(), so_far));
        }
        if advisor.stop_asked {
            search.stop.store(true, Ordering::Relaxed);
        }
        if let Some(done) = block_on(poll_once(&mut search.task)) {
            match done {
                Ok(advice) => advisor.advice = Some((search.basis.clone(), advice)),
                Err(why) => advisor.failure = Some(why),
            }
            advisor.search = None;
        }
    }
    if advisor.stop_asked {
        advisor.asked = None; // a search waiting to start is stopped too
        advisor.stop_asked = false;
    }
    // Another cover or parameters: other seams, other verdicts.
    if advisor.advice.as_ref().is_some_and(|(b, _)| *b != basis) {
        advisor.advice = None;
        advisor.hovered = None;
    }
    if let Some(search) = advisor.search.as_ref().filter(|s| s.basis != basis) {
        search.stop.store(true, Ordering::Relaxed);
    }
    let suggestions = advisor.advice.as_ref().map(|(_, a)| &a.suggestions[..]);
    let open_of = |rank: usize| {
        suggestions
            .and_then(|s| s.get(rank))
            .map(|s| s.open.clone())
    };
    let preview = advisor.hovered.and_then(open_of);
    if opening.preview != preview {
        opening.preview = preview;
    }
    if let Some((rank, watch)) = advisor.picked.take()
        && let Some(open) = open_of(rank)
    {
        opening.open = open;
        if watch {
            opening.ask_run();
            control.paused = false;
        }
    }
    let ready = pieces.ready()
        && opening.follows(workspace.segmentation_generation)
        && advisor.search.is_none();
    if !ready || advisor.asked.is_none() {
        return;
    }
    let wishes = advisor.asked.take().expect("checked above");
    advisor.failure = None;
    if workspace.params.kind == CoverKind::Draping {
        advisor.failure = Some("a draping cover comes off through its open bottom".into());
        return;
    }
    let Some(bench) = basis.printed_cover(&workspace, &opening.seams, &pieces) else {
        advisor.failure = Some("build the cover and cut it into patches first".into());
        return;
    };
    advisor.advice = None;
    advisor.hovered = None;
    advisor.search = Some(start(bench, wishes, basis));
}

/// Starts a search on `bench` for openings that keep to `wishes`, in a task.
fn start(bench: PrintedCover, wishes: Wishes, basis: Basis) -> Search {
    let stop = Arc::new(AtomicBool::new(false));
    let so_far = Arc::new(Mutex::new(None));
    let (task_stop, task_so_far) = (Arc::clone(&stop), Arc::clone(&so_far));
    let task = AsyncComputeTaskPool::get().spawn(async move {
        let show = |advice: &Advice| {
            if let Ok(mut shown) = task_so_far.lock() {
                *shown = Some(advice.clone());
            }
        };
        let search = tested::Search {
            count: LISTED,
            budget: advisor::DEFAULT_BUDGET,
            workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        bench
            .advise(&wishes, search, &task_stop, show)
            .map_err(|e| e.to_string())
    });
    Search {
        basis,
        task,
        stop,
        so_far,
    }
}

/// The advisor's part of the Opening section: the kind and side, Suggest (or Stop), the
/// search's progress, and the suggestions to hover, pick or watch.
pub fn advisor_section(ui: &mut egui::Ui, advisor: &mut AdvisorPanel) {
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt("advisor kind")
            .selected_text(advisor.kind.name())
            .show_ui(ui, |ui| {
                for kind in Kind::ALL {
                    ui.selectable_value(&mut advisor.kind, kind, kind.name());
                }
            });
        let side = |s: Option<usize>| s.map_or("any side", |i| SIDES[i].0);
        egui::ComboBox::from_id_salt("advisor side")
            .selected_text(side(advisor.side))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut advisor.side, None, side(None));
                for i in 0..SIDES.len() {
                    ui.selectable_value(&mut advisor.side, Some(i), side(Some(i)));
                }
            });
        if advisor.busy() {
            if ui.button("Stop").clicked() {
                advisor.stop_asked = true;
            }
        } else if ui
            .button("Suggest")
            .on_hover_text("Find the shortest openings along the seams that let the object out")
            .clicked()
        {
            advisor.asked = Some(advisor.wishes());
        }
    });
    if let Some(why) = &advisor.failure {
        ui.colored_label(egui::Color32::from_rgb(255, 110, 100), why);
    }
    let searching = advisor.busy();
    let Some((_, advice)) = &advisor.advice else {
        if searching {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("looking for openings…");
            });
        }
        return;
    };
    ui.small(format!(
        "No opening shorter than {:.0} mm can let it out (its smallest girth is {:.0} mm).",
        advice.bound.least_mm, advice.bound.girth_mm
    ));
    // Probes past the budget count too.
    let tried = advice
        .candidates
        .min(advisor::DEFAULT_BUDGET)
        .max(advice.tested);
    let passed = advice.suggestions.len();
    let progress = format!(
        "{} of {tried} openings tested, {passed} pass",
        advice.tested
    );
    if searching {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(progress);
        });
    } else if passed == 0 {
        let why = if advice.cancelled {
            "stopped"
        } else {
            "none passes"
        };
        ui.label(format!("{progress}: {why}; allow another side or kind"));
    } else {
        ui.label(progress);
    }
    if passed > 0 {
        ui.small("Point at one to see it on the cover, click it to make it the opening.");
    }
    let mut hovered = None;
    for (rank, s) in advice.suggestions.iter().enumerate() {
        let text = format!(
            "{}. seams {} · {:.0} mm · buy a {} cm zipper",
            rank + 1,
            seams_text(&s.open),
            s.length_mm,
            s.zipper_cm
        );
        ui.horizontal(|ui| {
            let row = ui.selectable_label(false, text);
            if row.hovered() {
                hovered = Some(rank);
            }
            if row.clicked() {
                advisor.picked = Some((rank, false));
            }
            if ui
                .small_button("Watch")
                .on_hover_text("Make it the opening and pull the object out")
                .clicked()
            {
                advisor.picked = Some((rank, true));
            }
        });
    }
    advisor.hovered = hovered;
}

/// The seams of an opening in the user's words: `0 (80%) 4`, a trimmed seam with the share
/// of it open.
fn seams_text(open: &[OpenSeam]) -> String {
    let seams: Vec<String> = open
        .iter()
        .map(|o| match o.fraction {
            f if f < 1.0 => format!("{} ({:.0}%)", o.seam.0, 100.0 * f),
            _ => o.seam.0.to_string(),
        })
        .collect();
    seams.join(" ")
}
