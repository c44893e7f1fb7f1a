//! Trim, time simulation and linearization about the periodic trim orbit.
