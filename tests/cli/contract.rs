//! The command line's contract, row by row, running the real binary: for every bad input the
//! exit code (2 bad input, 1 failed analysis) and fragments the message must hold (the file's
//! resolved path, the key or flag, the value and what would be accepted); for the rows that
//! must succeed, exit 0 and what the output says.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::baseline_text;
use std::path::{Path, PathBuf};

/// The repository (files such as `assets/aircraft/baseline.toml` are named from here).
fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A sweep of the baseline over the tilts `tilts` at V/(Omega R) = 0.2 with `extra` appended.
fn sweep_text(tilts: &str, trim: &str, extra: &str) -> String {
    format!(
        "aircraft = {:?}\n[grid]\ntilt_deg = {{ values = [{tilts}] }}\nspeed_ratio = {{ values = [0.2] }}\n{trim}\n{extra}",
        repo()
            .join("assets/aircraft/baseline.toml")
            .display()
            .to_string()
    )
}

/// One row: a name, the arguments (`{dir}` stands for the scratch directory), the exit code
/// and fragments of standard output and error (together).
struct Row {
    name: &'static str,
    args: Vec<String>,
    code: i32,
    fragments: Vec<String>,
    /// Fragments the output must not hold.
    absent: Vec<&'static str>,
}

fn row(name: &'static str, args: &[&str], code: i32, fragments: &[&str]) -> Row {
    Row {
        name,
        args: args.iter().map(|s| (*s).to_string()).collect(),
        code,
        fragments: fragments.iter().map(|s| (*s).to_string()).collect(),
        absent: Vec::new(),
    }
}

/// Runs `args` in `cwd` and returns (exit code, stdout + stderr).
fn run_in(cwd: &Path, args: &[String]) -> (i32, String) {
    let out = crate::support::tiltsweep()
        .current_dir(cwd)
        .args(args)
        .timeout(std::time::Duration::from_secs(300))
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.code().unwrap_or(-1), text)
}

