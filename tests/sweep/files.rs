//! Every sweep file shipped in `sweeps/` parses, and every case of every grid point builds a
//! valid aircraft.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::sweep::input::spec::SweepSpec;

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

/// The paper-fit study (`sweeps/paper_fit/`): its sweep files are valid and point at the
/// shipped fitted aircraft, and its fit file's every varied key is, in
/// `assets/aircraft/paper_fit.toml`, marked FITTED with the fit file's bound and lies within
/// that bound (the aircraft is what the fit wrote, not hand-edited out of its bounds).
#[test]
fn the_paper_fit_study_and_its_aircraft_agree() {
    use tiltsweep::fit::FitSpec;
    use tiltsweep::sweep::input::keypath;

    let dir = std::path::Path::new("sweeps/paper_fit");
    let mut sweeps = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.file_name().is_some_and(|n| n == "fit.toml") {
            continue;
        }
        let spec = SweepSpec::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        spec.check_aircraft(|v| AircraftSpec::from_value(v, &path.display().to_string()))
            .unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("aircraft = \"../../assets/aircraft/paper_fit.toml\""),
            "{}",
            path.display()
        );
        sweeps += 1;
    }
    // Fig. 11-24 (six sweeps) and the tilt x speed map.
    assert_eq!(sweeps, 7);

    let fit = FitSpec::from_file(&dir.join("fit.toml")).unwrap_or_else(|e| panic!("{e}"));
    let fitted_text = std::fs::read_to_string("assets/aircraft/paper_fit.toml").unwrap();
    let fitted: toml::Value = toml::from_str(&fitted_text).unwrap();
    assert_eq!(fit.keys.len(), 5);
    for key in &fit.keys {
        let value = keypath::number_at(&fitted, &key.key)
            .unwrap_or_else(|| panic!("{} missing from paper_fit.toml", key.key));
        assert!(
            key.min <= value && value <= key.max,
            "{} = {value} outside {}..{}",
            key.key,
            key.min,
            key.max
        );
        let mark = format!("{} = ", key.key);
        let header_line = fitted_text
            .lines()
            .find(|l| l.starts_with("#   ") && l.contains(&mark))
            .unwrap_or_else(|| panic!("no FITTED header line for {}", key.key));
        let bound = format!("FITTED (bound {}..{}", key.min, key.max);
        assert!(header_line.contains(&bound), "{header_line} lacks {bound}");
    }
}
