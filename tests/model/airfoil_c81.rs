//! C81 tables: reading hand-written files, writing and reading back, validation messages,
//! bilinear interpolation and its derivatives, wrapping of the angle of attack.

use std::f64::consts::PI;

use tiltsweep::model::airfoil::{
    Airfoil, C81Data, C81Table, Coefficient, CoefficientGrid, SyntheticAirfoil,
};
use tiltsweep::model::input::InputError;
use tiltsweep::model::multidual::Dual;
use tiltsweep::model::scalar::Real;

/// A small table typed by hand in the fixed format (columns 1-30 name, then 6I2; fields of 7).
/// Lift: 2 Mach x 4 alpha; drag: 1 Mach x 3 alpha (with a `D` exponent); moment: 2 Mach x 3
/// alpha with run-together negative fields. One line ends in CR-LF, one has trailing blanks,
/// and a blank line separates the drag and moment tables.
const HAND_TABLE: &str = "\
HAND TABLE FOR TESTS           2 4 1 3 2 3
           0.0    0.5
 -180.0    0.0    0.0
  -10.0   -1.0   -1.2
   10.0    1.0    1.2\r
  180.0    0.0    0.0
           0.3
 -180.0   0.02
    0.0 8.0D-3   \n  180.0   0.02

           0.0    0.8
 -180.0 0.0100 0.0200
    0.0-0.0100-0.0200
  180.0 0.0100 0.0200
# provenance: typed by hand for tests/model/airfoil_c81.rs
";

fn hand_table() -> C81Table {
    C81Table::parse(HAND_TABLE, "hand.c81").expect("hand table reads")
}

fn first_issue(err: &InputError) -> (&str, &str, &str, &str) {
    let i = &err.issues[0];
    (&i.file, &i.key, &i.value, &i.message)
}

#[test]
fn hand_written_table_reads_to_the_typed_numbers() {
    let data = C81Data::parse(HAND_TABLE, "hand.c81").expect("parses");
    assert_eq!(data.name, "HAND TABLE FOR TESTS");
    assert_eq!(data.lift.mach, vec![0.0, 0.5]);
    assert_eq!(data.lift.alpha_deg, vec![-180.0, -10.0, 10.0, 180.0]);
    assert_eq!(
        data.lift.values,
        vec![0.0, 0.0, -1.0, -1.2, 1.0, 1.2, 0.0, 0.0]
    );
    assert_eq!(data.drag.mach, vec![0.3]);
    assert_eq!(data.drag.values, vec![0.02, 8.0e-3, 0.02]);
    assert_eq!(data.moment.mach, vec![0.0, 0.8]);
    assert_eq!(
        data.moment.values,
        vec![0.01, 0.02, -0.01, -0.02, 0.01, 0.02]
    );

    let table = hand_table();
    let at = |alpha_deg: f64, mach: f64| table.coefficients(alpha_deg.to_radians(), mach);
    // Lift at alpha 5 deg, Mach 0.5: 3/4 of the way from -1.2 to 1.2.
    assert!((at(5.0, 0.5).lift - 0.6).abs() < 1e-12);
    // Halfway in both directions: mean of the four corners.
    assert!((at(0.0, 0.25).lift - 0.0).abs() < 1e-12);
    assert!((at(-5.0, 0.25).lift - (-1.1 * 0.75 + 1.1 * 0.25)).abs() < 1e-12);
    // Mach beyond the table is clamped.
    assert!((at(5.0, 0.9).lift - 0.6).abs() < 1e-12);
    assert!((at(5.0, -0.2).lift - 0.5).abs() < 1e-12);
    // Drag with one Mach number: linear in alpha only, -90 deg halfway between -180 and 0.
    assert!((at(-90.0, 0.7).drag - 0.014).abs() < 1e-12);
    // Moment: alpha 90 deg, Mach 0.4 -> halfway in both: mean of -0.01, -0.02, 0.01, 0.02.
    assert!((at(90.0, 0.4).moment - 0.0).abs() < 1e-12);
    assert!((at(0.0, 0.4).moment - (-0.015)).abs() < 1e-12);
}