fn check_rows(cwd: &Path, rows: &[Row]) -> usize {
    let dir = cwd.display().to_string();
    let mut failures = Vec::new();
    for r in rows {
        let args: Vec<String> = r.args.iter().map(|a| a.replace("{dir}", &dir)).collect();
        let (code, text) = run_in(cwd, &args);
        let missing: Vec<String> = r
            .fragments
            .iter()
            .map(|f| f.replace("{dir}", &dir))
            .filter(|f| !text.contains(f.as_str()))
            .collect();
        let present: Vec<&&str> = r.absent.iter().filter(|f| text.contains(**f)).collect();
        if code != r.code || !missing.is_empty() || !present.is_empty() || text.contains("panicked")
        {
            failures.push(format!(
                "{}: `tiltsweep {}`: exit {code} (want {}), missing {missing:?}, present {present:?}\n{text}",
                r.name,
                args.join(" "),
                r.code
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    rows.len()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&path, text).unwrap();
    path
}

/// The input files of the rows, in `dir`.
fn input_files(dir: &Path) {
    let trim = "[trim]\nthrust_over_solidity = 0.08";
    write(dir, "notrim.toml", &sweep_text("0", "", ""));
    write(
        dir,
        "noaircraft.toml",
        "aircraft = \"nope.toml\"\n[grid]\ntilt_deg = { values = [0] }\nspeed_ratio = { values = [0.2] }\n",
    );
    write(
        dir,
        "sub/relative.toml",
        &format!(
            "aircraft = \"../assets/aircraft/baseline.toml\"\n[grid]\ntilt_deg = {{ values = [0] }}\nspeed_ratio = {{ values = [0.2] }}\n{trim}\n"
        ),
    );
    write(dir, "empty.toml", "");
    write(dir, "one_point.toml", &sweep_text("0", trim, ""));
    let base = baseline_text();
    write(
        dir,
        "both_mass_and_frequency.toml",
        &base.replace("mass = 4750.0", "mass = 4750.0\nfrequency_per_rev = 0.425"),
    );
    write(
        dir,
        "unreachable_frequency.toml",
        &base.replace("mass = 4750.0", "frequency_per_rev = 5.0"),
    );
    write(
        dir,
        "truncated.toml",
        &base[..base.find("[pylon]").unwrap()],
    );
    write(
        dir,
        "cut_in_value.toml",
        &base[..base.find("radius_m = 3.8").unwrap() + "radius_m = 3.".len() - 2],
    );
    write(
        dir,
        "c81_aircraft.toml",
        &base.replace(
            "airfoil = { model = \"analytic\", lift_slope_per_rad = 5.7, drag_coefficient = 0.008 }",
            "airfoil = { model = \"c81\", file = \"airfoils/broken.c81\" }",
        ),
    );
    write(
        dir,
        "airfoils/broken.c81",
        "BROKEN                        010101010101\n   0.0 0.5\n  xx\n",
    );
    write(
        dir,
        "broken.c81",
        "BROKEN                        010101010101\n   0.0 0.5\n  xx\n",
    );
    write(
        dir,
        "tiny_inertia.toml",
        &base.replace("flap_inertia_kg_m2 = 142.0", "flap_inertia_kg_m2 = 1e-6"),
    );
    write(
        dir,
        "dense_air.toml",
        &base.replace("density_kg_m3 = 1.2586", "density_kg_m3 = 1e6"),
    );
    write(
        dir,
        "negative_radius.toml",
        &base.replace("radius_m = 3.82", "radius_m = -3.82"),
    );
    write(
        dir,
        "string_radius.toml",
        &base.replace("radius_m = 3.82", "radius_m = \"long\""),
    );
    let beam = std::fs::read_to_string(repo().join("assets/aircraft/baseline_beam.toml")).unwrap();
    write(
        dir,
        "beam20.toml",
        &beam.replace("elements = 5 ", "elements = 20 "),
    );
    write(
        dir,
        "speed5.toml",
        &sweep_text("0", trim, "").replace("values = [0.2]", "values = [5]"),
    );
    write(dir, "tilt150.toml", &sweep_text("150", trim, ""));
    write(
        dir,
        "jobs.toml",
        &sweep_text("0", trim, "[run]\njobs = 100000\n"),
    );
    write(
        dir,
        "jobs0.toml",
        &sweep_text("0", trim, "[run]\njobs = 0\n"),
    );
    write(
        dir,
        "advance.toml",
        &sweep_text("0", trim, "").replace("speed_ratio =", "advance_ratio ="),
    );
    write(
        dir,
        "unknown_key.toml",
        &sweep_text("0", trim, "colour = \"red\"\n"),
    );
    write(
        dir,
        "bad_override.toml",
        &sweep_text("0", trim, "[overrides]\n\"rotor.colour\" = 1\n"),
    );
    write(
        dir,
        "twin_cases.toml",
        &sweep_text(
            "0",
            trim,
            "[[case]]\nname = \"a\"\n[[case]]\nname = \"a\"\n",
        ),
    );
    // Speeds in every unit a sweep accepts.
    let speed =
        |axis: &str| sweep_text("0", trim, "").replace("speed_ratio = { values = [0.2] }", axis);
    write(
        dir,
        "speed_m_s400.toml",
        &speed("speed_m_s = { values = [400] }"),
    );
    write(
        dir,
        "speed_m_s50.toml",
        &speed("speed_m_s = { values = [50] }"),
    );
    write(
        dir,
        "knots700.toml",
        &speed("speed_knots = { values = [700] }"),
    );
    write(
        dir,
        "knots_negative.toml",
        &speed("speed_knots = { values = [-5] }"),
    );
    write(
        dir,
        "knots_slow_rotor.toml",
        &format!(
            "{}[overrides]\n\"rotor.rotor_speed_rad_s\" = 15.0\n",
            speed("speed_knots = { values = [100, 400] }")
        ),
    );
    write(
        dir,
        "two_speed_axes.toml",
        &speed("speed_ratio = { values = [0.2] }\nspeed_knots = { values = [100] }"),
    );
    let level_flight = |v: &str| {
        sweep_text(
            "90",
            &format!("[trim]\nlevel_flight = {{ torque_limit_n_m = 14688.0, {v} }}"),
            "",
        )
        .replace(
            "speed_ratio = { values = [0.2] }",
            "speed_knots = { values = [200] }",
        )
    };
    write(
        dir,
        "level_flight_fast.toml",
        &level_flight("torque_limit_speed_knots = 1000.0"),
    );
    write(
        dir,
        "level_flight_zero.toml",
        &level_flight("torque_limit_speed_m_s = 0.0"),
    );
    write(dir, "afile", "not a directory");
    write(dir, "valid.toml", &sweep_text("0", trim, ""));
    std::fs::create_dir_all(dir.join("outdir")).unwrap();
}

#[test]
fn every_bad_input_gets_its_exit_code_and_message() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    input_files(dir);
    let baseline = repo().join("assets/aircraft/baseline.toml");
    let baseline = baseline.to_str().unwrap();
    let a = ["--aircraft", baseline];
    // A row whose command line ends with `--aircraft <baseline>`.
    let row_with_aircraft = |name, args: &[&str], code, fragments: &[&str]| {
        let mut r = row(name, args, code, fragments);
        r.args.extend(a.iter().map(|s| (*s).to_string()));
        r
    };
    let rows = vec![
        // The table.
        row(
            "jobs above the cap",
            &["run", "valid.toml", "--jobs", "100000"],
            2,
            &["--jobs", "100000", "[1, 256]"],
        ),
        row(
            "run.jobs above the cap (the TUI's threads)",
            &["run", "jobs.toml"],
            2,
            &["jobs.toml", "run.jobs", "100000", "[1, 256]"],
        ),
        row(
            "sweep without [trim]",
            &["run", "notrim.toml", "--out", "o"],
            2,
            &[
                "notrim.toml",
                "trim",
                "missing [trim] table",
                "thrust_over_solidity",
            ],
        ),
        row(
            "sweep without [trim] in check",
            &["check", "notrim.toml"],
            2,
            &["notrim.toml", "missing [trim] table"],
        ),
        row(
            "missing aircraft file",
            &["check", "noaircraft.toml"],
            2,
            &[
                "noaircraft.toml",
                "aircraft",
                "\"nope.toml\"",
                "{dir}/nope.toml",
                "sweep file's directory",
            ],
        ),
        row(
            "check a shipped sweep",
            &[
                "check",
                &format!("{}/sweeps/default.toml", repo().display()),
            ],
            0,
            &["sweep OK", "228 points"],
        ),
        row(
            "empty TOML",
            &["check", "empty.toml"],
            2,
            &["empty.toml", "the file is empty", "aircraft, sweep or fit"],
        ),
        row(
            "truncated TOML",
            &["check", "truncated.toml"],
            2,
            &[
                "truncated.toml",
                "end of file (line",
                "missing field `pylon`",
            ],
        ),
        row(
            "TOML cut in a value",
            &["check", "cut_in_value.toml"],
            2,
            &["cut_in_value.toml", "line 8"],
        ),
        row(
            "bad C81 named by an aircraft",
            &["check", "c81_aircraft.toml"],
            2,
            &["{dir}/airfoils/broken.c81"],
        ),
        row(
            "bad C81 checked directly",
            &["check", "broken.c81"],
            2,
            &["broken.c81"],
        ),
        row(
            "relative aircraft path",
            &["run", "sub/relative.toml", "--out", "o"],
            2,
            &[
                "sub/relative.toml",
                "\"../assets/aircraft/baseline.toml\"",
                "{dir}/sub/../assets/aircraft/baseline.toml",
                "resolved against the sweep file's directory {dir}/sub",
            ],
        ),
        row(
            "I_b = 1e-6 is implausible",
            &["check", "tiny_inertia.toml"],
            0,
            &[
                "warning",
                "tiny_inertia.toml",
                "Lock number",
                "rotor.flap_inertia_kg_m2",
            ],
        ),
        row(
            "density = 1e6 is implausible",
            &["check", "dense_air.toml"],
            0,
            &["warning", "Lock number", "disk loading"],
        ),
        row(
            "sweep speed = 5",
            &["check", "speed5.toml"],
            2,
            &["speed5.toml", "grid.speed_ratio[0]", "5", "[0, 3]"],
        ),
        row(
            "sweep tilt = 150",
            &["check", "tilt150.toml"],
            2,
            &["tilt150.toml", "grid.tilt_deg[0]", "150", "[-10, 100] deg"],
        ),
        row(
            "--out an existing file",
            &["run", "valid.toml", "--out", "afile"],
            2,
            &["--out", "afile", "is an existing file", "results directory"],
        ),
        row(
            "--out an existing file (valid sweep)",
            &["run", "jobs0.toml", "--out", "afile"],
            2,
            &["jobs0.toml", "run.jobs", "[1, 256]"],
        ),
        row(
            "plot on a missing directory",
            &["plot", "nodir"],
            2,
            &["nodir", "not a results directory", "does not exist"],
        ),
        row_with_aircraft(
            "linearize --export a directory",
            &[
                "linearize",
                "--tilt",
                "0",
                "--speed",
                "0.2",
                "--export",
                "outdir/",
            ],
            2,
            &["--export", "outdir/", "names a directory", "DIR/linear"],
        ),
        row_with_aircraft(
            "linearize --export into a missing directory",
            &[
                "linearize",
                "--tilt",
                "0",
                "--speed",
                "0.2",
                "--export",
                "nowhere/linear",
            ],
            2,
            &["--export", "nowhere", "does not exist"],
        ),
        row_with_aircraft(
            "linearize --json",
            &[
                "linearize",
                "--tilt",
                "0",
                "--speed",
                "0.2",
                "--json",
                "--export",
                "lin",
            ],
            2,
            &["--json", "linearize always writes JSON"],
        ),
        row_with_aircraft(
            "convert --wake-bending 1e9",
            &["convert", "--speed", "0.2", "--wake-bending", "1e9"],
            2,
            &["--wake-bending", "1000000000", "[-10, 10]"],
        ),
        row_with_aircraft(
            "convert --thrust-coefficient 0",
            &["convert", "--speed", "0.2", "--thrust-coefficient", "0"],
            2,
            &["--thrust-coefficient", "= 0", "must be > 0"],
        ),
        row(
            "beam wing of 20 elements",
            &["check", "beam20.toml"],
            2,
            &[
                "beam20.toml",
                "wing.elements",
                "20",
                "64",
                "fewer beam elements",
            ],
        ),
        // More bad inputs.
        row_with_aircraft(
            "point --tilt 150",
            &["point", "--tilt", "150", "--speed", "0.2"],
            2,
            &["--tilt", "150", "[-10, 100] deg"],
        ),
        row_with_aircraft(
            "point --tilt NaN",
            &["point", "--tilt", "NaN", "--speed", "0.2"],
            2,
            &["--tilt", "NaN"],
        ),
        row_with_aircraft(
            "point --speed -1",
            &["point", "--tilt", "0", "--speed=-1"],
            2,
            &["--speed", "-1", "[0, 3]"],
        ),
        row_with_aircraft(
            "point --speed 3.5",
            &["point", "--tilt", "0", "--speed", "3.5"],
            2,
            &["--speed", "3.5", "[0, 3]"],
        ),
        row_with_aircraft(
            "point --inflow vortex",
            &[
                "point", "--tilt", "0", "--speed", "0.2", "--inflow", "vortex",
            ],
            2,
            &["--inflow", "vortex", "peters_he"],
        ),
        row(
            "point with a missing aircraft",
            &[
                "point",
                "--aircraft",
                "missing.toml",
                "--tilt",
                "0",
                "--speed",
                "0.2",
            ],
            2,
            &["missing.toml", "cannot read the aircraft file"],
        ),
        row(
            "point without --speed",
            &["point", "--tilt", "0"],
            2,
            &["--speed"],
        ),
        row_with_aircraft(
            "linearize --samples 2",
            &[
                "linearize",
                "--tilt",
                "0",
                "--speed",
                "0.2",
                "--samples",
                "2",
                "--export",
                "lin",
            ],
            2,
            &["--samples", "2", "[3, 720]"],
        ),
        row_with_aircraft(
            "convert --speed 3.5",
            &["convert", "--speed", "3.5"],
            2,
            &["--speed", "3.5", "[0, 3]"],
        ),
        row_with_aircraft(
            "convert --rate 0",
            &["convert", "--speed", "0.2", "--rate", "0"],
            2,
            &["--rate", "0", "(0, 360]"],
        ),
        row_with_aircraft(
            "convert --harmonics 20",
            &["convert", "--speed", "0.2", "--harmonics", "20"],
            2,
            &["--harmonics", "20", "[0, 8]"],
        ),
        row_with_aircraft(
            "convert --shape-functions 0",
            &["convert", "--speed", "0.2", "--shape-functions", "0"],
            2,
            &["--shape-functions", "0", "[1, 8]"],
        ),
        row_with_aircraft(
            "convert --start-deg 200",
            &["convert", "--speed", "0.2", "--start-deg", "200"],
            2,
            &["--start-deg", "200", "[-10, 100] deg"],
        ),
        row_with_aircraft(
            "convert --duration 0",
            &["convert", "--speed", "0.2", "--duration", "0"],
            2,
            &["--duration", "0", "(0, 600] s"],
        ),
        row_with_aircraft(
            "convert --steps-per-rev 5",
            &["convert", "--speed", "0.2", "--steps-per-rev", "5"],
            2,
            &["--steps-per-rev", "5", "[12, 720]"],
        ),
        row(
            "run a missing sweep",
            &["run", "missing_sweep.toml"],
            2,
            &["missing_sweep.toml", "cannot read the sweep file"],
        ),
        row(
            "run --shard 4/4",
            &["run", "valid.toml", "--shard", "4/4"],
            2,
            &["--shard", "4/4"],
        ),
        row(
            "run --jobs 0",
            &["run", "valid.toml", "--jobs", "0"],
            2,
            &["--jobs", "0", "[1, 256]"],
        ),
        row(
            "run.jobs = 0",
            &["check", "jobs0.toml"],
            2,
            &["jobs0.toml", "run.jobs", "0", "[1, 256]"],
        ),
        row(
            "grid.advance_ratio",
            &["check", "advance.toml"],
            2,
            &["advance.toml", "grid.advance_ratio", "speed_ratio"],
        ),
        row(
            "unknown sweep key",
            &["check", "unknown_key.toml"],
            2,
            &["unknown_key.toml", "colour"],
        ),
        row(
            "override of a missing aircraft key",
            &["check", "bad_override.toml"],
            2,
            &["bad_override.toml", "overrides.rotor.colour"],
        ),
        row(
            "two cases of one name",
            &["check", "twin_cases.toml"],
            2,
            &["twin_cases.toml", "case[1].name", "\"a\"", "unique"],
        ),
        row(
            "check a .txt",
            &["check", "notes.txt"],
            2,
            &["FILE", "notes.txt", ".toml", ".c81"],
        ),
        row(
            "check a missing aircraft",
            &["check", "missing.toml"],
            2,
            &["missing.toml", "cannot read"],
        ),
        row(
            "negative radius",
            &["check", "negative_radius.toml"],
            2,
            &["negative_radius.toml", "rotor.radius_m", "-3.82", "> 0"],
        ),
        row(
            "string radius",
            &["check", "string_radius.toml"],
            2,
            &["string_radius.toml", "rotor.radius_m", "line 8"],
        ),
        row(
            "merge without directories",
            &["merge", "--out", "m"],
            2,
            &["DIR", "at least one"],
        ),
        row(
            "merge of a missing directory",
            &["merge", "nodir", "--out", "m"],
            2,
            &["nodir", "not a results directory"],
        ),
        row(
            "plot of a plain directory",
            &["plot", "outdir"],
            2,
            &["outdir", "not a results directory", "tiltsweep run"],
        ),
        row("unknown command", &["frobnicate"], 2, &["frobnicate"]),
        // Speeds in every unit, one set of ranges.
        row(
            "sweep speed_m_s = 400",
            &["check", "speed_m_s400.toml"],
            2,
            &[
                "speed_m_s400.toml",
                "grid.speed_m_s[0] = 400",
                "[0, 340] m/s",
            ],
        ),
        row(
            "sweep speed_m_s = 50",
            &["check", "speed_m_s50.toml"],
            0,
            &["sweep OK", "speed_m_s x1"],
        ),
        row(
            "sweep speed_knots = 700",
            &["check", "knots700.toml"],
            2,
            &["knots700.toml", "grid.speed_knots[0] = 700", "[0, 660] kt"],
        ),
        row(
            "sweep speed_knots = -5",
            &["check", "knots_negative.toml"],
            2,
            &[
                "knots_negative.toml",
                "grid.speed_knots[0] = -5",
                "[0, 660] kt",
            ],
        ),
        row(
            "sweep knots beyond V/(Omega R) = 3 with a slow rotor",
            &["check", "knots_slow_rotor.toml"],
            2,
            &[
                "knots_slow_rotor.toml",
                "grid.speed_knots[1] = 400",
                "V/(Omega R) = 3.59",
                "case \"baseline\"",
                "rotor.rotor_speed_rad_s = 15",
                "[0, 3]",
            ],
        ),
        row(
            "two speed axes",
            &["check", "two_speed_axes.toml"],
            2,
            &["two_speed_axes.toml", "grid", "exactly one speed axis"],
        ),
        row(
            "level flight torque limit at 1000 kt",
            &["check", "level_flight_fast.toml"],
            2,
            &[
                "level_flight_fast.toml",
                "trim.level_flight.torque_limit_speed_knots = 1000",
                "[0, 660] kt",
            ],
        ),
        row(
            "level flight torque limit at 0 m/s",
            &["check", "level_flight_zero.toml"],
            2,
            &[
                "level_flight_zero.toml",
                "trim.level_flight.torque_limit_speed_m_s = 0",
                "> 0",
                "[0, 340] m/s",
            ],
        ),
        row_with_aircraft(
            "modes --tilt 150",
            &["modes", "--tilt", "150"],
            2,
            &["--tilt", "150", "[-10, 100] deg"],
        ),
        row_with_aircraft(
            "point --wake-bending 20",
            &[
                "point",
                "--tilt",
                "0",
                "--speed",
                "0.2",
                "--inflow",
                "peters_he",
                "--wake-bending",
                "20",
            ],
            2,
            &["wake_bending", "20", "[-10, 10]"],
        ),
        row_with_aircraft(
            "point --set of a missing key",
            &[
                "point",
                "--tilt",
                "0",
                "--speed",
                "0.2",
                "--set",
                "rotor.colour=1",
            ],
            2,
            &["--set", "rotor.colour"],
        ),
        row_with_aircraft(
            "modes --rotor wobbly",
            &["modes", "--rotor", "wobbly"],
            2,
            &["--rotor", "wobbly", "spinning, locked"],
        ),
        row(
            "a wing mode with mass and frequency_per_rev",
            &["check", "both_mass_and_frequency.toml"],
            2,
            &[
                "both_mass_and_frequency.toml",
                "wing.modes[0].frequency_per_rev = 0.425",
                "not both",
            ],
        ),
        row(
            "a wing-mode frequency out of reach",
            &["modes", "--aircraft", "unreachable_frequency.toml"],
            2,
            &[
                "unreachable_frequency.toml",
                "wing.modes.q1.frequency_per_rev = 5",
                "reachable range is (0, ",
            ],
        ),
        row(
            "convert --set of a missing key",
            &[
                "convert",
                "--speed",
                "0.2",
                "--aircraft",
                "{dir}/unreachable_frequency.toml",
                "--set",
                "rotor.colour=1",
            ],
            2,
            &["--set", "rotor.colour"],
        ),
        row(
            "run --set of a missing key",
            &[
                "run",
                "one_point.toml",
                "--out",
                "{dir}/never",
                "--set",
                "rotor.colour=1",
            ],
            2,
            &["--set", "rotor.colour", "baseline.toml"],
        ),
        row(
            "tui --set of a bad value (before the terminal)",
            &["tui", "one_point.toml", "--set", "rotor.radius_m=-1"],
            2,
            &["rotor.radius_m", "-1"],
        ),
        row_with_aircraft(
            "modes --set without a value",
            &["modes", "--set", "rotor.radius_m"],
            2,
            &["--set", "rotor.radius_m", "KEY=VALUE"],
        ),
    ];
    let n = check_rows(dir, &rows);
    let bad = rows.iter().filter(|r| r.code != 0).count();
    assert!(bad >= 40, "{bad} bad inputs");
    eprintln!("{n} rows, {bad} bad inputs");
}

/// Shard results of a two-point sweep (one point per shard), a copy of shard 0, and shard 0
/// of another sweep: the merge rows, the plot rows on torn, garbage and empty points files,
/// and a finished study rerun.
#[test]
fn results_directories_are_read_with_counts_and_merged_with_clear_messages() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let trim = "[trim]\nthrust_over_solidity = 0.08";
    // Shards deal whole continuation segments (grid lines here), so the sweep has two lines of
    // two points: each of two shards holds one line.
    let two_lines = "speed_ratio = { values = [0.2, 0.25] }";
    write(
        dir,
        "two.toml",
        &sweep_text("0, 10", trim, "").replace("speed_ratio = { values = [0.2] }", two_lines),
    );
    write(
        dir,
        "other.toml",
        &sweep_text("0, 10", "[trim]\nthrust_over_solidity = 0.07", "")
            .replace("speed_ratio = { values = [0.2] }", two_lines),
    );
    let run = |args: &[&str]| {
        let args: Vec<String> = args.iter().map(|s| (*s).to_string()).collect();
        let (code, text) = run_in(dir, &args);
        assert_eq!(code, 0, "{args:?}: {text}");
        text
    };
    run(&[
        "run", "two.toml", "--shard", "0/2", "--out", "s0", "--jobs", "1",
    ]);
    run(&[
        "run", "two.toml", "--shard", "1/2", "--out", "s1", "--jobs", "1",
    ]);
    run(&[
        "run",
        "other.toml",
        "--shard",
        "0/2",
        "--out",
        "x0",
        "--jobs",
        "1",
    ]);
    let copy = dir.join("s0copy");
    std::fs::create_dir_all(&copy).unwrap();
    for f in ["sweep.json", "points.jsonl"] {
        std::fs::copy(dir.join("s0").join(f), copy.join(f)).unwrap();
    }
    // Plot inputs: the merged result with its points file torn, garbage or empty.
    run(&["merge", "s0", "s1", "--out", "merged"]);
    let points = std::fs::read_to_string(dir.join("merged/points.jsonl")).unwrap();
    let first_line = points.lines().next().unwrap();
    for (name, text) in [
        (
            "torn",
            format!("{first_line}\n{}", &first_line[..first_line.len() / 2]),
        ),
        ("garbage", "this is not json".to_string()),
        ("empty", String::new()),
    ] {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(dir.join("merged/sweep.json"), d.join("sweep.json")).unwrap();
        std::fs::write(d.join("points.jsonl"), text).unwrap();
    }
    let mut rows = vec![
        row(
            "merge of one directory given twice",
            &["merge", "s0", "s0", "--out", "m1"],
            2,
            &["s0 is given twice", "give each shard directory once"],
        ),
        row(
            "merge of a duplicated shard",
            &["merge", "s0", "s0copy", "s1", "--out", "m2"],
            1,
            &[
                "m2",
                "2 points are in more than one directory",
                "s0 and s0copy",
                "merge each shard once",
            ],
        ),
        row(
            "merge of a missing shard",
            &["merge", "s0", "--out", "m3"],
            1,
            &["2 points missing", "--shard 1/2"],
        ),
        row(
            "plot of a torn points file",
            &["plot", "torn"],
            0,
            &["torn/points.jsonl: read 1 of 4 points (1 lines skipped, 3 points missing)"],
        ),
        row(
            "plot of a garbage points file",
            &["plot", "garbage"],
            2,
            &[
                "garbage/points.jsonl",
                "read 0 of 4",
                "no complete point record",
            ],
        ),
        row(
            "plot of an empty points file",
            &["plot", "empty"],
            2,
            &[
                "empty/points.jsonl",
                "read 0 of 4",
                "no complete point record",
            ],
        ),
        row(
            "merge of a torn points file",
            &["merge", "torn", "--out", "m5"],
            1,
            &[
                "torn/points.jsonl: read 1 points (1 lines skipped)",
                "merged 1 of 4 points",
                "(1 lines skipped, 3 points missing, 0 duplicated)",
            ],
        ),
        row(
            "merge of a garbage points file",
            &["merge", "garbage", "--out", "m6"],
            2,
            &[
                "garbage/points.jsonl",
                "no complete point record",
                "read 0 of 4 points (1 lines skipped)",
            ],
        ),
        row(
            "merge of an empty points file",
            &["merge", "empty", "--out", "m7"],
            2,
            &["empty/points.jsonl", "read 0 of 4 points (0 lines skipped)"],
        ),
        row(
            "merge of every shard",
            &["merge", "s0", "s1", "--out", "m8"],
            0,
            &[
                "s0/points.jsonl: read 2 points (0 lines skipped)",
                "s1/points.jsonl: read 2 points (0 lines skipped)",
                "merged 4 of 4 points",
                "(0 lines skipped, 0 points missing, 0 duplicated)",
            ],
        ),
        row(
            "plot of a complete result",
            &["plot", "merged"],
            0,
            &[
                "read 4 of 4 points (0 lines skipped, 0 points missing)",
                "charts in",
            ],
        ),
        row(
            "rerun of a finished shard",
            &["run", "two.toml", "--shard", "0/2", "--out", "s0"],
            0,
            &[
                "already holds all 2 points of this sweep with the same inputs",
                "charts in",
            ],
        ),
        row(
            "another sweep into a finished directory",
            &["run", "other.toml", "--shard", "0/2", "--out", "s0"],
            2,
            &["--out", "s0", "holds results of sweep"],
        ),
    ];
    let mut other = row(
        "merge with another sweep's shard",
        &["merge", "s0", "x0", "--out", "m4"],
        2,
        &[
            "x0 holds results of sweep",
            "merge only the shard directories of one sweep",
        ],
    );
    other.absent.push("use another --out directory");
    rows.push(other);
    check_rows(dir, &rows);
}

#[test]
fn point_json_names_the_inflow_model_as_the_input_does() {
    let tmp = tempfile::tempdir().unwrap();
    let baseline = repo().join("assets/aircraft/baseline.toml");
    let args: Vec<String> = [
        "point",
        "--aircraft",
        baseline.to_str().unwrap(),
        "--tilt",
        "0",
        "--speed",
        "0.2",
        "--inflow",
        "peters_he",
        "--json",
    ]
    .iter()
    .map(|s| (*s).to_string())
    .collect();
    let (code, text) = run_in(tmp.path(), &args);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("\"inflow_model\": \"peters_he\""), "{text}");
}

