//! The continuation library against textbook systems and its own guarantees, in one binary.
//! One test binary per crate, not one per file: fewer links in a cold `cargo test`
//! (`docs/development.md`).

mod curves;
mod cycles;
mod eigen_properties;
mod never_silent;
mod robustness;
mod systems;
mod systems_check;
mod textbook;
