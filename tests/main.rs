//! The workspace tests: the generated models against the paper, in one binary.
//! One test binary per crate, not one per file: fewer links in a cold `cargo test`
//! (`docs/development.md`).

mod continuation_slosh;
mod continuum;
mod edge_cases;
mod equations_outputs;
mod higher_derivatives;
mod jacobians;
mod loads_and_dissipation;
mod paper_equations;
mod paper_terms;
mod parameters;
mod power_balance;
mod runtime_specs;
mod simulation;
mod slosh_modes;
mod sweep;
mod transfer_functions;
mod trim;