#[test]
fn the_readme_stands_on_its_own() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    assert!(
        !readme.contains("../shared"),
        "README points outside the repository"
    );
    for doc in std::fs::read_dir(repo().join("docs")).unwrap() {
        let path = doc.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(
                !text.contains("../shared"),
                "{} points outside the repository",
                path.display()
            );
        }
    }
}

/// The flags named in code spans of `text` (`--tilt DEG`, `[--set KEY=VALUE]...`).
fn flags_in_code_spans(text: &str) -> Vec<String> {
    let mut flags = Vec::new();
    for piece in text.split('`').skip(1).step_by(2) {
        for word in piece.split([' ', ',', '[', ']', '|', '(', ')', '=']) {
            let word = word.trim_end_matches('.');
            if let Some(flag) = word.strip_prefix("--")
                && !flag.is_empty()
                && flag.chars().all(|c| c.is_ascii_lowercase() || c == '-')
            {
                flags.push(format!("--{flag}"));
            }
        }
    }
    flags
}

/// The flags a `--help` text lists (`--help` and `--version` aside).
fn flags_in_help(help: &str) -> Vec<String> {
    let mut flags: Vec<String> = help
        .split(|c: char| !(c.is_ascii_lowercase() || c == '-'))
        .filter(|w| w.starts_with("--") && w.len() > 2)
        .filter(|w| *w != "--help" && *w != "--version")
        .map(str::to_string)
        .collect();
    flags.sort();
    flags.dedup();
    flags
}

