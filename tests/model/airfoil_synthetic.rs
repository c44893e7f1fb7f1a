//! The synthetic airfoil and the tables built from it in `assets/airfoils/`.
//!
//! Regenerate the shipped tables with
//! `cargo test --release --test model -- --ignored --exact airfoil_synthetic::regenerate_airfoil_assets`;
//! `shipped_tables_match_the_generator` fails when they drift from the model.

use crate::support::assets_dir;
use std::path::PathBuf;

use tiltsweep::model::airfoil::{
    Airfoil, AirfoilSpec, C81Table, Coefficient, CoefficientGrid, SyntheticAirfoil,
};
use tiltsweep::model::multidual::Dual;
use tiltsweep::model::scalar::Real;

/// Every shipped synthetic table: file name in `assets/airfoils/` and its parameters.
fn shipped() -> Vec<(&'static str, SyntheticAirfoil)> {
    vec![
        (
            "synthetic_thin12.c81",
            SyntheticAirfoil::thin_symmetric_12(),
        ),
        (
            "synthetic_thin12_incompressible.c81",
            SyntheticAirfoil::thin_symmetric_12_incompressible(),
        ),
    ]
}

fn generated_text(model: &SyntheticAirfoil) -> String {
    let provenance = model.provenance();
    let lines: Vec<&str> = provenance.iter().map(String::as_str).collect();
    model.table().expect("valid model").to_c81_string(&lines)
}

#[test]
#[ignore = "writes assets/airfoils/*.c81; run to regenerate them"]
fn regenerate_airfoil_assets() {
    let dir = assets_dir().join("airfoils");
    std::fs::create_dir_all(&dir).expect("assets/airfoils");
    for (file, model) in shipped() {
        std::fs::write(dir.join(file), generated_text(&model)).expect("write table");
    }
}

#[test]
fn shipped_tables_match_the_generator() {
    for (file, model) in shipped() {
        let path = assets_dir().join("airfoils").join(file);
        let text = std::fs::read_to_string(&path).expect("shipped table");
        assert!(
            text == generated_text(&model),
            "{file} differs from the generator: regenerate it (see the top of this file)"
        );
        let table = C81Table::read(&path).expect("valid");
        assert_eq!(table.name(), model.name);
        assert!(
            text.contains("# SYNTHETIC airfoil table"),
            "provenance block"
        );
    }
}

/// The shipped baseline table, read from disk as the rotor would.
fn baseline() -> (SyntheticAirfoil, C81Table) {
    let spec = AirfoilSpec::C81 {
        file: PathBuf::from("airfoils/synthetic_thin12.c81"),
    };
    let Airfoil::Table(table) = spec.load(&assets_dir()).expect("loads") else {
        panic!("a C81 spec loads a table");
    };
    (SyntheticAirfoil::thin_symmetric_12(), (*table).clone())
}

/// Half a unit in the last decimal the writer keeps (6 characters per field): 4 decimals below
/// 1 in magnitude and for positive values below 10, 3 for negative values below 10.
fn rounding(v: f64) -> f64 {
    assert!(v.abs() < 10.0, "bound derived for values below 10 only");
    if v.abs() < 1.0 || v > 0.0 { 5e-5 } else { 5e-4 }
}

fn column(grid: &CoefficientGrid, j: usize) -> Vec<(f64, f64)> {
    grid.alpha_deg
        .iter()
        .enumerate()
        .map(|(i, &a)| (a, grid.at(i, j)))
        .collect()
}

fn value_at(grid: &CoefficientGrid, alpha_deg: f64, j: usize) -> f64 {
    let i = grid
        .alpha_deg
        .iter()
        .position(|&a| a == alpha_deg)
        .expect("alpha in the table");
    grid.at(i, j)
}

#[test]
fn baseline_grid_is_as_documented() {
    let (_, table) = baseline();
    let lift = table.table(Coefficient::Lift).grid();
    assert_eq!(lift.mach, SyntheticAirfoil::table_mach_numbers());
    assert!(lift.mach.len() >= 8 && lift.mach[0] == 0.0 && lift.mach[lift.mach.len() - 1] == 0.9);
    assert_eq!(lift.alpha_deg, SyntheticAirfoil::table_alpha_deg());
    assert_eq!(lift.alpha_deg.len(), 87);
    assert_eq!((lift.alpha_deg[0], lift.alpha_deg[86]), (-180.0, 180.0));
    // 1 deg steps over +-20 deg.
    for a in -20..=20 {
        assert!(lift.alpha_deg.contains(&f64::from(a)));
    }
}

