//! The `slosh` binary run as a user would, in one binary.
//! One test binary per crate, not one per file: fewer links in a cold `cargo test`
//! (`docs/development.md`).

mod cli;
mod common;
mod figures;
mod fourth_trial;
mod golden;
mod jobs;
mod runtime_specs;
mod second_trial;
mod stability_reports;
mod third_trial;
mod trial_defects;