fn help_of(command: &[&str]) -> String {
    let out = crate::support::tiltsweep()
        .args(command)
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success(), "tiltsweep {command:?} --help");
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// docs/cli.md and `--help` agree: every command has a section (`## \`tiltsweep COMMAND ...`),
/// every flag named in a command's sections (heading included) exists in its `--help`, and
/// every flag of its `--help` is named there.
#[test]
fn every_documented_flag_exists_in_help() {
    let doc = std::fs::read_to_string(repo().join("docs/cli.md")).unwrap();
    let mut documented = std::collections::BTreeMap::<String, Vec<String>>::new();
    for section in doc.split("\n## `tiltsweep ").skip(1) {
        let command = section.split([' ', '`']).next().unwrap().to_string();
        // Up to the next heading of any level.
        let body = section.split("\n#").next().unwrap();
        // The heading's opening backtick was consumed by the split: put it back.
        let flags = flags_in_code_spans(&format!("`{body}"));
        documented.entry(command).or_default().extend(flags);
    }
    // The commands, from `tiltsweep --help`.
    let top = help_of(&[]);
    let commands: Vec<String> = top
        .split("Commands:")
        .nth(1)
        .unwrap()
        .lines()
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect();
    assert!(commands.len() >= 9, "{commands:?}");
    let mut problems = Vec::new();
    let mut checked = 0;
    for command in &commands {
        let Some(flags) = documented.get(command) else {
            problems.push(format!("tiltsweep {command} has no section in docs/cli.md"));
            continue;
        };
        let help = flags_in_help(&help_of(&[command.as_str()]));
        for flag in flags {
            checked += 1;
            if !help.contains(flag) {
                problems.push(format!(
                    "tiltsweep {command}: {flag} is documented but not in --help"
                ));
            }
        }
        for flag in &help {
            if !flags.contains(flag) {
                problems.push(format!(
                    "tiltsweep {command}: {flag} is in --help but not in docs/cli.md"
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{problems:#?}");
    assert!(checked >= 40, "only {checked} documented flags found");
    // The flags added last are covered by name.
    for (command, flag) in [
        ("modes", "--set"),
        ("modes", "--tilt"),
        ("point", "--set"),
        ("point", "--wake-bending"),
        ("linearize", "--set"),
        ("linearize", "--wake-bending"),
        ("convert", "--wake-bending"),
        ("convert", "--set"),
        ("modes", "--rotor"),
        ("run", "--set"),
        ("tui", "--set"),
    ] {
        assert!(
            documented[command].iter().any(|f| f == flag),
            "{command} {flag} is not documented"
        );
    }
}

/// A fit file on the baseline with `vary` and `target` tables (and `extra` before them).
fn fit_text(extra: &str, vary: &str, target: &str) -> String {
    format!(
        "aircraft = {:?}\n{extra}\n[trim]\nthrust_over_solidity = 0.08\n[[vary]]\n{vary}\n[[target]]\n{target}\n",
        repo()
            .join("assets/aircraft/baseline.toml")
            .display()
            .to_string()
    )
}

#[test]
fn fit_files_are_checked_and_bad_ones_named_by_file_key_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let vary = "key = \"wing.modes.q1.mass\"\nmin = 2000.0\nmax = 10000.0\nscale = \"log\"";
    let target = "kind = \"damping_per_s\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = 0.3\nvalue = 0.0\ntolerance = 0.01";
    let crossing = "kind = \"crossing\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = { start = 0.1, stop = 0.5, step = 0.1 }\nvalue = 0.3\ntolerance = 0.01";
    write(d, "fit_ok.toml", &fit_text("", vary, target));
    write(d, "fit_crossing.toml", &fit_text("", vary, crossing));
    write(
        d,
        "fit_unknown.toml",
        &fit_text("[fit]\ncolour = 1", vary, target),
    );
    write(
        d,
        "fit_missing_key.toml",
        &fit_text("", &vary.replace("q1", "q3"), target),
    );
    write(
        d,
        "fit_log_zero.toml",
        &fit_text("", &vary.replace("min = 2000.0", "min = 0.0"), target),
    );
    write(
        d,
        "fit_start_outside.toml",
        &fit_text("", &format!("{vary}\nstart = 50000.0"), target),
    );
    write(
        d,
        "fit_integer.toml",
        &fit_text("", "key = \"rotor.blades\"\nmin = 2.0\nmax = 5.0", target),
    );
    write(
        d,
        "fit_kind.toml",
        &fit_text("", vary, &target.replace("damping_per_s", "flutter")),
    );
    write(
        d,
        "fit_no_line.toml",
        &fit_text("", vary, &target.replace("damping_per_s", "crossing")),
    );
    write(
        d,
        "fit_point_line.toml",
        &fit_text(
            "",
            vary,
            &target.replace("tilt_deg = 90", "tilt_deg = [80, 90]"),
        ),
    );
    write(
        d,
        "fit_tolerance.toml",
        &fit_text(
            "",
            vary,
            &target.replace("tolerance = 0.01", "tolerance = 0.0"),
        ),
    );
    write(
        d,
        "fit_speed.toml",
        &fit_text(
            "",
            vary,
            &target.replace("speed_ratio = 0.3", "speed_ratio = 5.0"),
        ),
    );
    write(
        d,
        "fit_notrim.toml",
        &fit_text("", vary, target).replace("[trim]\nthrust_over_solidity = 0.08\n", ""),
    );
    write(
        d,
        "fit_noaircraft.toml",
        &fit_text("", vary, target).replace("baseline.toml", "nope.toml"),
    );
    write(
        d,
        "fit_bad_bound.toml",
        &fit_text(
            "",
            "key = \"wing.modes.q1.mass\"\nmin = -100.0\nmax = 10000.0",
            target,
        ),
    );
    write(d, "results_file", "not a directory");
    let rows = vec![
        row(
            "check a fit file",
            &["check", "fit_ok.toml"],
            0,
            &["fit OK", "wing.modes.q1.mass in [2000, 10000]"],
        ),
        row(
            "check a crossing fit",
            &["check", "fit_crossing.toml"],
            0,
            &["fit OK"],
        ),
        row(
            "unknown fit key",
            &["check", "fit_unknown.toml"],
            2,
            &["fit_unknown.toml", "colour"],
        ),
        row(
            "vary key not in the aircraft",
            &["fit", "fit_missing_key.toml"],
            2,
            &[
                "fit_missing_key.toml",
                "vary[0].key",
                "wing.modes.q3.mass",
                "neither an index",
            ],
        ),
        row(
            "log scale from zero",
            &["check", "fit_log_zero.toml"],
            2,
            &["fit_log_zero.toml", "vary[0].min", "0", "log scale"],
        ),
        row(
            "start outside the bounds",
            &["check", "fit_start_outside.toml"],
            2,
            &[
                "fit_start_outside.toml",
                "vary[0].start",
                "50000",
                "outside the bounds",
            ],
        ),
        row(
            "integer key varied",
            &["check", "fit_integer.toml"],
            2,
            &["fit_integer.toml", "vary[0].key", "rotor.blades", "integer"],
        ),
        row(
            "unknown target kind",
            &["check", "fit_kind.toml"],
            2,
            &["fit_kind.toml", "target[0].kind", "\"flutter\"", "crossing"],
        ),
        row(
            "crossing without a line",
            &["check", "fit_no_line.toml"],
            2,
            &["fit_no_line.toml", "target[0]", "along one line"],
        ),
        row(
            "point target on a line",
            &["check", "fit_point_line.toml"],
            2,
            &[
                "fit_point_line.toml",
                "target[0].tilt_deg",
                "one flight condition",
            ],
        ),
        row(
            "zero tolerance",
            &["check", "fit_tolerance.toml"],
            2,
            &["fit_tolerance.toml", "target[0].tolerance", "0", "> 0"],
        ),
        row(
            "target speed out of range",
            &["check", "fit_speed.toml"],
            2,
            &["fit_speed.toml", "target[0].speed_ratio", "5"],
        ),
        row(
            "fit without [trim]",
            &["fit", "fit_notrim.toml"],
            2,
            &["fit_notrim.toml", "trim", "missing [trim]"],
        ),
        row(
            "fit of a missing aircraft",
            &["check", "fit_noaircraft.toml"],
            2,
            &[
                "fit_noaircraft.toml",
                "aircraft",
                "nope.toml",
                "cannot read",
            ],
        ),
        row(
            "bound that makes no aircraft",
            &["check", "fit_bad_bound.toml"],
            2,
            &["target[0]", "wing.modes.q1.mass = -100", "mass", "-100"],
        ),
        row(
            "fit --jobs 0",
            &["fit", "fit_ok.toml", "--jobs", "0"],
            2,
            &["--jobs", "0", "[1, 256]"],
        ),
        row(
            "fit --out a file",
            &["fit", "fit_ok.toml", "--out", "results_file"],
            2,
            &["--out", "results_file", "existing file"],
        ),
    ];
    let n = check_rows(d, &rows);
    assert_eq!(n, rows.len());
}

/// The contract rows of issue 24, each before any work where the input is bad: the
/// aircraft's airfoil files validated by `run` as by `check`; a non-finite model from finite
/// values; a cut or empty aircraft; the workstation's `--set`; negative numbers on the command
/// line; `convert --out FILE`.
#[test]
fn bad_inputs_are_refused_before_any_work_naming_file_key_and_value() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    input_files(dir);
    let trim = "[trim]\nthrust_over_solidity = 0.08";
    let base = baseline_text();
    // A sweep whose aircraft names a broken C81 table, and one whose table is cut short.
    let c81_sweep = |aircraft: &str| {
        format!(
            "aircraft = \"{aircraft}\"\n[grid]\ntilt_deg = {{ values = [0] }}\nspeed_ratio = {{ values = [0.2] }}\n{trim}\n"
        )
    };
    write(dir, "c81_sweep.toml", &c81_sweep("c81_aircraft.toml"));
    let table =
        std::fs::read_to_string(repo().join("assets/airfoils/synthetic_thin12.c81")).unwrap();
    let cut: String = table.lines().take(12).collect::<Vec<_>>().join("\n");
    write(dir, "airfoils/cut.c81", &cut);
    write(
        dir,
        "cut_c81_aircraft.toml",
        &base.replace(
            "airfoil = { model = \"analytic\", lift_slope_per_rad = 5.7, drag_coefficient = 0.008 }",
            "airfoil = { model = \"c81\", file = \"airfoils/cut.c81\" }",
        ),
    );
    write(
        dir,
        "cut_c81_sweep.toml",
        &c81_sweep("cut_c81_aircraft.toml"),
    );
    // A radius that overflows the model's normalizations.
    write(
        dir,
        "huge_radius.toml",
        &base.replace("radius_m = 3.82", "radius_m = 1e300"),
    );
    write(
        dir,
        "huge_radius_sweep.toml",
        &c81_sweep("huge_radius.toml"),
    );
    write(
        dir,
        "huge_speed.toml",
        &base.replace("rotor_speed_rad_s = 48.0", "rotor_speed_rad_s = 1e160"),
    );
    // The baseline cut after line 40: rotor, pylon and a wing without modes.
    let cut40: String = base.lines().take(40).collect::<Vec<_>>().join("\n");
    write(dir, "cut40.toml", &cut40);
    let no_atmosphere = {
        let start = base.find("[atmosphere]").unwrap();
        let end = base.find("[inflow]").unwrap();
        format!("{}{}", &base[..start], &base[end..])
    };
    write(dir, "no_atmosphere.toml", &no_atmosphere);
    write(dir, "blank.toml", "\n  \n");
    std::fs::create_dir_all(dir.join("folder.toml")).unwrap();
    let baseline = repo().join("assets/aircraft/baseline.toml");
    let baseline = baseline.to_str().unwrap();
    let rows = vec![
        row(
            "run validates the aircraft's C81 table first",
            &["run", "c81_sweep.toml", "--out", "c81_out"],
            2,
            &["{dir}/airfoils/broken.c81", "line"],
        ),
        row(
            "run validates a C81 table cut short",
            &["run", "cut_c81_sweep.toml", "--out", "cut_c81_out"],
            2,
            &["{dir}/airfoils/cut.c81", "file ends after line 12"],
        ),
        row(
            "check names the cut C81 table the same way",
            &["check", "cut_c81_sweep.toml"],
            2,
            &["{dir}/airfoils/cut.c81", "file ends after line 12"],
        ),
        row(
            "radius 1e300 in check",
            &["check", "huge_radius.toml"],
            2,
            &[
                "huge_radius.toml",
                "rotor.radius_m = 1e300",
                "beyond double precision",
            ],
        ),
        row(
            "radius 1e300 in point",
            &[
                "point",
                "--aircraft",
                "huge_radius.toml",
                "--tilt",
                "0",
                "--speed",
                "0.2",
            ],
            2,
            &["huge_radius.toml", "rotor.radius_m = 1e300"],
        ),
        row(
            "radius 1e300 in run",
            &["run", "huge_radius_sweep.toml", "--out", "huge_out"],
            2,
            &["huge_radius.toml", "rotor.radius_m = 1e300"],
        ),
        row(
            "a rotor speed that overflows",
            &["check", "huge_speed.toml"],
            2,
            &["huge_speed.toml", "rotor.rotor_speed_rad_s = 1e160"],
        ),
        row(
            "an aircraft cut after line 40",
            &["check", "cut40.toml"],
            2,
            &[
                "cut40.toml",
                "end of file (line 40)",
                "missing field `modes`",
            ],
        ),
        row(
            "an aircraft cut after line 40 in point",
            &[
                "point",
                "--aircraft",
                "cut40.toml",
                "--tilt",
                "0",
                "--speed",
                "0.2",
            ],
            2,
            &["cut40.toml", "end of file (line 40)"],
        ),
        row(
            "an aircraft without [atmosphere]",
            &["check", "no_atmosphere.toml"],
            2,
            &[
                "no_atmosphere.toml",
                "[atmosphere] is missing",
                "docs/aircraft.md",
            ],
        ),
        row(
            "check of a blank .toml",
            &["check", "blank.toml"],
            2,
            &["blank.toml", "the file is empty", "aircraft, sweep or fit"],
        ),
        row(
            "check of an unreadable .toml",
            &["check", "folder.toml"],
            2,
            &["folder.toml", "cannot read", "aircraft, sweep or fit"],
        ),
        row(
            "tui --set with a key the aircraft does not have",
            &["tui", "--set", "bad.key=1"],
            2,
            &[
                "--set bad.key",
                "assets/aircraft/paper_fit.toml",
                "no key `bad`",
            ],
        ),
        row(
            "tui --set on a sweep file's aircraft",
            &["tui", "valid.toml", "--set", "rotor.colour=1"],
            2,
            &["--set rotor.colour", baseline, "valid.toml"],
        ),
        row(
            "point --speed -1",
            &["point", "--tilt", "0", "--speed", "-1"],
            2,
            &["--speed = -1", "V/(Omega R) must lie in [0, 3]"],
        ),
        row(
            "point --tilt -20",
            &["point", "--tilt", "-20", "--speed", "0.2"],
            2,
            &["--tilt = -20", "must lie in [-10, 100]"],
        ),
        row(
            "convert --speed -1",
            &["convert", "--speed", "-1"],
            2,
            &["--speed = -1", "V/(Omega R) must lie in [0, 3]"],
        ),
        row(
            "convert --out FILE before simulating",
            &["convert", "--speed", "0.3", "--out", "afile"],
            2,
            &["--out", "afile", "is an existing file"],
        ),
    ];
    let started = std::time::Instant::now();
    check_rows(dir, &rows);
    // Every row above is refused before any trim: none takes long.
    assert!(
        started.elapsed().as_secs_f64() < 60.0 * rows.len() as f64,
        "took {:?}",
        started.elapsed()
    );
}

/// The one rule for results directories across `run --resume`, `plot` and `merge` (a corrupt
/// line that is not the last is bad input naming the file and the line; a torn last line is
/// reported and dropped), output folders that belong to another job, `merge --out` one of its
/// inputs or a file, and a rerun that computes nothing.
#[test]
fn results_directories_follow_one_rule_and_jobs_keep_to_their_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let trim = "[trim]\nthrust_over_solidity = 0.08";
    let two = sweep_text("0", trim, "").replace(
        "speed_ratio = { values = [0.2] }",
        "speed_ratio = { values = [0.2, 0.25] }",
    );
    write(dir, "two.toml", &two);
    write(dir, "afile", "not a directory");
    let (code, text) = run_in(
        dir,
        &["run", "two.toml", "--out", "done", "--jobs", "1"].map(String::from),
    );
    assert_eq!(code, 0, "{text}");
    let points = std::fs::read_to_string(dir.join("done/points.jsonl")).unwrap();
    let lines: Vec<&str> = points.lines().collect();
    assert_eq!(lines.len(), 2, "{points}");
    let results_like = |name: &str, points: &str| {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(dir.join("done/sweep.json"), d.join("sweep.json")).unwrap();
        std::fs::write(d.join("points.jsonl"), points).unwrap();
    };
    results_like(
        "corrupt",
        &format!("{}\nnot json\n{}\n", lines[0], lines[1]),
    );
    results_like("torn", &format!("{}\n{}\n{{\"sweep_ha", lines[0], lines[1]));
    // A fit's output folder.
    std::fs::create_dir_all(dir.join("fit_out")).unwrap();
    std::fs::write(dir.join("fit_out/evaluations.jsonl"), "{}\n").unwrap();
    let vary = "key = \"wing.modes.q1.mass\"\nmin = 2000.0\nmax = 10000.0";
    let target = "kind = \"damping_per_s\"\nmode = \"wing.p\"\ntilt_deg = 90\nspeed_ratio = 0.3\nvalue = 0.0\ntolerance = 0.01";
    write(dir, "fit.toml", &fit_text("", vary, target));
    let corrupt = ["corrupt/points.jsonl", "line 2", "corrupt record"];
    let rows = vec![
        row(
            "run --resume over a corrupt middle line",
            &["run", "two.toml", "--out", "corrupt", "--resume"],
            2,
            &corrupt,
        ),
        row("plot of the same folder", &["plot", "corrupt"], 2, &corrupt),
        row(
            "merge of the same folder",
            &["merge", "corrupt", "--out", "merged_corrupt"],
            2,
            &corrupt,
        ),
        row(
            "run --resume over a torn last line",
            &["run", "two.toml", "--out", "torn", "--resume"],
            0,
            &[
                "torn/points.jsonl: line 3 was torn",
                "nothing to compute (2 points already done)",
            ],
        ),
        row(
            "plot of a whole folder says nothing of torn lines",
            &["plot", "done"],
            0,
            &["read 2 of 2 points (0 lines skipped, 0 points missing)"],
        ),
        row(
            "a rerun that computes nothing",
            &["run", "two.toml", "--out", "done"],
            0,
            &["nothing to compute (2 points already done)"],
        ),
        row(
            "merge --out one of its own inputs",
            &["merge", "done", "--out", "done"],
            2,
            &["--out", "is one of the shard directories being merged"],
        ),
        row(
            "merge --out FILE",
            &["merge", "done", "--out", "afile"],
            2,
            &["--out = ", "afile", "is an existing file"],
        ),
        row(
            "run --out a fit's folder",
            &["run", "two.toml", "--out", "fit_out"],
            2,
            &["--out", "fit_out", "holds the output of `tiltsweep fit`"],
        ),
        row(
            "fit --resume --out a sweep's folder",
            &["fit", "fit.toml", "--out", "done", "--resume"],
            2,
            &["--out", "done", "holds a sweep's results (sweep.json)"],
        ),
    ];
    let mut rows = rows;
    rows[4].absent.push("torn");
    check_rows(dir, &rows);
    // The torn line was dropped by the resume, the corrupt folder left as it was.
    let torn = std::fs::read_to_string(dir.join("torn/points.jsonl")).unwrap();
    assert_eq!(torn.lines().count(), 2);
    let corrupt_text = std::fs::read_to_string(dir.join("corrupt/points.jsonl")).unwrap();
    assert!(corrupt_text.contains("not json"));
    // And `plot` reports a torn line by number.
    results_like("torn_plot", &format!("{}\n{{\"sweep_ha", lines[0]));
    let (code, text) = run_in(dir, &["plot".to_string(), "torn_plot".to_string()]);
    assert_eq!(code, 0, "{text}");
    assert!(
        text.contains("read 1 of 2 points (1 lines skipped, 1 points missing); line 2 was torn"),
        "{text}"
    );
}

/// `tiltsweep point ... | true`: the reader is gone before the table is written; the command
/// ends quietly with exit code 0 (no panic, no "Broken pipe").
#[test]
fn a_closed_standard_output_ends_a_command_quietly() {
    let bin = crate::support::BINARY;
    for args in [
        "point --tilt 0 --speed 0.2",
        "point --tilt 0 --speed 0.2 --json",
    ] {
        let out = std::process::Command::new("bash")
            .current_dir(repo())
            .arg("-c")
            .arg(format!(
                "\"$0\" {args} 2>err.$$ | true; code=${{PIPESTATUS[0]}}; cat err.$$ >&2; rm -f err.$$; exit $code"
            ))
            .arg(bin)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.contains("Broken pipe"),
            "{args}: {stderr}"
        );
    }
}

/// The feathering table of the XV-15 assets is inert while `[dofs] pitch = false`: a sweep
/// case that gives the gimbal another delta-3 than the flexure (the sensitivity study's
/// "delta-3 +15 deg on the gimbal") checks clean; with the feathering on, the same case is
/// refused, naming the key and the value, since the feathering inertia needs the pitch's
/// acceleration.
#[test]
fn an_inert_feathering_table_does_not_constrain_the_couplings() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let aircraft = repo().join("assets/aircraft/xv15_thick_antisymmetric.toml");
    let sweep = |pitch: bool| {
        format!(
            "aircraft = {:?}\n[grid]\ntilt_deg = {{ values = [90] }}\n\
             speed_knots = {{ values = [200] }}\n[[case]]\nname = \"gimbal delta-3 +15\"\n\
             overrides = {{ \"rotor.pitch_flap_coupling\" = 0.2679, \"dofs.pitch\" = {pitch} }}\n\
             [trim]\nthrust_over_solidity = 0.08\n",
            aircraft.display().to_string()
        )
    };
    write(dir, "off.toml", &sweep(false));
    write(dir, "on.toml", &sweep(true));
    let args = |file: &str| vec!["check".to_string(), file.to_string()];
    let (code, text) = run_in(dir, &args("off.toml"));
    assert_eq!(code, 0, "{text}");
    let (code, text) = run_in(dir, &args("on.toml"));
    assert_eq!(code, 2, "{text}");
    for fragment in ["rotor.coning_pitch_flap_coupling", "-0.2679", "0.2679"] {
        assert!(text.contains(fragment), "{fragment}: {text}");
    }
}
