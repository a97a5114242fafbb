//! Linearization of any generated model at an equilibrium, and its transfer functions.
//!
//! The state-space model δẏ = A δy + B δp comes from the exact Jacobians: A = ∂f/∂y and
//! B = ∂f/∂p, so every parameter (a force, a moment, a damping) can be an input. States that
//! are exactly decoupled from all others (such as the axial velocity at the paper's trim, eq.
//! 23) can be dropped, as the paper does to get its reduced-order model. For a single input
//! pᵢ and output yⱼ the transfer function is G(s) = cᵀ(sI − A)⁻¹b = N(s)/D(s) with
//! D(s) = det(sI − A), monic, and N from D and the Markov parameters cᵀA^{k}b.

use crate::EvalError;
use crate::model::Model;
use bifurcation::{Classification, eigenvalues};
use nalgebra::{Complex, DMatrix};

/// The eigenvalues of a matrix, or the model-level error that says they could not be had.
pub(crate) fn spectrum(a: &DMatrix<f64>) -> Result<bifurcation::Spectrum, EvalError> {
    eigenvalues(a).map_err(|e| EvalError::Eigenvalues(e.to_string()))
}

/// δẏ = A δy + B δp at a point, over a subset of the model's states.
#[derive(Debug, Clone)]
pub struct StateSpace {
    /// ∂f/∂y over `states` (rows and columns).
    pub a: DMatrix<f64>,
    /// ∂f/∂p over `states` (rows), every parameter a column.
    pub b: DMatrix<f64>,
    /// The model's state index of each row.
    pub states: Vec<usize>,
}

/// A rational function N(s)/D(s); coefficients from the highest power down.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    pub numerator: Vec<f64>,
    pub denominator: Vec<f64>,
    /// The roots of D, kept from the eigenvalues D was made of: D's coefficients may span
    /// more than the doubles resolve (ω = 1e7 gives s² + 1e6 s + 1e14), its roots do not.
    pub poles: Vec<Complex<f64>>,
    /// The powers of s whose coefficient in N cancelled to the rounding of its terms and was
    /// set to 0: a zero at the origin there is within this computation's resolution.
    pub cancelled: Vec<usize>,
}

/// The linearization of `model` at the state `y` (an equilibrium, for a meaningful model).
pub fn linearize(
    model: &dyn Model,
    parameters: &[f64],
    y: &[f64],
) -> Result<StateSpace, EvalError> {
    let ny = model.info().ny();
    let mut f = vec![0.0; ny];
    let mut a = DMatrix::zeros(ny, ny);
    let mut b = DMatrix::zeros(ny, parameters.len());
    model.jacobians(y, parameters, &mut f, &mut a, Some(&mut b))?;
    Ok(StateSpace {
        a,
        b,
        states: (0..ny).collect(),
    })
}

impl StateSpace {
    /// Without the states that are exactly decoupled: no other state enters their equation
    /// and they enter no other equation.
    pub fn reduced(&self) -> StateSpace {
        let n = self.a.nrows();
        let keep: Vec<usize> = (0..n)
            .filter(|&i| (0..n).any(|j| j != i && (self.a[(i, j)] != 0.0 || self.a[(j, i)] != 0.0)))
            .collect();
        StateSpace {
            a: self.a.select_rows(&keep).select_columns(&keep),
            b: self.b.select_rows(&keep),
            states: keep.iter().map(|&k| self.states[k]).collect(),
        }
    }

    /// The row of the model's state `state`, if it is kept.
    pub fn row(&self, state: usize) -> Option<usize> {
        self.states.iter().position(|&s| s == state)
    }

    /// The eigenvalues of A: the poles of every transfer function before cancellations.
    pub fn poles(&self) -> Result<Vec<Complex<f64>>, EvalError> {
        Ok(spectrum(&self.a)?.eigenvalues)
    }

    /// The stability that the eigenvalues of A give (one rule for every command:
    /// [`bifurcation::stability`]).
    pub fn stability(&self) -> Result<Classification, EvalError> {
        Ok(spectrum(&self.a)?.classify())
    }

