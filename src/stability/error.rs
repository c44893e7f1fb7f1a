//! The error type of the stability engine.

use thiserror::Error;

/// Everything that can go wrong in the stability engine. No routine loops without a cap: an
/// iteration that does not reach its target returns one of these instead of hanging.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StabilityError {
    /// A matrix or vector does not have the size the operation needs.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument or buffer.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A parameter is outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// A NaN or infinity appeared where a finite number is required.
    #[error("non-finite value in {0}")]
    NonFinite(&'static str),
    /// Step doubling reached its step cap before meeting the accuracy target.
    #[error(
        "monodromy accuracy target {target:e} not met: estimated relative error {achieved:e} \
         with {steps} steps (cap {max_steps})"
    )]
    AccuracyNotMet {
        /// The requested relative error.
        target: f64,
        /// The last estimate of the relative error.
        achieved: f64,
        /// Steps of the last (finest) integration.
        steps: usize,
        /// The cap on steps.
        max_steps: usize,
    },
    /// The QR iteration of the eigen-decomposition reached its iteration cap.
    #[error("eigen-decomposition did not converge (faer QR iteration cap reached)")]
    EigenNoConvergence,
    /// A matrix that must be inverted is singular to working precision.
    #[error("singular matrix in {0}")]
    Singular(&'static str),
    /// Frequency resolution needs the recorded trajectory Phi(t_k), which is missing.
    #[error("no trajectory recorded: {0}")]
    MissingTrajectory(&'static str),
}
