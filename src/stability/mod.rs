//! Stability of periodic linear systems: multi-blade coordinates, Floquet theory, test systems.

pub mod error;
pub mod expm;
pub mod floquet;
pub mod periodic;

pub use error::StabilityError;
pub use expm::{ExpmInfo, ExpmWorkspace, expm};
pub use floquet::{
    ComplexValue, ConstantCoefficientMode, FloquetMode, FloquetOptions, FloquetResult,
    FloquetWorkspace, TimeUnit, analyze, constant_coefficient_modes, floquet_modes,
};
pub use periodic::{
    ConstantSystem, Integrator, MonodromyOptions, MonodromyReport, MonodromyWorkspace,
    PeriodicSystem, SampledPeriodicSystem, StepControl, monodromy,
};