    /// G(s) = δy_output(s)/δp_input(s) for the parameter `input` and the model state `output`
    /// (None if it is not kept); D monic of degree n, N of degree < n.
    pub fn transfer_function(
        &self,
        input: usize,
        output: usize,
    ) -> Result<Option<TransferFunction>, EvalError> {
        let Some(row) = self.row(output) else {
            return Ok(None);
        };
        let n = self.a.nrows();
        let poles = spectrum(&self.a)?.eigenvalues;
        let denominator = polynomial_with_roots(&poles);
        // The Markov parameters m_j = cᵀA^{j−1}b give N exactly where it is structurally
        // zero (the relative degree): N(s) = Σ_k (Σ_{i<k} a_i m_{k−i}) s^{n−k}.
        // A Markov parameter within rounding of its bound (|A|^{j−1}|b|)[row] is zero: the
        // output does not see the input through it (θ and F̄_z at β = 0 gave −3e-18 s²).
        let mut markov = Vec::with_capacity(n);
        let mut v = self.b.column(input).clone_owned();
        let mut bound = v.abs();
        let magnitudes = self.a.abs();
        for _ in 0..n {
            markov.push(if v[row].abs() <= CANCELLED * bound[row] {
                0.0
            } else {
                v[row]
            });
            v = &self.a * v;
            bound = &magnitudes * bound;
        }
        // A coefficient that cancels to rounding of its terms is zero: structurally (the
        // relative degree) or at this point (a zero at the origin), never the ±√rounding
        // pair of roots it would give.
        let mut cancelled = Vec::new();
        let numerator: Vec<f64> = (1..=n)
            .map(|k| {
                let terms = (0..k).map(|i| denominator[i] * markov[k - 1 - i]);
                let (sum, size) = terms.fold((0.0, 0.0), |(s, a), t| (s + t, a + t.abs()));
                if sum.abs() <= CANCELLED * size {
                    if size > 0.0 {
                        cancelled.push(n - k);
                    }
                    0.0
                } else {
                    sum
                }
            })
            .collect();
        let numerator = trim_leading(numerator);
        // Leading powers dropped from N are its relative degree, not a resolution limit.
        cancelled.retain(|&power| power < numerator.len());
        Ok(Some(TransferFunction {
            numerator,
            denominator,
            poles,
            cancelled,
        }))
    }
}

/// A sum this small next to the sum of its terms' magnitudes is rounding: ~450 ε, room for
/// the products of A that make the Markov parameters.
const CANCELLED: f64 = 1e-13;

/// det(sI − A), from the highest power down (leading 1): the product of (s − λᵢ) over the
/// eigenvalues, in complex arithmetic (the imaginary parts cancel between conjugates).
/// The Faddeev–LeVerrier recursion lost up to 1e-9 of the coefficients here.
pub fn characteristic_polynomial(a: &DMatrix<f64>) -> Result<Vec<f64>, EvalError> {
    Ok(polynomial_with_roots(&spectrum(a)?.eigenvalues))
}

/// The monic polynomial with these roots (conjugate pairs for real coefficients).
fn polynomial_with_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut coefficients = vec![Complex::new(1.0, 0.0)];
    for lambda in roots {
        let mut next = coefficients.clone();
        next.push(Complex::new(0.0, 0.0));
        for (k, c) in coefficients.iter().enumerate() {
            next[k + 1] -= c * lambda;
        }
        coefficients = next;
    }
    coefficients.iter().map(|c| c.re).collect()
}

/// The polynomial without its leading zero coefficients.
fn trim_leading(mut p: Vec<f64>) -> Vec<f64> {
    while p.len() > 1 && p[0] == 0.0 {
        p.remove(0);
    }
    p
}

impl TransferFunction {
    /// Both polynomials multiplied by `factor` (the paper writes D with leading coefficient ρ²).
    pub fn scaled(&self, factor: f64) -> TransferFunction {
        TransferFunction {
            numerator: self.numerator.iter().map(|c| c * factor).collect(),
            denominator: self.denominator.iter().map(|c| c * factor).collect(),
            poles: self.poles.clone(),
            cancelled: self.cancelled.clone(),
        }
    }

    /// G(s) at a complex s.
    pub fn evaluate(&self, s: Complex<f64>) -> Complex<f64> {
        polynomial_value(&self.numerator, s) / polynomial_value(&self.denominator, s)
    }

    pub fn poles(&self) -> Result<Vec<Complex<f64>>, EvalError> {
        Ok(self.poles.clone())
    }

    pub fn zeros(&self) -> Result<Vec<Complex<f64>>, EvalError> {
        roots(&self.numerator)
    }
}

