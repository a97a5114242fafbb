//! The discretization of a periodic orbit: a mesh of NTST intervals on the scaled time
//! t ∈ [0, 1], each carrying the orbit as a polynomial of degree NCOL through NCOL + 1 equally
//! spaced nodes (AUTO-07p's representation), and the Gauss points where it is collocated.

use nalgebra::DVector;

/// The polynomial basis shared by every interval: Gauss–Legendre points zₖ and weights wₖ on
/// [0, 1], and the Lagrange basis ℓᵢ of the equally spaced nodes σᵢ = i/NCOL with its
/// derivative at those points.
#[derive(Debug, Clone)]
pub(crate) struct Basis {
    pub ncol: usize,
    pub weights: Vec<f64>,
    /// value[k][i] = ℓᵢ(zₖ), slope[k][i] = ℓᵢ'(zₖ).
    pub value: Vec<Vec<f64>>,
    pub slope: Vec<Vec<f64>>,
}

/// The Gauss–Legendre points and weights of order m on [0, 1], by Newton's method on the
/// Legendre polynomial from the asymptotic guesses (exact to rounding for the orders used).
fn gauss_legendre(m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut points = Vec::with_capacity(m);
    let mut weights = Vec::with_capacity(m);
    for k in 0..m {
        let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (m as f64 + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            // P_m(x) and P_m'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for j in 2..=m {
                let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                p0 = p1;
                p1 = p2;
            }
            let pm = if m == 0 { 1.0 } else { p1 };
            let pm1 = if m == 1 { 1.0 } else { p0 };
            derivative = m as f64 * (x * pm - pm1) / (x * x - 1.0);
            let dx = pm / derivative;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        points.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * derivative * derivative));
    }
    points.reverse();
    weights.reverse();
    (points, weights)
}

/// ℓᵢ(z) and ℓᵢ'(z) for the nodes σ.
fn lagrange(nodes: &[f64], z: f64) -> (Vec<f64>, Vec<f64>) {
    let m = nodes.len();
    let mut value = vec![1.0; m];
    let mut slope = vec![0.0; m];
    for i in 0..m {
        for l in (0..m).filter(|&l| l != i) {
            value[i] *= (z - nodes[l]) / (nodes[i] - nodes[l]);
        }
        for r in (0..m).filter(|&r| r != i) {
            let mut term = 1.0 / (nodes[i] - nodes[r]);
            for l in (0..m).filter(|&l| l != i && l != r) {
                term *= (z - nodes[l]) / (nodes[i] - nodes[l]);
            }
            slope[i] += term;
        }
    }
    (value, slope)
}

impl Basis {
    pub fn new(ncol: usize) -> Basis {
        let (points, weights) = gauss_legendre(ncol);
        let nodes = Basis::nodes(ncol);
        let (value, slope) = points.iter().map(|&z| lagrange(&nodes, z)).unzip();
        Basis {
            ncol,
            weights,
            value,
            slope,
        }
    }

    fn nodes(ncol: usize) -> Vec<f64> {
        (0..=ncol).map(|i| i as f64 / ncol as f64).collect()
    }

    /// ℓᵢ at the local coordinate σ ∈ [0, 1].
    pub fn values_at(&self, sigma: f64) -> Vec<f64> {
        lagrange(&Basis::nodes(self.ncol), sigma).0
    }

    /// The coefficient of node i in the NCOL-th derivative of the interval's polynomial with
    /// respect to σ (constant on the interval): NCOL! / Πₗ≠ᵢ (σᵢ − σₗ).
    pub fn top_derivative(&self, i: usize) -> f64 {
        let nodes = Basis::nodes(self.ncol);
        let factorial: f64 = (1..=self.ncol).map(|k| k as f64).product();
        factorial
            / (0..=self.ncol)
                .filter(|&l| l != i)
                .map(|l| nodes[i] - nodes[l])
                .product::<f64>()
    }
}

/// A mesh 0 = τ₀ < τ₁ < … < τ_NTST = 1 with the orbit's values at its nodes: node g = j·NCOL + i
/// is node i of interval j, at τⱼ + (i/NCOL)(τⱼ₊₁ − τⱼ).
#[derive(Debug, Clone)]
pub(crate) struct Mesh {
    pub tau: Vec<f64>,
    pub ncol: usize,
}

