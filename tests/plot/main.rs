//! The SVG charts (`tiltsweep::plot`).

#[path = "../support/mod.rs"]
mod support;

mod charts;