#[test]
fn continuation_lines_carry_the_tenth_mach_number() {
    // Ten Mach numbers: 9 on the first line, the tenth on a continuation line (7X, 9F7.0).
    let text = "\
WRAPPED                       10 2 1 2 1 2
           0.0    0.1    0.2    0.3    0.4    0.5    0.6    0.7    0.8
           0.9
 -180.0    1.0    2.0    3.0    4.0    5.0    6.0    7.0    8.0    9.0
          10.0
  180.0   11.0   12.0   13.0   14.0   15.0   16.0   17.0   18.0   19.0
          20.0
           0.0
 -180.0   0.01
  180.0   0.01
           0.0
 -180.0    0.0
  180.0    0.0
";
    let data = C81Data::parse(text, "wrapped.c81").expect("parses");
    assert_eq!(data.lift.mach.len(), 10);
    assert!((data.lift.mach[9] - 0.9).abs() < 1e-15);
    assert_eq!(data.lift.at(0, 9), 10.0);
    assert_eq!(data.lift.at(1, 9), 20.0);
    let table = C81Table::new(data, "wrapped.c81").expect("valid");
    // At alpha 0 (halfway) and Mach 0.85 (halfway between columns 9 and 10):
    // rows give 9.5 and 19.5, mean 14.5.
    let c = table.coefficients(0.0, 0.85);
    assert!((c.lift - 14.5).abs() < 1e-12, "{}", c.lift);
}

#[test]
fn blank_separated_rows_read_like_fixed_ones() {
    // The same hand table written blank-separated with wider fields (as some scripts do).
    let text = "\
HAND TABLE FOR TESTS           2 4 1 3 2 3
      0.0      0.5
  -180.0      0.0      0.0
   -10.0     -1.0     -1.2
    10.0      1.0      1.2
   180.0      0.0      0.0
      0.3
  -180.0     0.02
     0.0    0.008
   180.0     0.02
      0.0      0.8
  -180.0   0.0100   0.0200
     0.0  -0.0100  -0.0200
   180.0   0.0100   0.0200
";
    let free = C81Data::parse(text, "free.c81").expect("parses");
    let fixed = C81Data::parse(HAND_TABLE, "hand.c81").expect("parses");
    assert_eq!(free, fixed);
}

fn bilinear(alpha_deg: f64, mach: f64) -> f64 {
    0.3 - 0.02 * alpha_deg + 1.7 * mach + 0.011 * alpha_deg * mach
}

/// Non-uniform grids: fine near zero, coarse elsewhere, as in real tables.
fn grids() -> (Vec<f64>, Vec<f64>) {
    let mach = vec![0.0, 0.3, 0.5, 0.6, 0.75, 0.9];
    let alpha = vec![
        -180.0, -150.0, -90.0, -30.0, -12.0, -6.0, -2.0, -0.5, 0.0, 1.0, 3.0, 8.0, 16.0, 40.0,
        120.0, 175.0, 180.0,
    ];
    (mach, alpha)
}

fn table_of(f: impl Fn(f64, f64) -> f64) -> C81Table {
    let (mach, alpha) = grids();
    let grid = CoefficientGrid::sample(&mach, &alpha, f);
    C81Table::new(
        C81Data {
            name: "BILINEAR".into(),
            lift: grid.clone(),
            drag: grid.clone(),
            moment: grid,
        },
        "<test>",
    )
    .expect("valid")
}

/// A deterministic sequence in [0, 1) (a Weyl sequence), enough to scatter test points.
fn scatter(k: u32, irrational: f64) -> f64 {
    (f64::from(k) * irrational).fract()
}