impl Mesh {
    pub fn uniform(ntst: usize, ncol: usize) -> Mesh {
        Mesh {
            tau: (0..=ntst).map(|j| j as f64 / ntst as f64).collect(),
            ncol,
        }
    }

    pub fn intervals(&self) -> usize {
        self.tau.len() - 1
    }

    pub fn nodes(&self) -> usize {
        self.intervals() * self.ncol + 1
    }

    pub fn width(&self, j: usize) -> f64 {
        self.tau[j + 1] - self.tau[j]
    }

    /// The time of node g.
    pub fn time(&self, g: usize) -> f64 {
        let (j, i) = (g / self.ncol, g % self.ncol);
        if j == self.intervals() {
            return 1.0;
        }
        self.tau[j] + self.width(j) * i as f64 / self.ncol as f64
    }

    /// Weights of the nodes in ∫₀¹ |x|² dt (each interval's width shared by its nodes, the
    /// boundary nodes by both intervals): the norm of continuation steps and tangents.
    pub fn node_weights(&self) -> Vec<f64> {
        let m = self.ncol;
        let mut w = vec![0.0; self.nodes()];
        for j in 0..self.intervals() {
            let h = self.width(j) / m as f64;
            for i in 0..=m {
                w[j * m + i] += if i == 0 || i == m { 0.5 * h } else { h };
            }
        }
        w
    }

