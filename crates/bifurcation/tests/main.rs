//! The continuation library against textbook systems and its own guarantees, in one binary.
//! One test binary per crate: linking one instead of one per file is most of a cold
//! `cargo test` (`docs/development.md`).

mod curves;
mod cycles;
mod eigen_properties;
mod never_silent;
mod robustness;
mod systems;
mod systems_check;
mod textbook;