#[test]
fn small_angle_slope_is_prandtl_glauert() {
    let (model, table) = baseline();
    let lift = table.table(Coefficient::Lift).grid();
    // Secant over +-4 deg, inside attached flow at every Mach (stall is at 5 deg or more).
    // The attached lift is linear, so the only error is the rounding of the two values.
    let h_deg = 4.0_f64;
    for (j, &mach) in lift.mach.iter().enumerate() {
        let (upper, lower) = (value_at(lift, h_deg, j), value_at(lift, -h_deg, j));
        let secant = (upper - lower) / (2.0 * h_deg).to_radians();
        let tolerance = (rounding(upper) + rounding(lower)) / (2.0 * h_deg).to_radians();
        let m = mach.min(model.compressibility_mach_limit);
        let expected = model.lift_slope_per_rad / (1.0 - m * m).sqrt();
        assert!(
            (secant - expected).abs() < tolerance,
            "M = {mach}: slope {secant} vs {expected} (tolerance {tolerance})"
        );
    }
    // The interpolated table gives the same slope through Dual inside the linear range.
    let at_mach = 0.5;
    let d = table
        .coefficients(Dual::var(2.5_f64.to_radians()), Dual::cst(at_mach))
        .lift
        .derivative();
    let expected = model.lift_slope_per_rad / (1.0_f64 - at_mach * at_mach).sqrt();
    // One-degree patch [2, 3] deg: rounding of two values below 1 over 1 deg.
    assert!((d - expected).abs() < 2.0 * 5e-5 / 1.0_f64.to_radians());
}

#[test]
fn lift_peaks_at_the_stall_angle_and_drops_after_it() {
    let (model, table) = baseline();
    let lift = table.table(Coefficient::Lift).grid();
    let step_deg = 1.0;
    for (j, &mach) in lift.mach.iter().enumerate() {
        let stall = model.stall_alpha_deg_at(mach);
        let (alpha_max, cl_max) = column(lift, j)
            .into_iter()
            .filter(|&(a, _)| (0.0..=20.0).contains(&a))
            .fold((0.0, f64::NEG_INFINITY), |best, p| {
                if p.1 > best.1 { p } else { best }
            });
        assert!(
            (alpha_max - stall).abs() <= step_deg,
            "M = {mach}: maximum C_l at {alpha_max} deg, stall at {stall} deg"
        );
        // Linear lift up to within a grid step of stall.
        let slope = model.lift_slope_at(mach);
        assert!(cl_max >= slope * (stall - step_deg).to_radians() - rounding(cl_max));
        // After the transition the lift has fallen by at least a fifth.
        let past = (stall + model.stall_transition_deg + step_deg).ceil();
        assert!(
            value_at(lift, past, j) < 0.8 * cl_max,
            "M = {mach}: C_l({past}) = {} vs max {cl_max}",
            value_at(lift, past, j)
        );
    }
}

#[test]
fn reversed_flow_behaves_as_a_flat_plate() {
    let (model, table) = baseline();
    let lift = table.table(Coefficient::Lift).grid();
    let drag = table.table(Coefficient::Drag).grid();
    let moment = table.table(Coefficient::Moment).grid();
    let amplitude = model.flat_plate_lift_amplitude;
    for j in 0..lift.mach.len() {
        // Secant slope across 180 deg from the rows at 175 and -175 deg: 2A sin(2h)/(2h),
        // whose truncation error against 2A is at most 2A (2h)^2 / 6, plus rounding.
        let h = 5.0_f64.to_radians();
        let (after, before) = (value_at(lift, -175.0, j), value_at(lift, 175.0, j));
        let secant = (after - before) / (2.0 * h);
        let bound = 2.0 * amplitude * (2.0 * h).powi(2) / 6.0
            + (rounding(after) + rounding(before)) / (2.0 * h);
        assert!(
            (secant - 2.0 * amplitude).abs() < bound,
            "slope at 180 deg {secant} vs flat plate {}",
            2.0 * amplitude
        );
        // Same sign as the forward-flow slope, a fraction of its magnitude.
        let forward = (value_at(lift, 1.0, j) - value_at(lift, -1.0, j)) / 2.0_f64.to_radians();
        assert!(secant > 0.0 && secant < 0.5 * forward);
        // C_l(180 + delta) equals C_l of the plate at delta: A sin 2 delta, for every row
        // beyond stall on either side of 180 deg.
        for (a, cl) in column(lift, j) {
            if a.abs() >= 30.0 {
                let delta = (a - 180.0_f64.copysign(a)).to_radians();
                assert!(
                    (cl - amplitude * (2.0 * delta).sin()).abs() <= rounding(cl) + 1e-12,
                    "alpha {a}: {cl}"
                );
            }
        }
        // The load acts near the three-quarter chord: C_m / C_N = -(x_cp/c - 1/4) with
        // x_cp/c = 0.5 - 0.25 cos alpha, i.e. -0.499 at 175 deg, -1/2 at 180 deg.
        let alpha: f64 = 175.0_f64.to_radians();
        let normal =
            value_at(lift, 175.0, j) * alpha.cos() + value_at(drag, 175.0, j) * alpha.sin();
        let ratio = value_at(moment, 175.0, j) / normal;
        let expected = -0.25 * (1.0 - alpha.cos());
        // Rounding: 5e-5 on C_m and on C_N ~ 0.19: 5e-5 / 0.19 + 0.5 * 5e-5 / 0.19 < 4e-4.
        assert!(
            (ratio - expected).abs() < 4e-4,
            "C_m/C_N at 175 deg = {ratio}"
        );
        // The ends of the table are the same point.
        assert_eq!(value_at(lift, -180.0, j), value_at(lift, 180.0, j));
        assert_eq!(value_at(drag, -180.0, j), value_at(drag, 180.0, j));
        assert_eq!(value_at(moment, -180.0, j), value_at(moment, 180.0, j));
    }
}