    /// ∫⟨x_a − x̄_a, x_b − x̄_b⟩ dt of two orbits on this mesh, the state at node g being the n
    /// values from g·stride in each: negative when the orbits are opposite, as the cycles on
    /// either side of a Hopf point are (shrunk to the equilibrium, and back shifted by half a
    /// period).
    pub fn covariance(&self, a: &[f64], b: &[f64], n: usize, stride: usize) -> f64 {
        let w = self.node_weights();
        let mean = |u: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|c| {
                    w.iter()
                        .enumerate()
                        .map(|(g, wg)| wg * u[g * stride + c])
                        .sum()
                })
                .collect()
        };
        let (ma, mb) = (mean(a), mean(b));
        w.iter()
            .enumerate()
            .map(|(g, wg)| {
                let (xa, xb) = (&a[g * stride..], &b[g * stride..]);
                wg * (0..n)
                    .map(|c| (xa[c] - ma[c]) * (xb[c] - mb[c]))
                    .sum::<f64>()
            })
            .sum()
    }

    /// The interval holding t and the local coordinate there.
    fn locate(&self, t: f64) -> (usize, f64) {
        let t = t.clamp(0.0, 1.0);
        let j = match self.tau.binary_search_by(|x| x.total_cmp(&t)) {
            Ok(j) => j.min(self.intervals() - 1),
            Err(j) => j.saturating_sub(1).min(self.intervals() - 1),
        };
        (j, (t - self.tau[j]) / self.width(j))
    }

    /// The orbit (node values, `n` states each, in `x`) at time t.
    pub fn value_at(&self, basis: &Basis, x: &[f64], n: usize, t: f64) -> Vec<f64> {
        let (j, sigma) = self.locate(t);
        let l = basis.values_at(sigma);
        let mut out = vec![0.0; n];
        for (i, li) in l.iter().enumerate() {
            let node = (j * self.ncol + i) * n;
            for c in 0..n {
                out[c] += li * x[node + c];
            }
        }
        out
    }

    /// The orbit `x` on this mesh, interpolated onto `other` (same states, same basis).
    pub fn interpolate(&self, basis: &Basis, x: &[f64], n: usize, other: &Mesh) -> Vec<f64> {
        (0..other.nodes())
            .flat_map(|g| self.value_at(basis, x, n, other.time(g)))
            .collect()
    }

    /// A mesh with as many intervals that equidistributes the error of the orbit `x`: the
    /// collocation error on an interval of width h goes with h^(m+1) |x^(m+1)|, so the new mesh
    /// makes ∫ |x^(m+1)|^(1/(m+1)) dt equal on every interval, x^(m+1) estimated from the jumps of
    /// the piecewise constant m-th derivative between neighbouring intervals (AUTO's ADAPT). A
    /// floor of a tenth of the mean keeps smooth stretches from being emptied.
    pub fn redistributed(&self, basis: &Basis, x: &[f64], n: usize) -> Mesh {
        let (ntst, m) = (self.intervals(), self.ncol);
        if ntst < 2 {
            return self.clone();
        }
        // The m-th derivative (in t) on each interval.
        let top: Vec<DVector<f64>> = (0..ntst)
            .map(|j| {
                let mut d = DVector::zeros(n);
                for i in 0..=m {
                    let c = basis.top_derivative(i) / self.width(j).powi(m as i32);
                    for s in 0..n {
                        d[s] += c * x[(j * m + i) * n + s];
                    }
                }
                d
            })
            .collect();
        // The (m+1)-th derivative at each mesh point, periodically.
        let jump = |j: usize| {
            let before = (j + ntst - 1) % ntst;
            let h = 0.5 * (self.width(before) + self.width(j));
            (&top[j] - &top[before]).norm() / h
        };
        let jumps: Vec<f64> = (0..ntst).map(jump).collect();
        let mut density: Vec<f64> = (0..ntst)
            .map(|j| (0.5 * (jumps[j] + jumps[(j + 1) % ntst])).powf(1.0 / (m as f64 + 1.0)))
            .collect();
        let mean = (0..ntst).map(|j| density[j] * self.width(j)).sum::<f64>();
        if !(mean.is_finite() && mean > 0.0) {
            return self.clone();
        }
        for d in &mut density {
            *d = d.max(0.1 * mean);
        }
        // The cumulative integral of the density, inverted at equal fractions.
        let mut cumulative = vec![0.0; ntst + 1];
        for j in 0..ntst {
            cumulative[j + 1] = cumulative[j] + density[j] * self.width(j);
        }
        let total = cumulative[ntst];
        let mut tau = vec![0.0; ntst + 1];
        let mut j = 0;
        for (k, t) in tau.iter_mut().enumerate().take(ntst).skip(1) {
            let target = total * k as f64 / ntst as f64;
            while cumulative[j + 1] < target {
                j += 1;
            }
            *t = self.tau[j] + (target - cumulative[j]) / density[j];
        }
        tau[ntst] = 1.0;
        Mesh { tau, ncol: m }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_points_integrate_polynomials_of_degree_2m_minus_1_exactly() {
        for m in 1..=7 {
            let (z, w) = gauss_legendre(m);
            for degree in 0..2 * m {
                let integral: f64 = z
                    .iter()
                    .zip(&w)
                    .map(|(z, w)| w * z.powi(degree as i32))
                    .sum();
                let exact = 1.0 / (degree as f64 + 1.0);
                assert!((integral - exact).abs() < 1e-14, "m {m} degree {degree}");
            }
        }
    }

    #[test]
    fn the_basis_differentiates_polynomials_of_degree_m_exactly() {
        let m = 4;
        let basis = Basis::new(m);
        let p = |s: f64| 1.0 + 2.0 * s - s.powi(3) + 0.5 * s.powi(4);
        let dp = |s: f64| 2.0 - 3.0 * s * s + 2.0 * s.powi(3);
        let nodes: Vec<f64> = Basis::nodes(m).into_iter().map(p).collect();
        let (z, _) = gauss_legendre(m);
        for (k, &zk) in z.iter().enumerate() {
            let v: f64 = (0..=m).map(|i| basis.value[k][i] * nodes[i]).sum();
            let d: f64 = (0..=m).map(|i| basis.slope[k][i] * nodes[i]).sum();
            assert!((v - p(zk)).abs() < 1e-14);
            assert!((d - dp(zk)).abs() < 1e-13);
        }
        let top: f64 = (0..=m).map(|i| basis.top_derivative(i) * nodes[i]).sum();
        assert!((top - 0.5 * 24.0).abs() < 1e-9, "{top}");
    }

    #[test]
    fn redistribution_puts_intervals_where_the_orbit_turns() {
        // A sharp pulse near t = 0.5 on a uniform mesh: the new mesh is finer there.
        let mesh = Mesh::uniform(20, 4);
        let basis = Basis::new(4);
        let x: Vec<f64> = (0..mesh.nodes())
            .map(|g| (-200.0 * (mesh.time(g) - 0.5).powi(2)).exp())
            .collect();
        let new = mesh.redistributed(&basis, &x, 1);
        let middle = (0..20).find(|&j| new.tau[j + 1] > 0.5).unwrap();
        assert!(
            new.width(middle) < 0.5 * mesh.width(middle),
            "{:?}",
            new.tau
        );
        assert!(new.tau.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(new.tau.len(), 21);
    }
}
