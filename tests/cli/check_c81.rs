//! `tiltsweep check FILE.c81` validates C81 airfoil tables through the library's reader.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::{assert_success, tiltsweep};

#[test]
fn check_accepts_the_shipped_c81_table_and_describes_its_grids() {
    let out = tiltsweep()
        .args(["check", "assets/airfoils/synthetic_thin12.c81"])
        .output()
        .unwrap();
    assert_success(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    // The header says 11 Mach numbers and 87 angles for each coefficient (118711871187).
    assert!(text.contains("C81 airfoil"), "{text}");
    assert!(text.contains("87 alpha x 11 Mach, Mach 0..0.9"), "{text}");
}

#[test]
fn check_rejects_a_broken_c81_table_naming_file_entry_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string("assets/airfoils/synthetic_thin12.c81").unwrap();
    // The first angle of the lift table moved from -180 to -170 deg: the table no longer covers
    // -180..180 and is not increasing (the next row is -175).
    let bad = good.replacen(" -180.0 ", " -170.0 ", 1);
    assert_ne!(bad, good);
    let path = dir.path().join("broken.C81");
    std::fs::write(&path, bad).unwrap();
    let out = tiltsweep().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("broken.C81") && err.contains("lift") && err.contains("-170"),
        "{err}"
    );
}

#[test]
fn check_rejects_unknown_file_types() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("table.dat");
    std::fs::write(&path, "x").unwrap();
    let out = tiltsweep().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains(".c81"));
}