#[test]
fn bilinear_data_is_reproduced_exactly() {
    let table = table_of(bilinear);
    for k in 0..2000 {
        let alpha_deg = -180.0 + 360.0 * scatter(k, 0.618_033_988_749_895);
        let mach = 0.9 * scatter(k, 0.414_213_562_373_095);
        let c = table.coefficients(alpha_deg.to_radians(), mach);
        let exact = bilinear(alpha_deg, mach);
        // Round-off only: values up to ~5, a few operations.
        assert!(
            (c.lift - exact).abs() < 1e-12,
            "{alpha_deg} {mach}: {} vs {exact}",
            c.lift
        );
        assert_eq!(c.lift, c.drag);
        assert_eq!(c.lift, c.moment);
    }
}

/// Values without structure, so that every patch has its own slopes.
fn rough(alpha_deg: f64, mach: f64) -> f64 {
    (alpha_deg * 0.37 + mach * 11.0).sin() + 0.01 * alpha_deg
}

#[test]
fn dual_derivatives_are_the_slopes_of_the_patch() {
    let table = table_of(rough);
    let lift = |a_deg: f64, m: f64| table.coefficients(a_deg.to_radians(), m).lift;
    let (mach, alpha) = grids();
    for k in 0..500 {
        let i = (scatter(k, 0.754_877_666) * (alpha.len() - 1) as f64) as usize;
        let j = (scatter(k, 0.569_840_290) * (mach.len() - 1) as f64) as usize;
        let s = scatter(k, 0.618_033_988_7);
        let t = scatter(k, 0.414_213_562_3);
        let a_deg = alpha[i] + s * (alpha[i + 1] - alpha[i]);
        let m = mach[j] + t * (mach[j + 1] - mach[j]);
        // Along alpha at fixed Mach the patch is linear: slope from its two edge values, each
        // linear in Mach between the grid values.
        let edge = |row: usize| {
            let g = table.table(Coefficient::Lift).grid();
            g.at(row, j)
                + (m - mach[j]) / (mach[j + 1] - mach[j]) * (g.at(row, j + 1) - g.at(row, j))
        };
        let d_alpha = table
            .coefficients(Dual::var(a_deg.to_radians()), Dual::cst(m))
            .lift
            .derivative();
        let slope_alpha = (edge(i + 1) - edge(i)) / (alpha[i + 1] - alpha[i]).to_radians();
        assert!(
            (d_alpha - slope_alpha).abs() < 1e-9 * (1.0 + slope_alpha.abs()),
            "alpha {a_deg} mach {m}: {d_alpha} vs {slope_alpha}"
        );
        let d_mach = table
            .coefficients(Dual::cst(a_deg.to_radians()), Dual::var(m))
            .lift
            .derivative();
        let slope_mach =
            (lift(a_deg, mach[j + 1]) - lift(a_deg, mach[j])) / (mach[j + 1] - mach[j]);
        assert!(
            (d_mach - slope_mach).abs() < 1e-9 * (1.0 + slope_mach.abs()),
            "alpha {a_deg} mach {m}: {d_mach} vs {slope_mach}"
        );
    }
    // On a grid line the patch above is used: at alpha = 1 deg the slope of [1, 3] deg.
    let m = 0.4;
    let d = table
        .coefficients(Dual::var(1.0_f64.to_radians()), Dual::cst(m))
        .lift
        .derivative();
    let above = (lift(3.0, m) - lift(1.0, m)) / 2.0_f64.to_radians();
    assert!(
        (d - above).abs() < 1e-9 * (1.0 + above.abs()),
        "{d} vs {above}"
    );
    // Beyond the Mach range the value is constant in Mach.
    let d_clamped = table
        .coefficients(Dual::cst(0.1), Dual::var(1.2))
        .lift
        .derivative();
    assert_eq!(d_clamped, 0.0);
}

