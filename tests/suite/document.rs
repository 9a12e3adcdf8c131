//! The design as the window edits it: undo and redo over every kind of edit, merged while a
//! slider moves, the unsaved-changes marker, save and open giving back the same design, and
//! the autosave sidecar a crash leaves behind.

use crate::common::temp_dir;
use coverwright::cloth::opening::OpenSeam;
use coverwright::document::{AUTOSAVE_SECONDS, Document, MERGE_SECONDS, changed_parts};
use coverwright::project::Design;
use coverwright::segment::SeamId;

/// The default design with its relaxation stiffness at `s`.
fn stiffness(design: &Design, s: f32) -> Design {
    let mut d = design.clone();
    d.relax.stiffness = s;
    d
}

#[test]
fn undo_and_redo_step_over_every_edit_and_a_slider_drag_is_one_step() {
    let start = Design::default();
    let mut doc = Document::new(start.clone());
    assert!(!doc.is_dirty(), "a new document has nothing unsaved");
    assert!(!doc.record(start.clone(), 0.0), "no change, no step");
    // A slider dragged through three values within a second: one step.
    for (i, s) in [0.55, 0.6, 0.7].into_iter().enumerate() {
        assert!(doc.record(stiffness(doc.design(), s), 0.1 * i as f64));
    }
    // Two openings clicked in quick succession: a step each.
    let mut clicked = doc.design().clone();
    clicked.opening.push(OpenSeam::whole(SeamId(0)));
    doc.record(clicked.clone(), 0.3);
    let mut unclicked = clicked.clone();
    unclicked.opening.clear();
    doc.record(unclicked, 0.35);
    assert_eq!(doc.undo(), Some(&clicked));
    assert_eq!(doc.undo(), Some(&stiffness(&start, 0.7)));
    // Then the opening, and the cover: two more steps.
    let mut opened = doc.design().clone();
    opened.opening.push(OpenSeam::whole(SeamId(2)));
    doc.record(opened.clone(), 0.5);
    let mut bigger = opened.clone();
    bigger.cover.play_mm = 5.0;
    doc.record(bigger.clone(), 0.6);
    assert!(doc.is_dirty());
    assert_eq!(changed_parts(&opened, &bigger), vec!["cover"]);
    // The same slider again after a pause is a step of its own.
    let later = stiffness(&bigger, 0.9);
    doc.record(later.clone(), 0.6 + MERGE_SECONDS + 0.1);
    assert_eq!(doc.undo(), Some(&bigger));
    assert_eq!(doc.undo(), Some(&opened));
    assert_eq!(doc.undo(), Some(&stiffness(&start, 0.7)));
    assert_eq!(doc.undo(), Some(&start), "the whole drag undoes at once");
    assert_eq!(doc.undo(), None);
    assert!(!doc.is_dirty(), "undone back to what was opened");
    assert_eq!(doc.redo(), Some(&stiffness(&start, 0.7)));
    assert_eq!(doc.redo(), Some(&opened));
    // A new edit after undoing drops what could be redone.
    let mut other = opened.clone();
    other.pattern.seam_allowance_mm = 15.0;
    doc.record(other.clone(), 10.0);
    assert_eq!(doc.can_undo_redo(), (true, false));
    assert_eq!(doc.redo(), None);
    assert_eq!(doc.undo(), Some(&opened));
}

#[test]
fn saving_and_opening_give_back_the_same_design_and_clear_the_marker() {
    let dir = temp_dir("document-save");
    let path = dir.join("camera.cover.json");
    let mut doc = Document::new(Design::default());
    assert!(doc.title().starts_with("untitled —"));
    let mut design = stiffness(doc.design(), 0.42);
    design.pattern.smoothing = 3;
    design.opening.push(OpenSeam::middle(SeamId(1), 0.5));
    doc.record(design.clone(), 0.0);
    assert!(doc.title().contains('•'), "{}", doc.title());
    doc.save_as(&path).unwrap();
    assert!(!doc.is_dirty());
    assert_eq!(doc.title(), "camera.cover.json — Coverwright");
    let again = Document::open(&path).unwrap();
    assert_eq!(again.design(), &design);
    assert!(!again.is_dirty());
    // A folder that is not there: an error naming the file; the saved one stays whole.
    let error = doc
        .save_as(&dir.join("missing/x.cover.json"))
        .unwrap_err()
        .to_string();
    assert!(error.contains("missing/x.cover.json"), "{error}");
    assert_eq!(Document::open(&path).unwrap().design(), &design);
    // Not a design: the error says so.
    std::fs::write(dir.join("bad.cover.json"), "{ not json").unwrap();
    let error = Document::open(&dir.join("bad.cover.json"))
        .unwrap_err()
        .to_string();
    assert!(error.contains("bad.cover.json") && error.contains("not a Coverwright design"));
}

#[test]
fn unsaved_changes_are_autosaved_beside_the_file_and_offered_back() {
    let dir = temp_dir("document-autosave");
    let path = dir.join("teapot.cover.json");
    let mut doc = Document::new(Design::default());
    doc.save_as(&path).unwrap();
    assert_eq!(doc.autosave(0.0).unwrap(), None, "nothing unsaved");
    let changed = stiffness(doc.design(), 0.3);
    doc.record(changed.clone(), 1.0);
    let sidecar = doc.autosave(1.0).unwrap().expect("autosaved");
    assert_eq!(sidecar, dir.join("teapot.cover.json.autosave"));
    assert_eq!(
        doc.autosave(1.0 + AUTOSAVE_SECONDS / 2.0).unwrap(),
        None,
        "not again so soon"
    );
    // The window closes without saving: opening the file again offers the autosave back.
    let reopened = Document::open(&path).unwrap();
    assert_eq!(reopened.design(), &Design::default());
    let recovered = reopened.recovery().expect("the autosave is offered");
    assert_eq!(recovered, changed);
    let mut reopened = reopened;
    reopened.restore(recovered, 0.0);
    assert!(reopened.is_dirty(), "restored, not yet saved");
    assert_eq!(reopened.undo(), Some(&Design::default()));
    // Saving removes the sidecar: nothing is offered after.
    doc.save_as(&path).unwrap();
    assert!(!sidecar.exists());
    assert_eq!(Document::open(&path).unwrap().recovery(), None);
}
