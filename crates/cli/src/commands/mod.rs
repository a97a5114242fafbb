//! One module per subcommand.

pub mod boundary;
pub mod continuation;
pub mod eval;
pub mod linear;
pub mod model;
pub mod models;
pub mod simulate;

use crate::Failure;
use slosh_model::Model;

/// The model of this name, or an input error naming the closest ones.
pub fn find_model(name: &str) -> Result<&'static dyn Model, Failure> {
    slosh_model::find(name).map_err(Failure::input)
}

/// The parameter vector: the model's defaults with `--set` overrides, every value checked
/// against its range.
pub fn parameters(model: &dyn Model, set: &[String]) -> Result<Vec<f64>, Failure> {
    let info = model.info();
    let mut p = info.defaults();
    for (name, value) in crate::assignments::parse("--set", set).map_err(Failure::input)? {
        let index = info.parameter_index(&name).map_err(Failure::input)?;
        p[index] = value;
    }
    info.check_parameters(&p).map_err(Failure::input)?;
    Ok(p)
}
