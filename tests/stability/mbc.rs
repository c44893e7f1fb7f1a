//! Multi-blade coordinates: round trips, rates against finite differences, the period rule, and
//! Coleman ground resonance (MBC transform of the rotating system against the closed-form
//! fixed-frame equations; Floquet of the rotating system against the constant MBC eigenvalues;
//! the undamped instability boundary against the discriminant of the frequency quartic).
#![allow(clippy::unwrap_used)]

use faer::{Mat, c64};
use proptest::prelude::*;
use tiltsweep::stability::test_systems::GroundResonance;
use tiltsweep::stability::{
    FloquetOptions, FloquetWorkspace, Integrator, MbcGroup, MbcLayout, MbcScratch,
    MonodromyOptions, MonodromyWorkspace, MultiBlade, PeriodicSystem, StepControl, analyze,
    coordinate_names, mbc_period,
};

#[test]
fn names_and_periods() {
    assert_eq!(coordinate_names(2), ["0", "d"]);
    assert_eq!(coordinate_names(3), ["0", "1c", "1s"]);
    assert_eq!(coordinate_names(4), ["0", "1c", "1s", "d"]);
    assert_eq!(coordinate_names(5), ["0", "1c", "1s", "2c", "2s"]);
    let tau = std::f64::consts::TAU;
    assert!((mbc_period(3) - tau / 3.0).abs() < 1e-15);
    assert!((mbc_period(4) - tau / 2.0).abs() < 1e-15);
    assert!((mbc_period(5) - tau / 5.0).abs() < 1e-15);
    assert!(MultiBlade::new(1).is_err());
}