/// p(s) by Horner's rule, coefficients from the highest power down.
pub fn polynomial_value(p: &[f64], s: Complex<f64>) -> Complex<f64> {
    p.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// The roots of a polynomial (highest power first): exact zeros for its trailing zero
/// coefficients, the others the eigenvalues of its companion matrix.
pub fn roots(p: &[f64]) -> Result<Vec<Complex<f64>>, EvalError> {
    let mut p = trim_leading(p.to_vec());
    let mut at_origin = 0;
    while p.len() > 1 && p[p.len() - 1] == 0.0 {
        p.pop();
        at_origin += 1;
    }
    let origin = vec![Complex::new(0.0, 0.0); at_origin];
    let n = p.len() - 1;
    if n == 0 {
        return Ok(origin);
    }
    let mut companion = DMatrix::zeros(n, n);
    for j in 0..n {
        companion[(0, j)] = -p[j + 1] / p[0];
    }
    for i in 1..n {
        companion[(i, i - 1)] = 1.0;
    }
    let mut found = spectrum(&companion)?.eigenvalues;
    found.extend(origin);
    Ok(found)
}

/// Poles and zeros of one transfer function as one parameter varies (Figs. 6–7 of the paper).
#[derive(Debug, Clone)]
pub struct RootLocus {
    pub values: Vec<f64>,
    /// The poles (roots of D) and zeros (roots of N) at each value.
    pub poles: Vec<Vec<Complex<f64>>>,
    pub zeros: Vec<Vec<Complex<f64>>>,
    /// Where a pole crosses the imaginary axis: the parameter value (located to rounding) and
    /// the pole there (s = 0 for a static instability, ±iω for a dynamic one).
    pub crossings: Vec<(f64, Complex<f64>)>,
}

impl RootLocus {
    /// The largest modulus of its poles: the scale next to which a crossing pole of 1e-14 is
    /// the origin.
    pub fn pole_scale(&self) -> f64 {
        self.poles
            .iter()
            .flatten()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }
}

/// The root locus of G = δy_output/δp_input of the reduced model linearized at the steady
/// state, as `parameter` takes `values` (increasing). The steady state is followed from
/// `guess` by Newton's method at each value.
pub fn root_locus(
    model: &dyn Model,
    parameters: &[f64],
    parameter: usize,
    values: &[f64],
    (input, output): (usize, usize),
    guess: &[f64],
) -> Result<RootLocus, crate::TrimError> {
    let mut p = parameters.to_vec();
    let mut y = guess.to_vec();
    let mut locus = RootLocus {
        values: values.to_vec(),
        poles: Vec::new(),
        zeros: Vec::new(),
        crossings: Vec::new(),
    };
    // The transfer function, its poles, and their largest real part at one value.
    type AtValue = (TransferFunction, Vec<Complex<f64>>, f64);
    let mut at = |value: f64, y: &mut Vec<f64>| -> Result<AtValue, crate::TrimError> {
        p[parameter] = value;
        *y = crate::steady_state(model, &p, y)?.0;
        let g = linearize(model, &p, y)
            .map_err(crate::TrimError::Evaluation)?
            .reduced()
            .transfer_function(input, output)
            .map_err(crate::TrimError::Evaluation)?
            .ok_or_else(|| {
                crate::TrimError::Invalid("the output state is decoupled from the rest".into())
            })?;
        let poles = g.poles().map_err(crate::TrimError::Evaluation)?;
        let largest = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        Ok((g, poles, largest))
    };
    // The last value whose largest real part is not 0, and a value since then exactly on
    // the axis: a crossing there if the sides differ, a touch (no crossing) if they agree.
    let mut previous: Option<(f64, f64, Vec<f64>)> = None;
    let mut on_axis: Option<(f64, Complex<f64>)> = None;
    let rightmost = |poles: &[Complex<f64>]| {
        poles
            .iter()
            .copied()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .unwrap_or_default()
    };
    for &value in values {
        let (g, poles, largest) = at(value, &mut y)?;
        if largest == 0.0 {
            on_axis.get_or_insert((value, rightmost(&poles)));
        } else if let Some(point) = on_axis.take() {
            if previous
                .as_ref()
                .is_some_and(|(_, r0, _)| (*r0 < 0.0) != (largest < 0.0))
            {
                locus.crossings.push(point);
            }
        } else if let Some((v0, r0, y0)) = &previous
            && (*r0 < 0.0) != (largest < 0.0)
        {
            let mut y_root = y0.clone();
            let tolerance = 4.0 * f64::EPSILON * value.abs().max(1.0);
            let crossing =
                bifurcation::roots::illinois((*v0, *r0), (value, largest), tolerance, |v| {
                    let (_, poles, largest) = at(v, &mut y_root).ok()?;
                    Some((largest, (v, rightmost(&poles))))
                });
            if let Some(c) = crossing {
                locus.crossings.push(c);
            }
        }
        locus.poles.push(poles);
        locus
            .zeros
            .push(g.zeros().map_err(crate::TrimError::Evaluation)?);
        if largest != 0.0 {
            previous = Some((value, largest, y.clone()));
        }
    }
    Ok(locus)
}
