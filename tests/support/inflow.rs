//! The steady Peters-He inflow of given loads.

use tiltsweep::model::inflow::{FlowConditions, FlowParams, PetersHe};

/// Steady Peters-He inflow for loads `tau`: iterates lambda_0 -> flow -> a = L' V^-1 tau/2
/// (averaging successive mean inflows) until lambda_0 changes by less than 1e-16.
pub fn steady_peters_he(
    model: &PetersHe,
    tau: &[f64],
    conditions: &FlowConditions<f64>,
) -> (Vec<f64>, FlowParams<f64>) {
    let mut scratch = model.scratch();
    let mut states = vec![0.0; model.len()];
    let mut lambda_0 = 0.05;
    for _ in 0..200 {
        let flow = conditions.flow_at(lambda_0);
        model
            .steady_states(tau, &flow, &mut scratch, &mut states)
            .expect("sizes");
        let next = model
            .mean_inflow(&states, &flow, &mut scratch)
            .expect("regular");
        if (next - lambda_0).abs() < 1e-16 {
            return (states, flow);
        }
        lambda_0 = 0.5 * (lambda_0 + next);
    }
    panic!("steady iteration did not converge");
}
