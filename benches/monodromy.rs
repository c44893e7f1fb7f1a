//! Monodromy benchmark (filled in by the Floquet engine).
fn main() {}