#[test]
fn angle_of_attack_wraps_at_180_deg() {
    let table = table_of(rough);
    let value = |a: f64| table.coefficients(a, 0.45).lift;
    for k in 0..200 {
        let a = -PI + 2.0 * PI * scatter(k, 0.618_033_988_7);
        for turns in [-3.0, -1.0, 1.0, 2.0] {
            let shifted = a + turns * 2.0 * PI;
            // The shift by whole turns costs round-off of order |shifted| * 1e-16 in alpha.
            assert!(
                (value(shifted) - value(a)).abs() < 1e-11,
                "{a} + {turns} turns"
            );
        }
    }
    // +180 deg is the same point as -180 deg; both rows hold rough(+-180, M), so compare
    // with the -180 row.
    let at_minus = value(-PI);
    assert!((value(PI) - at_minus).abs() < 1e-12);
    // The table is not periodic (rough(180, M) != rough(-180, M)): just below +180 deg the
    // value approaches the +180 row, just above (wrapped) the -180 row. Mach 0.45 lies 3/4 of
    // the way from 0.3 to 0.5.
    let row = |a: f64| 0.25 * rough(a, 0.3) + 0.75 * rough(a, 0.5);
    let eps = 1e-7;
    // |dC/dalpha| < 0.37 * 180 / pi + 0.6 < 22 per rad, so an offset eps moves the value < 22 eps.
    assert!((value(PI - eps) - row(180.0)).abs() < 22.0 * eps);
    assert!((value(PI + eps) - row(-180.0)).abs() < 22.0 * eps);
    assert!(
        (row(180.0) - row(-180.0)).abs() > 0.1,
        "the test needs distinct end rows"
    );
    // The derivative passes through the wrap unchanged.
    let d_wrapped = table
        .coefficients(Dual::var(0.3 + 4.0 * PI), Dual::cst(0.45))
        .lift
        .derivative();
    let d_plain = table
        .coefficients(Dual::var(0.3), Dual::cst(0.45))
        .lift
        .derivative();
    assert!((d_wrapped - d_plain).abs() < 1e-9 * (1.0 + d_plain.abs()));
}

#[test]
fn written_table_reads_back_exactly() {
    let original = SyntheticAirfoil::thin_symmetric_12()
        .table()
        .expect("synthetic table");
    let comments = ["round-trip test"];
    let text = original.to_c81_string(&comments);
    let once = C81Table::parse(&text, "once.c81").expect("reads");
    let text_again = once.to_c81_string(&comments);
    assert_eq!(
        text, text_again,
        "writing what was read gives the same text"
    );
    let twice = C81Table::parse(&text_again, "twice.c81").expect("reads");
    assert_eq!(
        once, twice,
        "reading is exact once values are representable"
    );
    // Against the unrounded original: every field holds 6 significant characters, so values
    // below 10 in magnitude are rounded to 3 decimals at worst (negative numbers).
    for which in Coefficient::ALL {
        let a = original.table(which).grid();
        let b = once.table(which).grid();
        assert_eq!(a.mach, b.mach);
        assert_eq!(a.alpha_deg, b.alpha_deg);
        for (x, y) in a.values.iter().zip(&b.values) {
            assert!(x.abs() < 10.0);
            assert!((x - y).abs() <= 5e-4 + 1e-15, "{which:?}: {x} vs {y}");
        }
    }
    // The 11 Mach numbers need a continuation line per row.
    let second_line = text.lines().nth(1).expect("mach row");
    assert_eq!(second_line.len(), 7 + 9 * 7);
}

#[test]
fn counts_above_99_are_written_and_read_back() {
    let alpha: Vec<f64> = (0..=120).map(|k| -180.0 + 3.0 * f64::from(k)).collect();
    let grid = CoefficientGrid::sample(&[0.0, 0.5], &alpha, |a, m| a / 4.0 + 2.0 * m);
    // Quarters and halves: exact in binary and in the written decimals.
    let data = C81Data {
        name: "LONG".into(),
        lift: grid.clone(),
        drag: grid.clone(),
        moment: grid,
    };
    let text = data.to_c81_string(&[]);
    assert!(
        text.lines()
            .next()
            .expect("header")
            .contains(" 2 121 2 121 2 121")
    );
    let back = C81Data::parse(&text, "long.c81").expect("reads");
    assert_eq!(back, data);
}

