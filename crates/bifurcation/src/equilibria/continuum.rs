//! Equilibria that are not isolated: the directions along which they continue.
//!
//! Where ∂f/∂x is singular at an equilibrium for a reason other than a bifurcation (a free
//! translation with no stiffness, a velocity that nothing damps), the equilibria form a
//! continuum along the null space of ∂f/∂x. Naming the states of that null space tells the
//! user what is free, which a bare "singular Jacobian" does not.

use crate::eigen;
use nalgebra::DMatrix;

/// A basis of the (numerical) null space of `a`: the right singular vectors whose singular
/// values are below 1e-10 of the largest (at least one vector: the smallest, for a matrix
/// that is singular only to rounding). Empty if the decomposition fails.
pub fn null_space(a: &DMatrix<f64>) -> Vec<Vec<f64>> {
    let Ok(svd) = eigen::svd(a.clone()) else {
        return Vec::new();
    };
    let Some(v_t) = svd.v_t else {
        return Vec::new();
    };
    let largest = svd.singular_values.max();
    let smallest = svd.singular_values.imin();
    (0..svd.singular_values.len())
        .filter(|&k| k == smallest || svd.singular_values[k] <= 1e-10 * largest)
        .map(|k| v_t.row(k).iter().copied().collect())
        .collect()
}

/// The states that take part in the null space: those with a component over 0.1 in one of
/// its (unit) basis vectors, by index.
pub fn free_states(null_space: &[Vec<f64>]) -> Vec<usize> {
    let n = null_space.first().map_or(0, Vec::len);
    (0..n)
        .filter(|&i| null_space.iter().any(|v| v[i].abs() > 0.1))
        .collect()
}

/// "the equilibria continue along `z_dot` and `x_dot`", naming the free states.
pub fn continuum(null_space: &[Vec<f64>], states: &[String]) -> String {
    let names: Vec<String> = free_states(null_space)
        .into_iter()
        .map(|i| {
            states
                .get(i)
                .map_or(format!("state {i}"), |name| format!("`{name}`"))
        })
        .collect();
    match names.as_slice() {
        [] => "the direction of the continuum is unknown".into(),
        [one] => format!("they continue along {one}: any value of it is an equilibrium"),
        [init @ .., last] => format!(
            "they continue along {} and {last}: any values of them are equilibria",
            init.join(", ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_free_states() {
        // ẋ₁ = −x₁, ẋ₂ = 0, ẋ₃ = 0: x₂ and x₃ are free.
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let null = null_space(&a);
        assert_eq!(null.len(), 2);
        assert_eq!(free_states(&null), vec![1, 2]);
        let names = ["a".to_string(), "b".into(), "c".into()];
        assert_eq!(
            continuum(&null, &names),
            "they continue along `b` and `c`: any values of them are equilibria"
        );
    }
}
