//! `slosh-model`: models generated at build time from the Lagrangian specs in `models/`, and
//! the physics around them.
//!
//! Every spec `models/NAME.toml` becomes one model per parameter set: `NAME` (its default
//! parameterization) and `NAME.VARIANT` for the others. [`models`] lists them all and
//! [`find`] looks one up by name; dropping a new spec in `models/` adds it with no Rust edit.

pub mod continuum;
pub mod error;
pub mod field;
pub mod higher;
pub mod linear;
pub mod lu;
pub mod model;
pub mod native_tape;
pub mod paper;
pub mod runtime;
pub mod simulate;
pub mod sweep;
pub mod trim;

pub use error::{EvalError, ParameterError};
pub use field::ModelField;
pub use linear::{RootLocus, StateSpace, TransferFunction, linearize, root_locus};
pub use model::{
    CoordinateInfo, DerivedInfo, Energies, FixedJacobians, GeneratedModel, Model, ModelInfo,
    ParameterInfo,
};
pub use runtime::RuntimeModel;
pub use simulate::{
    Output, SimulationEnd, SimulationError, SimulationOptions, Trajectory, simulate,
};
pub use trim::{
    SecondOrder, Trim, TrimError, second_order, static_stiffness, steady_state,
    steady_state_with_jacobian, trim,
};

/// The generated models and their registry.
#[allow(
    clippy::all,
    non_snake_case,
    unused_parens,
    unused_variables,
    unused_mut,
    missing_docs
)]
pub mod generated {
    include!(concat!(env!("OUT_DIR"), "/models.rs"));
}

/// Every generated model, the default variant of each spec first.
pub fn models() -> &'static [&'static dyn Model] {
    generated::MODELS
}

/// The model with this name, or an error that names the closest ones.
pub fn find(name: &str) -> Result<&'static dyn Model, ParameterError> {
    models()
        .iter()
        .copied()
        .find(|m| m.info().name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = models().iter().map(|m| m.info().name).collect();
            ParameterError::UnknownModel {
                name: name.to_string(),
                suggestions: closest_names(name, &names),
                known: names.iter().map(|s| s.to_string()).collect(),
            }
        })
}

/// The known names closest to `name` (edit distance, or a common prefix), best first.
pub fn closest_names(name: &str, known: &[&str]) -> Vec<String> {
    let mut scored: Vec<(usize, &str)> = known
        .iter()
        .map(|k| {
            let d = strsim::damerau_levenshtein(&name.to_lowercase(), &k.to_lowercase());
            let prefix = k.starts_with(name) || name.starts_with(k);
            (if prefix { d.min(1) } else { d }, *k)
        })
        .filter(|(d, k)| *d <= 2.max(k.len() / 3))
        .collect();
    scored.sort();
    scored
        .into_iter()
        .take(3)
        .map(|(_, k)| k.to_string())
        .collect()
}