#[test]
fn symmetric_section_and_flat_plate_at_90_deg() {
    let (model, table) = baseline();
    let lift = table.table(Coefficient::Lift).grid();
    let drag = table.table(Coefficient::Drag).grid();
    for j in 0..lift.mach.len() {
        for (a, cl) in column(lift, j) {
            if a.abs() < 180.0 {
                let mirrored = value_at(lift, -a, j);
                assert!(
                    (cl + mirrored).abs() <= rounding(cl) + rounding(mirrored),
                    "C_l odd at {a}"
                );
                assert!(
                    (value_at(drag, a, j) - value_at(drag, -a, j)).abs() <= 2.0 * 5e-5,
                    "C_d even at {a}"
                );
            }
        }
        assert!(value_at(lift, 90.0, j).abs() <= 5e-5);
        let base = f64::midpoint(model.drag_coefficient, model.reversed_drag_coefficient);
        let expected = base + model.flat_plate_normal_drag + model.wave_drag(lift.mach[j], 0.0);
        assert!((value_at(drag, 90.0, j) - expected).abs() <= rounding(expected));
    }
}

#[test]
fn drag_diverges_at_the_korn_mach_number() {
    let (model, table) = baseline();
    let drag = table.table(Coefficient::Drag).grid();
    let mach = &drag.mach;
    let m_dd = model.drag_divergence_mach(0.0);
    assert!((m_dd - 0.75).abs() < 1e-12, "kappa_A - t/c = 0.87 - 0.12");
    let cd0: Vec<f64> = (0..mach.len()).map(|j| value_at(drag, 0.0, j)).collect();
    // Below the critical Mach number the zero-lift drag is c_d0.
    let critical = m_dd - (0.1_f64 / 80.0).cbrt();
    for (j, &m) in mach.iter().enumerate() {
        if m <= critical {
            assert!((cd0[j] - model.drag_coefficient).abs() <= 5e-5, "M = {m}");
        } else {
            assert!(cd0[j] > cd0[j - 1], "drag rises at M = {m}");
        }
    }
    // Drag divergence is where dC_d/dM = 0.1; the drag rise is convex, so the secant below
    // M_dd is smaller and the one above larger (values kept to 4 decimals: 1e-4 / 0.05).
    let j = mach
        .iter()
        .position(|&m| m == 0.75)
        .expect("column at 0.75");
    let below = (cd0[j] - cd0[j - 1]) / (mach[j] - mach[j - 1]);
    let above = (cd0[j + 1] - cd0[j]) / (mach[j + 1] - mach[j]);
    assert!(below < 0.1 - 2e-3 && above > 0.1 + 2e-3, "{below} {above}");
}

#[test]
fn synthetic_parameters_are_validated() {
    let mut model = SyntheticAirfoil::thin_symmetric_12();
    model.lift_slope_per_rad = -1.0;
    model.stall_transition_deg = 0.0;
    let err = model.table().expect_err("invalid");
    let keys: Vec<&str> = err.issues.iter().map(|i| i.key.as_str()).collect();
    assert_eq!(keys, ["lift_slope_per_rad", "stall_transition_deg"]);
}

#[test]
fn c81_spec_with_a_missing_file_names_it() {
    let spec = AirfoilSpec::C81 {
        file: PathBuf::from("airfoils/no_such_table.c81"),
    };
    let err = spec.load(&assets_dir()).expect_err("missing");
    assert!(err.issues[0].file.ends_with("airfoils/no_such_table.c81"));
}
