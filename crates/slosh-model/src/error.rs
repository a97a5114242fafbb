//! Errors of model evaluation and parameter handling.

use std::fmt;

/// Why a model could not be evaluated at a point.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalError {
    /// The mass matrix is singular at this point (for instance eps = 1).
    SingularMass,
    /// The result contains NaN or infinity.
    NonFinite,
    /// No eigenvalues could be computed (both solvers failed, or the matrix is not finite).
    Eigenvalues(String),
    /// A vector has the wrong length.
    Dimension {
        what: &'static str,
        expected: usize,
        found: usize,
    },
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::SingularMass => write!(
                f,
                "the mass matrix is singular at this point (check parameters at the edge of their range)"
            ),
            EvalError::NonFinite => {
                write!(f, "the equations evaluate to NaN or infinity at this point")
            }
            EvalError::Eigenvalues(message) => write!(f, "no eigenvalues: {message}"),
            EvalError::Dimension {
                what,
                expected,
                found,
            } => {
                write!(f, "the {what} has {found} entries, expected {expected}")
            }
        }
    }
}

impl std::error::Error for EvalError {}

/// A problem with a model, parameter or state name or value.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterError {
    /// No model has this name.
    UnknownModel {
        name: String,
        suggestions: Vec<String>,
        known: Vec<String>,
    },
    /// The model has no parameter of this name.
    Unknown {
        model: String,
        name: String,
        suggestions: Vec<String>,
        known: Vec<String>,
    },
    /// The model has no state variable of this name.
    UnknownState {
        model: String,
        name: String,
        suggestions: Vec<String>,
        known: Vec<String>,
    },
    /// A value is NaN, infinite or outside the parameter's range.
    OutOfRange {
        name: String,
        value: f64,
        range: String,
    },
    /// A parameter vector of the wrong length.
    Count {
        model: String,
        expected: usize,
        found: usize,
    },
}

fn advice(suggestions: &[String], known: &[String]) -> String {
    match suggestions {
        [] if known.is_empty() => "; it has none".to_string(),
        [] => format!("; known: {}", known.join(", ")),
        [one] => format!("; did you mean `{one}`?"),
        many => format!(
            "; did you mean one of {}?",
            many.iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParameterError::UnknownModel {
                name,
                suggestions,
                known,
            } => {
                write!(f, "unknown model `{name}`{}", advice(suggestions, known))
            }
            ParameterError::Unknown {
                model,
                name,
                suggestions,
                known,
            } => write!(
                f,
                "model `{model}` has no parameter `{name}`{}",
                advice(suggestions, known)
            ),
            ParameterError::UnknownState {
                model,
                name,
                suggestions,
                known,
            } => write!(
                f,
                "model `{model}` has no state variable `{name}`{}",
                advice(suggestions, known)
            ),
            ParameterError::OutOfRange { name, value, range } => {
                if value.is_nan() {
                    write!(f, "parameter `{name}` is NaN; allowed range {range}")
                } else {
                    write!(
                        f,
                        "parameter `{name}` = {} is outside its allowed range {range}",
                        shown(*value)
                    )
                }
            }
            ParameterError::Count {
                model,
                expected,
                found,
            } => write!(
                f,
                "model `{model}` takes {expected} parameters, {found} were given"
            ),
        }
    }
}

impl std::error::Error for ParameterError {}

/// A number for a message, written as everywhere else.
pub(crate) use bifurcation::text::number as shown;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_without_parameters_says_it_has_none() {
        assert_eq!(advice(&[], &[]), "; it has none");
        assert_eq!(advice(&[], &["a".into(), "b".into()]), "; known: a, b");
    }
}
