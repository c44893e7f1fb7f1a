//! Every sweep file shipped in `sweeps/` parses, and every case of every grid point builds a
//! valid aircraft.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::sweep::spec::SweepSpec;

#[test]
fn shipped_sweep_files_are_valid() {
    let mut count = 0;
    for entry in std::fs::read_dir("sweeps").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let spec = SweepSpec::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            spec.check_aircraft(|v| AircraftSpec::from_value(v, &path.display().to_string()))
                .unwrap_or_else(|e| panic!("{e}"));
            count += 1;
        }
    }
    assert!(count >= 1);
}