/// The hand table with one line replaced.
fn with_line(n: usize, replacement: &str) -> String {
    HAND_TABLE
        .lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == n { replacement } else { l })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn non_increasing_alpha_is_named() {
    // Line 5 is lift row 3 (alpha 10); make it -20, below the row before (-10).
    let text = with_line(5, "  -20.0    1.0    1.2");
    let err = C81Table::parse(&text, "bad_alpha.c81").expect_err("rejected");
    let (file, key, value, message) = first_issue(&err);
    assert_eq!(file, "bad_alpha.c81");
    assert_eq!(key, "lift.row 3.alpha");
    assert_eq!(value, "-20");
    assert!(message.contains("increase strictly"), "{message}");
    assert!(
        err.to_string()
            .starts_with("bad_alpha.c81: lift.row 3.alpha = -20: ")
    );
}

/// The first `n` lines of `text`, each ended by a newline.
fn first_lines(text: &str, n: usize) -> String {
    let mut kept = text.lines().take(n).collect::<Vec<_>>().join("\n");
    kept.push('\n');
    kept
}

#[test]
fn truncated_file_names_the_missing_row() {
    // Keep the header, the lift table and the drag Mach row and first row only.
    let text = first_lines(HAND_TABLE, 8);
    let err = C81Table::parse(&text, "short.c81").expect_err("rejected");
    let (file, key, value, message) = first_issue(&err);
    assert_eq!(file, "short.c81");
    assert_eq!(key, "drag.row 2");
    assert_eq!(value, "<end of file>");
    assert!(message.contains("after line 8"), "{message}");
    // A file cut inside a wrapped row names the row as well.
    let wrapped = SyntheticAirfoil::thin_symmetric_12()
        .table()
        .expect("table")
        .to_c81_string(&[]);
    let cut = first_lines(&wrapped, 6);
    let err = C81Table::parse(&cut, "cut.c81").expect_err("rejected");
    assert_eq!(err.issues[0].key, "lift.row 2");
}

#[test]
fn bad_fields_are_named_with_their_text() {
    let cases: [(usize, &str, &str, &str); 7] = [
        (
            1,
            "HAND TABLE FOR TESTS           2 x 1 3 2 3",
            "header.NL",
            "x",
        ),
        (
            1,
            "HAND TABLE FOR TESTS           2 1 1 3 2 3",
            "header.NL",
            "1",
        ),
        (4, "  -10.0   -1.0   -1,2", "lift.row 2.value 2", "-1,2"),
        (4, "  -10.0   -1.0", "lift.row 2.value 2", "<blank>"),
        (4, "  -10.0   -1.0   -1.2    7.0", "lift.row 2", "7.0"),
        (7, "           1.6", "drag.mach 1", "1.6"),
        (2, "           0.5    0.0", "lift.mach 2", "0"),
    ];
    for (line, replacement, key, value) in cases {
        let err = C81Table::parse(&with_line(line, replacement), "f.c81").expect_err(replacement);
        let issue = &err.issues[0];
        assert_eq!(issue.file, "f.c81");
        assert_eq!(
            (issue.key.as_str(), issue.value.as_str()),
            (key, value),
            "{err}"
        );
    }
    // A bad field on a continuation line is counted across the wrap: the tenth value.
    let wrapped = SyntheticAirfoil::thin_symmetric_12()
        .table()
        .expect("table")
        .to_c81_string(&[]);
    let mut lines: Vec<String> = wrapped.lines().map(String::from).collect();
    lines[6] = lines[6].replacen('.', ",", 1);
    let err = C81Table::parse(&lines.join("\n"), "w.c81").expect_err("comma");
    assert_eq!(err.issues[0].key, "lift.row 2.value 10");
    assert!(
        err.issues[0].message.starts_with("line 7, columns 8-14"),
        "{err}"
    );
    // Alpha not reaching -180 deg.
    let err = C81Table::parse(&with_line(3, " -170.0    0.0    0.0"), "f.c81").expect_err("cover");
    assert_eq!(err.issues[0].key, "lift.alpha");
    assert_eq!(err.issues[0].value, "-170 .. 180");
    // A word is not a number; an overflowing number is read but is not finite.
    let err = C81Table::parse(&with_line(9, "    0.0    nan"), "f.c81").expect_err("nan");
    assert_eq!(err.issues[0].key, "drag.row 2.value 1");
    assert_eq!(err.issues[0].value, "nan");
    let err = C81Table::parse(&with_line(9, "    0.0  1e999"), "f.c81").expect_err("inf");
    assert_eq!(err.issues[0].key, "drag.row 2.value 1");
    assert_eq!(err.issues[0].value, "inf");
    assert!(err.issues[0].message.contains("finite"));
    // Content after the moment table (a count in the header too small).
    let err = C81Table::parse(&format!("{HAND_TABLE}   90.0    0.0    0.0\n"), "f.c81")
        .expect_err("trailer");
    assert_eq!(err.issues[0].key, "trailer");
}