proptest! {
    /// Positions, rates and accelerations survive rotating -> fixed -> rotating to round-off.
    #[test]
    fn round_trip(n in 2_usize..9, psi in -10.0_f64..10.0, rate in 0.1_f64..50.0,
                  seed in prop::collection::vec(-1.0_f64..1.0, 27)) {
        let mbc = MultiBlade::new(n).unwrap();
        let pos = &seed[0..n];
        let vel = &seed[9..9 + n];
        let acc = &seed[18..18 + n];
        let (mut b, mut bd, mut bdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        mbc.to_fixed(psi, pos, &mut b).unwrap();
        mbc.to_fixed_rates(psi, rate, pos, vel, &mut bd).unwrap();
        mbc.to_fixed_accelerations(psi, rate, pos, vel, acc, &mut bdd).unwrap();
        let (mut p2, mut v2, mut a2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        mbc.to_rotating(psi, &b, &mut p2).unwrap();
        mbc.to_rotating_rates(psi, rate, &b, &bd, &mut v2).unwrap();
        mbc.to_rotating_accelerations(psi, rate, &b, &bd, &bdd, &mut a2).unwrap();
        let scale = 1.0 + rate * rate;
        for i in 0..n {
            prop_assert!((p2[i] - pos[i]).abs() < 1e-14 * n as f64);
            prop_assert!((v2[i] - vel[i]).abs() < 1e-14 * n as f64 * scale);
            prop_assert!((a2[i] - acc[i]).abs() < 1e-14 * n as f64 * scale * scale);
        }
    }
}

/// Rotating rates and accelerations from fixed-frame motion b(t) = b0 + b1 t + b2 t^2, against
/// central differences of beta_i(t) = T(Omega t) b(t) (error O(h^2) ~ 1e-8 at h = 1e-4, round-off
/// eps/h^2 ~ 1e-8 for the second difference).
#[test]
fn rates_match_finite_differences() {
    for n in [2, 3, 4, 5, 6] {
        let mbc = MultiBlade::new(n).unwrap();
        let omega = 1.7;
        let b_of = |t: f64| -> Vec<f64> {
            (0..n)
                .map(|k| {
                    0.3 + 0.1 * k as f64 + (0.2 - 0.05 * k as f64) * t + 0.07 * k as f64 * t * t
                })
                .collect()
        };
        let db_of = |t: f64| -> Vec<f64> {
            (0..n)
                .map(|k| (0.2 - 0.05 * k as f64) + 0.14 * k as f64 * t)
                .collect()
        };
        let ddb: Vec<f64> = (0..n).map(|k| 0.14 * k as f64).collect();
        let beta = |t: f64| {
            let mut r = vec![0.0; n];
            mbc.to_rotating(omega * t, &b_of(t), &mut r).unwrap();
            r
        };
        let t = 0.9;
        let h = 1e-4;
        let (bm, b0, bp) = (beta(t - h), beta(t), beta(t + h));
        let mut rate = vec![0.0; n];
        let mut acc = vec![0.0; n];
        mbc.to_rotating_rates(omega * t, omega, &b_of(t), &db_of(t), &mut rate)
            .unwrap();
        mbc.to_rotating_accelerations(omega * t, omega, &b_of(t), &db_of(t), &ddb, &mut acc)
            .unwrap();
        for i in 0..n {
            let fd1 = (bp[i] - bm[i]) / (2.0 * h);
            let fd2 = (bp[i] - 2.0 * b0[i] + bm[i]) / (h * h);
            assert!((fd1 - rate[i]).abs() < 1e-7, "N = {n}, rate {i}");
            assert!((fd2 - acc[i]).abs() < 1e-5, "N = {n}, acc {i}");
        }
    }
}

fn ground_resonance(n_blades: usize, rotor_speed: f64, damped: bool) -> GroundResonance {
    GroundResonance {
        n_blades,
        hub_mass_kg: 1000.0 + n_blades as f64 * 50.0,
        hub_stiffness_n_m: 1.15e5,
        hub_damping_n_s_m: if damped { 2000.0 } else { 0.0 },
        blade_first_moment_kg_m: 125.0,
        blade_inertia_kg_m2: 416.7,
        hinge_offset_m: 0.25,
        lag_stiffness_n_m_rad: 0.0,
        lag_damping_n_m_s_rad: if damped { 300.0 } else { 0.0 },
        rotor_speed_rad_s: rotor_speed,
    }
}

fn blade_layout(n_blades: usize) -> MbcLayout {
    MbcLayout::new(
        n_blades,
        n_blades + 2,
        vec![MbcGroup {
            positions: (2..n_blades + 2).collect(),
            rates: None,
        }],
    )
    .unwrap()
}

/// The general second-order MBC transform of the rotating M, C, K equals the closed-form
/// fixed-frame equations, at every azimuth (constant coefficients for N >= 3), to round-off.
#[test]
fn mbc_transform_reproduces_coleman_equations() {
    for n_blades in [3, 4, 5, 6] {
        let rotor = ground_resonance(n_blades, 14.0, true);
        let [m_ref, c_ref, k_ref] = rotor.fixed_frame_matrices().unwrap();
        let dim = n_blades + 2;
        let layout = blade_layout(n_blades);
        let mut scratch = MbcScratch::new(dim, n_blades);
        let (mut m, mut c, mut k) = (
            Mat::zeros(dim, dim),
            Mat::zeros(dim, dim),
            Mat::zeros(dim, dim),
        );
        let (mut mf, mut cf, mut kf) = (
            Mat::zeros(dim, dim),
            Mat::zeros(dim, dim),
            Mat::zeros(dim, dim),
        );
        for psi in [0.0, 0.4, 2.2, 5.0] {
            rotor.rotating_matrices(psi, m.as_mut(), c.as_mut(), k.as_mut());
            layout
                .transform_second_order(
                    psi,
                    rotor.rotor_speed_rad_s,
                    [m.as_ref(), c.as_ref(), k.as_ref()],
                    [mf.as_mut(), cf.as_mut(), kf.as_mut()],
                    &mut scratch,
                )
                .unwrap();
            for (got, want, scale) in [(&mf, &m_ref, 1e3), (&cf, &c_ref, 1e4), (&kf, &k_ref, 1e5)] {
                let err = (got - want).norm_max();
                assert!(err < 1e-12 * scale, "N = {n_blades}, psi = {psi}: {err:e}");
            }
        }
        // The first-order transform of the rotating A gives the fixed first-order A.
        let a_fixed_ref = rotor.fixed_frame_state_matrix().unwrap();
        let layout1 = MbcLayout::new(
            n_blades,
            2 * dim,
            vec![MbcGroup {
                positions: (2..dim).collect(),
                rates: Some((dim + 2..2 * dim).collect()),
            }],
        )
        .unwrap();
        let mut scratch1 = MbcScratch::new(2 * dim, n_blades);
        let rotating = rotor.rotating_system();
        let mut a_rot = Mat::zeros(2 * dim, 2 * dim);
        let mut a_fixed = Mat::zeros(2 * dim, 2 * dim);
        for t in [0.0, 0.1, 0.33] {
            rotating.state_matrix(t, a_rot.as_mut());
            layout1
                .transform_first_order(
                    t * rotor.rotor_speed_rad_s,
                    rotor.rotor_speed_rad_s,
                    a_rot.as_ref(),
                    a_fixed.as_mut(),
                    &mut scratch1,
                )
                .unwrap();
            let err = (&a_fixed - &a_fixed_ref).norm_max() / a_fixed_ref.norm_max();
            assert!(err < 1e-13, "N = {n_blades}, t = {t}: {err:e}");
        }
    }
}

/// Period rule: identical blades with 2 pi-periodic coefficients (here the ground-resonance
/// blade with an azimuth-dependent lag stiffness k(psi_i) = K*(1 + 0.3 cos psi_i + 0.2 sin 2 psi_i))
/// give MBC coefficients of period 2 pi / N (odd N) and 4 pi / N (even N); for even N, advancing
/// psi by 2 pi / N flips the sign of the d row and column.
#[test]
fn period_rule_and_reactionless_sign_flip() {
    for n_blades in [2, 3, 4, 5, 6] {
        let rotor = ground_resonance(n_blades, 14.0, true);
        let dim = n_blades + 2;
        let layout = blade_layout(n_blades);
        let mut scratch = MbcScratch::new(dim, n_blades);
        let fixed_k = |psi: f64, scratch: &mut MbcScratch| {
            let (mut m, mut c, mut k) = (
                Mat::zeros(dim, dim),
                Mat::zeros(dim, dim),
                Mat::zeros(dim, dim),
            );
            rotor.rotating_matrices(psi, m.as_mut(), c.as_mut(), k.as_mut());
            for i in 0..n_blades {
                let psi_i = psi + std::f64::consts::TAU * i as f64 / n_blades as f64;
                k[(2 + i, 2 + i)] *= 1.0 + 0.3 * psi_i.cos() + 0.2 * (2.0 * psi_i).sin();
            }
            let (mut mf, mut cf, mut kf) = (
                Mat::zeros(dim, dim),
                Mat::zeros(dim, dim),
                Mat::zeros(dim, dim),
            );
            layout
                .transform_second_order(
                    psi,
                    1.0,
                    [m.as_ref(), c.as_ref(), k.as_ref()],
                    [mf.as_mut(), cf.as_mut(), kf.as_mut()],
                    scratch,
                )
                .unwrap();
            kf
        };
        let psi = 0.37;
        let step = std::f64::consts::TAU / n_blades as f64;
        let k0 = fixed_k(psi, &mut scratch);
        let k1 = fixed_k(psi + step, &mut scratch);
        let k_period = fixed_k(psi + mbc_period(n_blades), &mut scratch);
        let scale = k0.norm_max();
        assert!(
            (&k_period - &k0).norm_max() < 1e-12 * scale,
            "N = {n_blades}: not periodic"
        );
        if n_blades % 2 == 1 {
            assert!((&k1 - &k0).norm_max() < 1e-12 * scale, "odd N = {n_blades}");
        } else {
            // Not periodic over 2 pi / N ...
            assert!((&k1 - &k0).norm_max() > 1e-6 * scale, "even N = {n_blades}");
            // ... but equal after flipping the sign of zeta_d (the last coordinate).
            let d = dim - 1;
            let flipped = Mat::from_fn(dim, dim, |i, j| {
                let s = if (i == d) == (j == d) { 1.0 } else { -1.0 };
                s * k0[(i, j)]
            });
            assert!(
                (&k1 - &flipped).norm_max() < 1e-12 * scale,
                "even N = {n_blades}: d flip"
            );
        }
        // The d coordinate itself changes sign when the blades advance by one spacing.
        if n_blades % 2 == 0 {
            let mbc = MultiBlade::new(n_blades).unwrap();
            let blade_values: Vec<f64> = (0..n_blades).map(|i| 0.1 + 0.05 * i as f64).collect();
            let mut b0 = vec![0.0; n_blades];
            mbc.to_fixed(psi, &blade_values, &mut b0).unwrap();
            // Same physical pattern in space, one blade further on: blade i now holds what
            // blade i - 1 held.
            let shifted: Vec<f64> = (0..n_blades)
                .map(|i| blade_values[(i + n_blades - 1) % n_blades])
                .collect();
            let mut b1 = vec![0.0; n_blades];
            mbc.to_fixed(psi + step, &shifted, &mut b1).unwrap();
            assert!((b1[n_blades - 1] + b0[n_blades - 1]).abs() < 1e-15);
            assert!((b1[0] - b0[0]).abs() < 1e-15);
        }
    }
}

fn max_growth(a: &Mat<f64>) -> f64 {
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|z: &c64| z.re)
        .fold(f64::MIN, f64::max)
}

/// Floquet of the rotating-frame (periodic) ground-resonance system equals the eigenvalues of
/// the constant MBC system: damping exactly, frequency modulo Omega (multipliers equal).
#[test]
fn rotating_floquet_equals_constant_mbc() {
    for (n_blades, speed) in [(3, 10.0), (3, 13.8), (4, 16.0)] {
        let rotor = ground_resonance(n_blades, speed, true);
        let a_fixed = rotor.fixed_frame_state_matrix().unwrap();
        let rotating = rotor.rotating_system();
        let mut mono = MonodromyWorkspace::new(rotating.dim());
        let mut ws = FloquetWorkspace::new(rotating.dim());
        let opts = MonodromyOptions {
            integrator: Integrator::Magnus6,
            steps: StepControl::Fixed(256),
            record_trajectory: false,
            ..MonodromyOptions::default()
        };
        let result = analyze(
            &rotating,
            &opts,
            &FloquetOptions::seconds(speed),
            &mut mono,
            &mut ws,
        )
        .unwrap();
        let mut floquet_damping: Vec<f64> = result.modes.iter().map(|m| m.damping_per_s).collect();
        // Each complex pair of the fixed system is one mode; real eigenvalues one each.
        let eig = a_fixed.eigenvalues().unwrap();
        let mut fixed_damping: Vec<f64> =
            eig.iter().filter(|z| z.im >= 0.0).map(|z| -z.re).collect();
        floquet_damping.sort_by(f64::total_cmp);
        fixed_damping.sort_by(f64::total_cmp);
        assert_eq!(
            floquet_damping.len(),
            fixed_damping.len(),
            "N = {n_blades}, Omega = {speed}"
        );
        for (f, c) in floquet_damping.iter().zip(&fixed_damping) {
            assert!(
                (f - c).abs() < 1e-7,
                "N = {n_blades}, Omega = {speed}: {f} vs {c}"
            );
        }
    }
}

/// Discriminant of a x^4 + b x^3 + c x^2 + d x + e.
fn quartic_discriminant(p: [f64; 5]) -> f64 {
    let [a, b, c, d, e] = p;
    256.0 * a.powi(3) * e.powi(3) - 192.0 * a * a * b * d * e * e - 128.0 * a * a * c * c * e * e
        + 144.0 * a * a * c * d * d * e
        - 27.0 * a * a * d.powi(4)
        + 144.0 * a * b * b * c * e * e
        - 6.0 * a * b * b * d * d * e
        - 80.0 * a * b * c * c * d * e
        + 18.0 * a * b * c * d.powi(3)
        + 16.0 * a * c.powi(4) * e
        - 4.0 * a * c.powi(3) * d * d
        - 27.0 * b.powi(4) * e * e
        + 18.0 * b.powi(3) * c * d * e
        - 4.0 * b.powi(3) * d.powi(3)
        - 4.0 * b * b * c.powi(3) * e
        + b * b * c * c * d * d
}

/// Coefficients of f(w) = (K_h - M w^2)(K* - I (w - Omega)^2) - (N S^2 / 2) w^4, whose real roots
/// are the undamped frequencies; complex roots mean instability.
fn frequency_quartic(r: &GroundResonance) -> [f64; 5] {
    let (m, kh, i) = (r.hub_mass_kg, r.hub_stiffness_n_m, r.blade_inertia_kg_m2);
    let (s, w) = (r.blade_first_moment_kg_m, r.rotor_speed_rad_s);
    let ks = r.lag_stiffness_total();
    // (K* - I (w - W)^2) = -I w^2 + 2 I W w + (K* - I W^2)
    let q = [-i, 2.0 * i * w, ks - i * w * w];
    let p = [-m, 0.0, kh];
    let mut out = [0.0; 5];
    for (a, pa) in p.iter().enumerate() {
        for (b, qb) in q.iter().enumerate() {
            out[a + b] += pa * qb;
        }
    }
    out[0] -= 0.5 * r.n_blades as f64 * s * s;
    out
}

/// Coleman's undamped ground resonance: the unstable band of rotor speed from the eigenvalues of
/// the MBC state matrix equals the band where the frequency quartic has complex roots
/// (discriminant < 0), and it contains the speed where the uncoupled regressing lag frequency
/// Omega (1 - nu_zeta) meets the hub frequency.
#[test]
fn coleman_instability_boundaries() {
    // Discriminant check on known roots: (x-1)(x-2)(x-3)(x-4) has prod (ri - rj)^2 = 144.
    assert!((quartic_discriminant([1.0, -10.0, 35.0, -50.0, 24.0]) - 144.0).abs() < 1e-9);
    // (x^2 + 1)(x - 1)(x - 2): two complex roots, negative discriminant.
    assert!(quartic_discriminant([1.0, -3.0, 3.0, -3.0, 2.0]) < 0.0);

    let n_blades = 3;
    let unstable_eig = |speed: f64| {
        let a = ground_resonance(n_blades, speed, false)
            .fixed_frame_state_matrix()
            .unwrap();
        max_growth(&a) > 1e-6 * speed
    };
    let unstable_quartic = |speed: f64| {
        quartic_discriminant(frequency_quartic(&ground_resonance(n_blades, speed, false))) < 0.0
    };
    let rotor = ground_resonance(n_blades, 1.0, false);
    let nu =
        (rotor.hinge_offset_m * rotor.blade_first_moment_kg_m / rotor.blade_inertia_kg_m2).sqrt();
    let hub = (rotor.hub_stiffness_n_m / rotor.hub_mass_kg).sqrt();
    let coincidence = hub / (1.0 - nu);
    assert!(unstable_eig(coincidence) && unstable_quartic(coincidence));
    // Bisection for both ends of the band, by each criterion, from the coincidence outward.
    let bisect = |crit: &dyn Fn(f64) -> bool, stable: f64, unstable: f64| {
        let (mut s, mut u) = (stable, unstable);
        for _ in 0..60 {
            let mid = 0.5 * (s + u);
            if crit(mid) { u = mid } else { s = mid }
        }
        0.5 * (s + u)
    };
    let (low_guess, high_guess) = (0.5 * coincidence, 2.0 * coincidence);
    assert!(!unstable_eig(low_guess) && !unstable_eig(high_guess));
    let low_eig = bisect(&unstable_eig, low_guess, coincidence);
    let high_eig = bisect(&unstable_eig, high_guess, coincidence);
    let low_q = bisect(&unstable_quartic, low_guess, coincidence);
    let high_q = bisect(&unstable_quartic, high_guess, coincidence);
    eprintln!(
        "unstable band: eig [{low_eig}, {high_eig}], quartic [{low_q}, {high_q}], coincidence {coincidence}"
    );
    assert!(high_eig - low_eig > 0.01 * coincidence, "band has width");
    // Near the boundary the growth rate rises like sqrt(distance): the 1e-6 threshold moves the
    // edge by ~1e-12 relative; the quartic discriminant is exact up to round-off.
    assert!(
        ((low_eig - low_q) / low_q).abs() < 1e-6,
        "{low_eig} vs {low_q}"
    );
    assert!(
        ((high_eig - high_q) / high_q).abs() < 1e-6,
        "{high_eig} vs {high_q}"
    );
    // With the damping of ground_resonance(.., true) ... the band shrinks or vanishes; at least
    // the coincidence speed is less unstable.
    let damped = ground_resonance(n_blades, coincidence, true)
        .fixed_frame_state_matrix()
        .unwrap();
    let undamped = ground_resonance(n_blades, coincidence, false)
        .fixed_frame_state_matrix()
        .unwrap();
    assert!(max_growth(&damped) < max_growth(&undamped));
}
