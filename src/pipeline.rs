//! The designer's pipeline as a state machine: Model → Cover → Patches → Pattern → Opening →
//! Uncover → Export. Each step reports its own condition ([`Own`]: done, running, out of date,
//! absent, failed, not needed); [`states`] combines them with the steps it depends on, so a
//! step whose input is being redone, or is out of date, shows as stale (its result no longer
//! follows) rather than ready. The window draws a badge per step from it; plain data, so it is
//! tested without a window.

/// A step of the pipeline, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// The model file, loaded.
    Model,
    /// The cover mesh built from it (G and C0).
    Cover,
    /// The cover cut into patches.
    Patches,
    /// Every patch flattened.
    Pattern,
    /// The seams left open.
    Opening,
    /// The uncovering test's verdict.
    Uncover,
    /// The printed pattern written to a file.
    Export,
}

/// Every step, in pipeline order.
pub const STEPS: [Step; 7] = [
    Step::Model,
    Step::Cover,
    Step::Patches,
    Step::Pattern,
    Step::Opening,
    Step::Uncover,
    Step::Export,
];

impl Step {
    /// The steps whose results this one is made from.
    pub fn inputs(self) -> &'static [Step] {
        match self {
            Step::Model => &[],
            Step::Cover => &[Step::Model],
            Step::Patches => &[Step::Cover],
            Step::Pattern | Step::Opening => &[Step::Patches],
            Step::Uncover | Step::Export => &[Step::Pattern, Step::Opening],
        }
    }

    /// The step's name as the window shows it.
    pub fn name(self) -> &'static str {
        match self {
            Step::Model => "Model",
            Step::Cover => "Cover",
            Step::Patches => "Patches",
            Step::Pattern => "Pattern",
            Step::Opening => "Opening",
            Step::Uncover => "Uncover",
            Step::Export => "Export",
        }
    }

    /// Its place in [`STEPS`] (and in [`states`]'s answer).
    pub fn index(self) -> usize {
        STEPS
            .iter()
            .position(|&s| s == self)
            .expect("every step is listed")
    }
}

/// A step's own condition, as its part of the window knows it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Own {
    /// Its result is in place for its current settings.
    Done,
    /// It is being computed.
    Running,
    /// Its result is older than its settings: it will be redone.
    Outdated,
    /// It has no result yet.
    #[default]
    Absent,
    /// It could not be computed.
    Failed,
    /// This design does not need it (a draping cover needs no opening).
    Skipped,
}

/// A step's state as shown: its own condition combined with its inputs'.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Done, and everything it is made from is too.
    Ready,
    /// Being computed.
    Working,
    /// It has a result, but that no longer follows its settings or its inputs.
    Stale,
    /// No result yet (waiting for the user, or for its inputs).
    Missing,
    /// Its computation failed.
    Failed,
    /// Not needed for this design.
    NotNeeded,
}

impl State {
    /// Whether the steps made from this one can be ready.
    fn lets_through(self) -> bool {
        matches!(self, State::Ready | State::NotNeeded)
    }

    /// A one-word label for the badge.
    pub fn label(self) -> &'static str {
        match self {
            State::Ready => "ready",
            State::Working => "working",
            State::Stale => "stale",
            State::Missing => "to do",
            State::Failed => "failed",
            State::NotNeeded => "not needed",
        }
    }
}

/// The shown state of every step (in [`STEPS`] order) from their own conditions (also in
/// that order).
pub fn states(own: &[Own; 7]) -> [State; 7] {
    let mut shown = [State::Missing; 7];
    for step in STEPS {
        let i = step.index();
        let inputs_ready = step
            .inputs()
            .iter()
            .all(|input| shown[input.index()].lets_through());
        shown[i] = match (own[i], inputs_ready) {
            (Own::Skipped, _) => State::NotNeeded,
            (Own::Failed, _) => State::Failed,
            (Own::Running, _) => State::Working,
            (Own::Done, true) => State::Ready,
            (Own::Done | Own::Outdated, _) => State::Stale,
            (Own::Absent, _) => State::Missing,
        };
    }
    shown
}

/// The shown state of one step.
pub fn state_of(own: &[Own; 7], step: Step) -> State {
    states(own)[step.index()]
}