#[test]
fn all_content_problems_are_reported_together() {
    let text = with_line(5, "  -20.0    1.0    1.2");
    let text = text.replace("           0.3\n", "           1.7\n");
    let err = C81Table::parse(&text, "two.c81").expect_err("rejected");
    let keys: Vec<&str> = err.issues.iter().map(|i| i.key.as_str()).collect();
    assert!(keys.contains(&"lift.row 3.alpha"), "{keys:?}");
    assert!(keys.contains(&"drag.mach 1"), "{keys:?}");
}

#[test]
fn missing_file_is_an_input_error() {
    let err = C81Table::read(std::path::Path::new("/nonexistent/dir/x.c81")).expect_err("none");
    assert_eq!(err.issues[0].file, "/nonexistent/dir/x.c81");
}

#[test]
fn analytic_airfoil_values_and_small_angle_slope() {
    let a = 5.7;
    let airfoil = Airfoil::Analytic {
        lift_slope_per_rad: a,
        drag_coefficient: 0.01,
        moment_coefficient: -0.02,
    };
    for k in 0..=72 {
        let alpha = -PI + 2.0 * PI * f64::from(k) / 72.0;
        for mach in [0.0, 0.5, 0.9] {
            let c = airfoil.coefficients(alpha, mach);
            assert!((c.lift - a / 2.0 * (2.0 * alpha).sin()).abs() < 1e-15);
            assert_eq!(c.drag, 0.01);
            assert_eq!(c.moment, -0.02);
        }
    }
    // dC_l/dalpha = a cos 2 alpha: a at 0, and a again at 180 deg (reversed flow), 0 at 45.
    let slope = |alpha: f64| {
        airfoil
            .coefficients(Dual::var(alpha), Dual::cst(0.3))
            .lift
            .derivative()
    };
    assert!((slope(0.0) - a).abs() < 1e-15);
    assert!((slope(PI) - a).abs() < 1e-14);
    assert!(slope(PI / 4.0).abs() < 1e-14);
    let d_mach = airfoil
        .coefficients(Dual::cst(0.1), Dual::var(0.3))
        .lift
        .derivative();
    assert_eq!(d_mach, 0.0);
    // Through `Real` with f64 as well.
    assert_eq!(
        airfoil.coefficients(0.2_f64, 0.0).lift.re(),
        a / 2.0 * 0.4_f64.sin()
    );
}
