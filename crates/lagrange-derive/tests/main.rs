//! The derivation of Euler–Lagrange equations from specs, in one binary.
//! One test binary per crate, not one per file: fewer links in a cold `cargo test`
//! (`docs/development.md`).

mod determinism;
mod expr_properties;
mod expr_rules;
mod limits;
mod spec_errors;
mod trial_defects;
