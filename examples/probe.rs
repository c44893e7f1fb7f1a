use tiltsweep::analysis::linearize::{JacobianScratch, jacobians, state_matrix};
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
    let cond = FlightCondition::steady(args[0], args[1]);
    let t0 = std::time::Instant::now();
    let sol = trim(
        &model,
        &cond,
        spec.target_thrust_coefficient(),
        &TrimSettings::from_model(&model),
        None,
    );
    println!("trim {:?}", t0.elapsed());
    match sol {
        Ok(s) => {
            println!(
                "iters {} res {:e} controls {:.3} {:.3} {:.3} deg",
                s.iterations,
                s.residual_norm,
                s.controls.collective.to_degrees(),
                s.controls.cyclic_cos.to_degrees(),
                s.controls.cyclic_sin.to_degrees()
            );
            let names = model.layout.state_names();
            for i in 0..model.layout.n_second() {
                print!("{}={:.4} ", names[i], s.mean_state(i));
            }
            println!();
            let t1 = std::time::Instant::now();
            let mut sc = JacobianScratch::default();
            let (x, xd) = s.state_at(0.0);
            let j = jacobians(
                &model,
                &s.condition,
                &s.controls,
                0.0,
                &x,
                &xd,
                false,
                &mut sc,
            )
            .unwrap();
            let a = state_matrix(&j).unwrap();
            println!("jac {:?}", t1.elapsed());
            let mut ev: Vec<_> = a
                .eigenvalues()
                .unwrap()
                .iter()
                .map(|z| (z.re, z.im))
                .collect();
            ev.sort_by(|a, b| a.1.partial_cmp(&b.1).unwrap());
            for (r, i) in ev {
                if i >= 0.0 {
                    println!("{:9.4} {:9.4}", r, i);
                }
            }
        }
        Err(e) => println!("{e}"),
    }
}
