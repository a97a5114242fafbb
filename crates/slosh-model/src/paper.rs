//! What the paper prints, typed in by hand (misprints included), for comparing with what the
//! workbench computes: the baseline of its Section 3.1, the static stability factor (20),
//! the critical slosh mass fraction and the transfer-function polynomials (27)–(29).
//! Nothing here is used to compute a result; see `docs/paper-notes.md` for the comparison.

/// The non-dimensional parameters the transfer functions depend on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    pub eps: f64,
    pub rho: f64,
    pub beta: f64,
    pub kbar: f64,
    pub lambda: f64,
    pub cz: f64,
    pub ctheta: f64,
    pub cphi: f64,
}

/// The axial damping c̄_x of the baseline of Section 3.1: it enters only the decoupled axial
/// mode, so not [`Parameters`].
pub const BASELINE_CX: f64 = 0.1;

/// The baseline of Section 3.1 (with [`BASELINE_CX`]).
pub const BASELINE: Parameters = Parameters {
    eps: 0.3,
    rho: 1.1,
    beta: 1.5,
    kbar: 10.0,
    lambda: 19.6,
    cz: 0.1,
    ctheta: 0.1,
    cphi: 0.1,
};

/// The critical slosh mass fraction at the baseline, as the paper states it (Section 3.1).
pub const CRITICAL_SLOSH_MASS_FRACTION: f64 = 0.253;

/// The static stability factor S of eq. (20); the trivial steady state is unstable for S < 0.
pub fn stability_factor(p: &Parameters) -> f64 {
    p.kbar - p.eps * p.lambda * p.beta / (1.0 - p.eps)
}

/// N_z, N_θ and D of eqs. (27)–(29) as printed, highest power first (D led by ρ²).
pub struct Polynomials {
    pub n_z: Vec<f64>,
    pub n_theta: Vec<f64>,
    pub d: Vec<f64>,
}

/// Eqs. (27)–(29) exactly as printed, with E = ε/(1 − ε).
pub fn transfer_functions_as_printed(p: &Parameters) -> Polynomials {
    let Parameters {
        eps,
        rho,
        beta,
        lambda,
        cz,
        ctheta,
        cphi,
        ..
    } = *p;
    let e = eps / (1.0 - eps);
    let s = stability_factor(p);
    let r2 = rho * rho;
    let n_z = vec![
        r2,
        ctheta + r2 * cphi + e * cphi * (1.0 - beta).powi(2),
        s + cphi * ctheta + lambda * (r2 + e * beta * beta) - e * cphi * (1.0 - beta),
        cphi * s + lambda * ctheta,
        lambda * s,
    ];
    let n_theta = vec![
        1.0,
        cz + cphi / (1.0 - eps),
        lambda / (1.0 - eps) + cz * cphi,
        lambda * cz,
    ];
    let d = vec![
        r2,
        ctheta + r2 * (cz + cphi / (1.0 - eps)) - e * cphi * beta * (1.0 - beta),
        s + (r2 + e * beta * beta) * (lambda + cz * cphi) + ctheta * (cz + cphi / (1.0 - eps))
            - e * cphi * beta * cz,
        (cz + cphi / (1.0 - eps)) * s
            + lambda * cz * (r2 + e * beta * beta)
            + ctheta * (lambda / (1.0 - eps) + cz * cphi),
        (lambda / (1.0 - eps) + cz * cphi) * s + lambda * cz * (ctheta - e * cphi * beta),
        lambda * cz * s,
    ];
    Polynomials { n_z, n_theta, d }
}

/// Eqs. (27)–(29) corrected (`docs/paper-notes.md`): the print with its four misprints
/// ([`MISPRINTS`]) replaced by the coefficients solved from (22), (24), (25).
pub fn transfer_functions_corrected(p: &Parameters) -> Polynomials {
    let Parameters {
        eps,
        rho,
        beta,
        lambda,
        cz,
        ctheta,
        cphi,
        ..
    } = *p;
    let e = eps / (1.0 - eps);
    let s = stability_factor(p);
    let r2 = rho * rho;
    let Polynomials {
        mut n_z,
        n_theta,
        mut d,
    } = transfer_functions_as_printed(p);
    n_z[1] = ctheta + r2 * cphi - e * cphi * beta * (1.0 - beta);
    n_z[2] = s + cphi * ctheta + lambda * (r2 + e * beta * beta);
    d[2] = s
        + lambda * (r2 + eps * beta * beta) / (1.0 - eps)
        + cz * cphi * (r2 + e * beta * beta)
        + ctheta * (cz + cphi / (1.0 - eps))
        - e * cphi * beta * cz;
    d[4] = (lambda / (1.0 - eps) + cz * cphi) * s + lambda * cz * ctheta;
    Polynomials { n_z, n_theta, d }
}

/// A coefficient of (27)–(29) printed wrongly: which one, as printed, and as it is (E = ε/(1 − ε),
/// S of eq. (20)).
pub struct Misprint {
    pub polynomial: &'static str,
    pub power: usize,
    pub printed: &'static str,
    pub correct: &'static str,
}

/// The four misprints of (27) and (29), as [`transfer_functions_corrected`] corrects them.
pub const MISPRINTS: [Misprint; 4] = [
    Misprint {
        polynomial: "N_z (27)",
        power: 3,
        printed: "c_θ + ρ²c_φ + E c_φ(1 − β)²",
        correct: "c_θ + ρ²c_φ − E c_φ β(1 − β)",
    },
    Misprint {
        polynomial: "N_z (27)",
        power: 2,
        printed: "S + c_φc_θ + λ(ρ² + Eβ²) − E c_φ(1 − β)",
        correct: "S + c_φc_θ + λ(ρ² + Eβ²)",
    },
    Misprint {
        polynomial: "D (29)",
        power: 3,
        printed: "S + (ρ² + Eβ²)(λ + c_z c_φ) + c_θ(c_z + c_φ/(1 − ε)) − E c_φβ c_z",
        correct: "S + λ(ρ² + εβ²)/(1 − ε) + c_z c_φ(ρ² + Eβ²) + c_θ(c_z + c_φ/(1 − ε)) − E c_φβ c_z",
    },
    Misprint {
        polynomial: "D (29)",
        power: 1,
        printed: "(λ/(1 − ε) + c_z c_φ)S + λc_z(c_θ − E c_φβ)",
        correct: "(λ/(1 − ε) + c_z c_φ)S + λc_z c_θ",
    },
];

/// The pitch angle of the tumbled steady state past the pitchfork (φ* = −θ*), from the static
/// balance of the paper's eqs. (16)–(19) with (21): the root of sin θ/θ = k̄(1 − ε)/(ελβ) in
/// (0, π). None where that ratio is not in (0, 1) (no tumbled state).
pub fn tumbled_pitch(eps: f64, kbar: f64, lambda: f64, beta: f64) -> Option<f64> {
    let target = kbar * (1.0 - eps) / (eps * lambda * beta);
    if !(target > 0.0 && target < 1.0) {
        return None;
    }
    // sin θ/θ falls from 1 to 0 over (0, π): one root, bracketed.
    let g = |t: f64| t.sin() / t - target;
    let (lo, hi) = (1e-9, std::f64::consts::PI);
    bifurcation::roots::illinois((lo, g(lo)), (hi, g(hi)), 1e-15, |t| Some((g(t), t)))
}
