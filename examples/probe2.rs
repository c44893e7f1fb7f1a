//! probe
use tiltsweep::analysis::simulate::*;
use tiltsweep::analysis::trim::{TrimSettings, trim};
use tiltsweep::model::aircraft::AircraftSpec;
use tiltsweep::model::system::{FlightCondition, Model};
fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (spec, base) =
        AircraftSpec::load(std::path::Path::new("assets/aircraft/baseline.toml")).unwrap();
    let model = Model::new(&spec, &base).unwrap();
    let ct = spec.target_thrust_coefficient();
    let s = trim(
        &model,
        &FlightCondition::steady(args[0], args[1]),
        ct,
        &TrimSettings::from_model(&model),
        None,
    )
    .unwrap();
    println!(
        "colloc {:.4} {:.4} {:.4}",
        s.controls.collective.to_degrees(),
        s.controls.cyclic_cos.to_degrees(),
        s.controls.cyclic_sin.to_degrees()
    );
    let t0 = std::time::Instant::now();
    let set = SimulationSettings {
        speed_ratio: args[1],
        schedule: TiltSchedule::constant(args[0]),
        target_thrust_coefficient: ct,
        gains: AutopilotGains::default(),
        steps_per_rev: 72,
        duration_s: args[2],
        record_every: 72,
    };
    let h = simulate(&model, &set).unwrap();
    println!("sim {:?}", t0.elapsed());
    for s in h.iter().step_by(8) {
        println!(
            "{:.2} {:.4} {:.4} {:.4} ct {:.5} b1c {:.4} b1s {:.4}",
            s.time_s,
            s.collective_deg,
            s.cyclic_cos_deg,
            s.cyclic_sin_deg,
            s.thrust_coefficient,
            s.flap_cos_deg,
            s.flap_sin_deg
        );
    }
}
