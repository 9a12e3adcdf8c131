//! The designer's pipeline as a state machine: what an upstream change makes stale.

use coverwright::pipeline::{Own, STEPS, State, Step, state_of, states};

/// Every step done, but `step` in condition `own`.
fn done_but(step: Step, own: Own) -> [Own; 7] {
    let mut all = [Own::Done; 7];
    all[STEPS.iter().position(|&s| s == step).unwrap()] = own;
    all
}

/// The steps made (directly or not) from `step`.
fn downstream_of(step: Step) -> Vec<Step> {
    let mut found = vec![step];
    for s in STEPS {
        if s.inputs().iter().any(|i| found.contains(i)) {
            found.push(s);
        }
    }
    found.remove(0);
    found
}

#[test]
fn a_done_pipeline_is_ready() {
    assert_eq!(states(&[Own::Done; 7]), [State::Ready; 7]);
}

#[test]
fn a_step_being_redone_makes_exactly_what_is_made_from_it_stale() {
    for step in STEPS {
        for own in [Own::Running, Own::Outdated, Own::Failed] {
            let shown = states(&done_but(step, own));
            let after = downstream_of(step);
            for (s, state) in STEPS.iter().zip(shown) {
                let expected = if *s == step {
                    match own {
                        Own::Running => State::Working,
                        Own::Outdated => State::Stale,
                        _ => State::Failed,
                    }
                } else if after.contains(s) {
                    State::Stale
                } else {
                    State::Ready
                };
                assert_eq!(state, expected, "{s:?} with {step:?} {own:?}: {shown:?}");
            }
        }
    }
}

#[test]
fn the_opening_does_not_wait_for_the_pattern_and_export_waits_for_both() {
    assert_eq!(
        downstream_of(Step::Pattern),
        [Step::Uncover, Step::Export],
        "the opening is picked on the patches, not the pattern"
    );
    let flattening = done_but(Step::Pattern, Own::Running);
    assert_eq!(state_of(&flattening, Step::Opening), State::Ready);
    assert_eq!(state_of(&flattening, Step::Export), State::Stale);
}

#[test]
fn a_draping_cover_needs_no_opening_and_its_export_can_be_ready() {
    let mut own = [Own::Done; 7];
    own[4] = Own::Skipped;
    own[5] = Own::Skipped;
    let shown = states(&own);
    assert_eq!(shown[4], State::NotNeeded);
    assert_eq!(shown[5], State::NotNeeded);
    assert_eq!(shown[6], State::Ready);
}

#[test]
fn steps_without_results_wait_rather_than_go_stale() {
    // A new model loading: the cover, patches and the rest have nothing yet.
    let mut own = [Own::Absent; 7];
    own[0] = Own::Running;
    let shown = states(&own);
    assert_eq!(shown[0], State::Working);
    assert!(shown[1..].iter().all(|&s| s == State::Missing), "{shown:?}");
    // Nothing exported yet, everything else done: the export is to do, not stale.
    assert_eq!(
        state_of(&done_but(Step::Export, Own::Absent), Step::Export),
        State::Missing
    );
}
