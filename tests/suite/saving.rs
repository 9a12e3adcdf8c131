//! Saving never loses what was saved before: a save that crashes between writing and the
//! rename leaves the old file whole, one that fails leaves no temporary file behind, and every
//! file the designer and the command line save is replaced by a rename, never rewritten in
//! place.

use crate::common::temp_dir;
use coverwright::atomic::{Staged, write_atomic};
use std::path::PathBuf;

/// Where the crashing child of the first test saves (unset: that test is not the child).
const CRASH_INTO: &str = "COVERWRIGHT_TEST_CRASH_INTO";

#[test]
fn a_save_that_crashes_before_the_rename_leaves_the_old_file_whole() {
    let dir = temp_dir("crash");
    let path = dir.join("design.json");
    write_atomic(&path, b"the old design").unwrap();
    // This test binary again, running only the child below, which stages a new design and
    // aborts: a real crash, no destructor runs.
    let child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "saving::crash_while_saving",
            "--ignored",
            "--nocapture",
        ])
        .env(CRASH_INTO, &path)
        .output()
        .unwrap();
    assert!(!child.status.success(), "the child was to crash");
    let staged = String::from_utf8_lossy(&child.stdout);
    assert!(
        staged.contains("staged"),
        "the child never staged: {staged}"
    );
    assert_eq!(std::fs::read(&path).unwrap(), b"the old design");
    // The new design, written in full, waits beside it (the crash left it there).
    let left: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| *p != path)
        .collect();
    assert_eq!(left.len(), 1, "{left:?}");
    assert_eq!(std::fs::read(&left[0]).unwrap(), b"the new design, whole");
    // A save that goes through replaces it.
    write_atomic(&path, b"the new design").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"the new design");
}

/// The child of the test above: stages a new design where it is told, then crashes.
#[test]
#[ignore = "run by a_save_that_crashes_before_the_rename_leaves_the_old_file_whole"]
fn crash_while_saving() {
    let path = PathBuf::from(std::env::var_os(CRASH_INTO).expect("run by the crash test"));
    let staged = Staged::write(&path, b"the new design, whole").unwrap();
    println!("staged {}", staged.temporary().display());
    // Gone at once, no destructor run (an abort would do the same, and may leave a core).
    std::process::exit(101);
}

#[test]
fn a_failed_save_leaves_the_old_file_and_nothing_else() {
    let dir = temp_dir("failed-save");
    let path = dir.join("pattern.svg");
    write_atomic(&path, b"old").unwrap();
    // Staged, then given up (an error before the rename): nothing changes, nothing is left.
    let staged = Staged::write(&path, b"new").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"old");
    drop(staged);
    // The rename itself failing: a folder where the file should go.
    let folder = dir.join("taken");
    std::fs::create_dir_all(folder.join("inside")).unwrap();
    assert!(write_atomic(&folder, b"new").is_err());
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    assert_eq!(std::fs::read(&path).unwrap(), b"old");
}

#[test]
fn every_saved_file_is_replaced_by_a_rename() {
    use std::os::unix::fs::MetadataExt;
    // A file rewritten in place keeps its inode; one renamed over gets the new file's.
    let inode = |p: &std::path::Path| std::fs::metadata(p).unwrap().ino();
    let dir = temp_dir("renamed");
    let path = dir.join("design.json");
    let design = coverwright::project::Design::default();
    design.save(&path).unwrap();
    let first = inode(&path);
    design.save(&path).unwrap();
    assert_ne!(inode(&path), first, "the design was rewritten in place");
    // What `design` and `export` write, written twice.
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/camera.obj");
    let out = dir.join("camera");
    let written = [
        "design.json",
        "report.json",
        "pattern.svg",
        "cover.obj",
        "hull.obj",
    ];
    let run = |args: &[&str]| {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_coverwright"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    };
    let design_args = [
        "design",
        model,
        "--vertices",
        "300",
        "--out",
        out.to_str().unwrap(),
    ];
    let pdf = dir.join("pattern.pdf");
    let export_args = [
        "export",
        out.to_str().unwrap(),
        "--out",
        pdf.to_str().unwrap(),
    ];
    run(&design_args);
    run(&export_args);
    let before: Vec<u64> = written.iter().map(|f| inode(&out.join(f))).collect();
    let pdf_before = inode(&pdf);
    run(&design_args);
    run(&export_args);
    for (file, old) in written.iter().zip(before) {
        assert_ne!(inode(&out.join(file)), old, "{file} was rewritten in place");
    }
    assert_ne!(inode(&pdf), pdf_before, "the export was rewritten in place");
}
