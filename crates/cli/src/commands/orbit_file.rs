//! An orbit read from a CSV file: a time column `t` and one column per state, as `slosh
//! simulate --format csv` writes them; the last period of the trajectory is the orbit.

use crate::Failure;
use bifurcation::Orbit;
use slosh_model::ModelInfo;
use std::path::Path;

/// The last period of the trajectory in `path`, with the states in the model's order.
pub fn read(path: &Path, info: &ModelInfo, option: &str) -> Result<Orbit, Failure> {
    let shown = path.display();
    let fail = |m: String| Failure::input(format!("{shown}: {m}")).at(option);
    let text = std::fs::read_to_string(path).map_err(|e| fail(format!("cannot read it: {e}")))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| fail("the file is empty: it needs a header `t,<states>` and rows".into()))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let time = names.iter().position(|n| *n == "t").ok_or_else(|| {
        fail(format!(
            "the header has no time column `t` (it has {})",
            names.join(", ")
        ))
    })?;
    let columns: Vec<usize> = info
        .state_names
        .iter()
        .map(|state| {
            names.iter().position(|n| n == state).ok_or_else(|| {
                fail(format!(
                    "the header has no column for the state `{state}`; the model's states are \
                     {}",
                    info.state_names.join(", ")
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let (mut times, mut states) = (Vec::new(), Vec::new());
    for (number, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(fail(format!(
                "line {}: {} values for {} columns",
                number + 1,
                cells.len(),
                names.len()
            )));
        }
        let value = |c: usize| {
            cells[c]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    fail(format!(
                        "line {}, column `{}`: `{}` is not a finite number",
                        number + 1,
                        names[c],
                        cells[c]
                    ))
                })
        };
        times.push(value(time)?);
        states.push(
            columns
                .iter()
                .map(|&c| value(c))
                .collect::<Result<_, _>>()?,
        );
    }
    Orbit::last_period(&times, &states).map_err(fail)
}
