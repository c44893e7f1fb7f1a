//! Sweeps, in three rooms and the pipeline above them: [`input`] (the sweep file, key paths,
//! the grid, thrust schedules, chart units, the sweep hash), [`running`] (the parallel engine,
//! the point evaluator, the point records) and [`results`] (the store, tracking, boundaries and
//! their refinement, charts, the report). Each room imports only the ones before it.
//!
//! The data's path: a [`input::spec::SweepSpec`] (the one source of truth for how a grid
//! point's inputs are formed) gives a [`input::grid::Grid`]; the [`running::engine`] evaluates
//! its points in parallel through a [`running::engine::PointEvaluator`] the model implements,
//! continuing the trim along grid lines; each finished [`running::record::PointRecord`] is
//! appended to the [`results::store`] at once; afterwards modes are tracked across the grid
//! ([`results::tracked`], built on [`crate::stability::tracking`]),
//! [`results::boundaries`] of zero damping are located, and [`results::store::finalize`]
//! writes `modes.csv` and `summary.json`. Shards (`--shard K/N`) are a pure partition of the
//! grid ([`input::grid::Grid::shard_of`]) and [`results::store::merge_shards`] joins their
//! directories. [`study`] strings these steps together, once per job (run, redraw, merge, the
//! workstation's run and export, a fit target's sweep): the command line and the workstation
//! call only it.

pub mod input;
pub mod results;
pub mod running;
pub mod study;
