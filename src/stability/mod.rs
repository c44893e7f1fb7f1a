//! Stability of periodic linear systems: multi-blade coordinates, Floquet theory, test systems.
pub mod tracking;
