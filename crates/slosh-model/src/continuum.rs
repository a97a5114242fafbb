//! What to do when the equilibria of a model are not isolated, in the terms of its spec.
//!
//! A singular Jacobian at an equilibrium, away from any bifurcation, means the equilibria form
//! a continuum along the null directions ([`bifurcation::continuum`]). In a mechanical model
//! that is a coordinate whose position nothing fixes (no stiffness, and not declared
//! ignorable) or a velocity that nothing damps (any steady drift is an equilibrium): the two
//! have different fixes, and the message names the coordinate and its fix.

use crate::model::ModelInfo;
use bifurcation::continuum::free_states;

/// The states of a null space by name: "`z_dot`" or "`z_dot` and `x_dot`".
pub fn along(info: &ModelInfo, null_space: &[Vec<f64>]) -> String {
    let names: Vec<&str> = free_states(null_space)
        .into_iter()
        .filter_map(|i| info.state_names.get(i).copied())
        .collect();
    if names.is_empty() {
        "a combination of states".into()
    } else {
        quoted_list(&names)
    }
}

/// Names in backquotes, as a list in words: "`a`", "`a` and `b`", "`a`, `b` and `c`".
fn quoted_list(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [init @ .., last] if !init.is_empty() => format!("{} and {last}", init.join(", ")),
        _ => quoted.join(""),
    }
}

/// The free coordinates of a null space, in words, with what to change in the spec.
pub fn advice(info: &ModelInfo, null_space: &[Vec<f64>]) -> String {
    let layout = info.state_layout();
    let free = free_states(null_space);
    let mut positions = Vec::new();
    let mut velocities = Vec::new();
    for (coordinate, (position, velocity)) in info.coordinates.iter().zip(&layout) {
        if position.is_some_and(|k| free.contains(&k)) {
            positions.push(coordinate.name);
        }
        if free.contains(velocity) {
            velocities.push(coordinate.name);
        }
    }
    let mut parts = Vec::new();
    if !positions.is_empty() {
        let (what, verb, them) = match positions.len() {
            1 => ("position", "is", "it"),
            _ => ("positions", "are", "them"),
        };
        parts.push(format!(
            "the {what} of {} {verb} free: nothing in the equations depends on {them} — declare \
             {them} `ignorable = true` in the spec's [coordinates] (the state then omits the \
             position), or add a stiffness (a spring term in V)",
            quoted_list(&positions)
        ));
    }
    if !velocities.is_empty() {
        let (what, verb, them) = match velocities.len() {
            1 => ("velocity", "is", "it"),
            _ => ("velocities", "are", "them"),
        };
        parts.push(format!(
            "the {what} of {} {verb} free: any steady motion is an equilibrium, because nothing \
             resists {them} — damp {them} (a force −c·dt(q) in [forces], or a damping parameter \
             above zero)",
            quoted_list(&velocities)
        ));
    }
    if parts.is_empty() {
        "the equilibria form a continuum, along a combination of states that no single \
         coordinate explains (a conserved quantity?)"
            .into()
    } else {
        parts.join("; ")
    }
}
