//! The generated `slosh_vehicle` models against the equations of motion as printed in the
//! paper (Nickkawde, Harish, Ananthkrishnan, coupled slosh–vehicle dynamics): eqs. (5)–(8)
//! in dimensional form and (12)–(15) in non-dimensional form, re-typed here by hand from the
//! paper and independent of the spec and of the generated code.
//!
//! Coordinates are q = [z, x, theta, phi] (for the non-dimensional model z and x stand for
//! h_z = z/l and h_x = x/l, eq. (9)). Each equation is written as a list of its terms, LHS
//! terms with their sign and RHS terms negated, so that the residual LHS − RHS is their sum
//! and the sum of their absolute values is the scale the residual is measured against.

use slosh_model::{Model, find};
use slosh_suite::{Rng, Worst, max_abs, relative_error, residual_and_scale};

/// Relative tolerance for quantities that must agree up to rounding.
const TIGHT: f64 = 1e-12;
/// Number of random points per test.
const POINTS: usize = 200;

const DIM_NAMES: [&str; 14] = [
    "m0", "m", "R", "l", "b", "k", "g", "c_z", "c_x", "c_theta", "c_phi", "F_z", "F_x", "M",
];
const ND_NAMES: [&str; 11] = [
    "eps", "rho", "beta", "kbar", "lambda", "cz", "cx", "ctheta", "cphi", "Fz", "Mbar",
];

/// Dimensional parameters of eqs. (1)–(8).
#[derive(Debug, Clone, Copy)]
struct Dim {
    m0: f64,
    m: f64,
    r: f64,
    l: f64,
    b: f64,
    k: f64,
    g: f64,
    c_z: f64,
    c_x: f64,
    c_theta: f64,
    c_phi: f64,
    f_z: f64,
    f_x: f64,
    moment: f64,
}

impl Dim {
    fn to_vec(self) -> Vec<f64> {
        vec![
            self.m0,
            self.m,
            self.r,
            self.l,
            self.b,
            self.k,
            self.g,
            self.c_z,
            self.c_x,
            self.c_theta,
            self.c_phi,
            self.f_z,
            self.f_x,
            self.moment,
        ]
    }

    fn random(rng: &mut Rng) -> Dim {
        Dim {
            m0: rng.uniform(10.0, 2000.0),
            // m = 0 is allowed but makes eq. (8) vanish identically (singular mass matrix).
            m: rng.uniform(1.0, 1000.0),
            r: rng.uniform(0.1, 2.0),
            l: rng.uniform(0.1, 2.0),
            b: rng.uniform(-2.0, 2.0),
            k: rng.uniform(-2000.0, 5000.0),
            g: rng.uniform(0.0, 20.0),
            c_z: rng.uniform(0.0, 200.0),
            c_x: rng.uniform(0.0, 200.0),
            c_theta: rng.uniform(0.0, 50.0),
            c_phi: rng.uniform(0.0, 50.0),
            f_z: rng.uniform(-5000.0, 5000.0),
            f_x: rng.uniform(0.0, 20000.0),
            moment: rng.uniform(-2000.0, 2000.0),
        }
    }
}

/// Non-dimensional parameters of eqs. (12)–(17); F̄_x is the trim (21).
#[derive(Debug, Clone, Copy)]
struct Nd {
    eps: f64,
    rho: f64,
    beta: f64,
    kbar: f64,
    lambda: f64,
    cz: f64,
    cx: f64,
    ctheta: f64,
    cphi: f64,
    fz: f64,
    mbar: f64,
}

impl Nd {
    /// F̄_x at the trim, eq. (21).
    fn fx(&self) -> f64 {
        self.lambda / (1.0 - self.eps)
    }

    fn to_vec(self) -> Vec<f64> {
        vec![
            self.eps,
            self.rho,
            self.beta,
            self.kbar,
            self.lambda,
            self.cz,
            self.cx,
            self.ctheta,
            self.cphi,
            self.fz,
            self.mbar,
        ]
    }

    fn random(rng: &mut Rng) -> Nd {
        Nd {
            eps: rng.uniform(0.01, 0.9),
            rho: rng.uniform(0.3, 3.0),
            beta: rng.uniform(-3.0, 3.0),
            kbar: rng.uniform(-20.0, 40.0),
            lambda: rng.uniform(0.0, 40.0),
            cz: rng.uniform(0.0, 2.0),
            cx: rng.uniform(0.0, 2.0),
            ctheta: rng.uniform(0.0, 2.0),
            cphi: rng.uniform(0.0, 2.0),
            fz: rng.uniform(-20.0, 20.0),
            mbar: rng.uniform(-20.0, 20.0),
        }
    }

    /// Dimensional parameters for a total mass `mass` = m0 + m and pendulum length `l`,
    /// inverting eqs. (10), (11), (16), (17) with F̄_x from (21).
    fn dimensional(&self, mass: f64, l: f64) -> Dim {
        let m = self.eps * mass;
        let m0 = (1.0 - self.eps) * mass;
        Dim {
            m0,
            m,
            r: self.rho * l,
            l,
            b: self.beta * l,
            k: self.kbar * m0 * l * l,
            g: self.lambda * l,
            c_z: self.cz * m0,
            c_x: self.cx * m0,
            c_theta: self.ctheta * m0 * l * l,
            c_phi: self.cphi * m * l * l,
            f_z: self.fz * m0 * l,
            f_x: self.fx() * m0 * l,
            moment: self.mbar * m0 * l * l,
        }
    }
}

/// A random full configuration: positions (ignorable ones too) and velocities.
fn random_state(rng: &mut Rng) -> ([f64; 4], [f64; 4]) {
    let q = [
        rng.uniform(-10.0, 10.0),
        rng.uniform(-10.0, 10.0),
        rng.uniform(-1.5, 1.5),
        rng.uniform(-1.5, 1.5),
    ];
    let v = [
        rng.uniform(-2.0, 2.0),
        rng.uniform(-2.0, 2.0),
        rng.uniform(-2.0, 2.0),
        rng.uniform(-2.0, 2.0),
    ];
    (q, v)
}

/// The terms of eqs. (5)–(8), LHS − RHS.
fn dim_residual_terms(q: &[f64; 4], qd: &[f64; 4], qdd: &[f64; 4], d: &Dim) -> [Vec<f64>; 4] {
    let Dim {
        m0,
        m,
        r,
        l,
        b,
        k,
        g,
        c_z,
        c_x,
        c_theta,
        c_phi,
        f_z,
        f_x,
        moment,
    } = *d;
    let (th, ph) = (q[2], q[3]);
    let [zd, xd, thd, phd] = *qd;
    let [zdd, xdd, thdd, phdd] = *qdd;
    let s = th + ph;
    // Eq. (5).
    let e5 = vec![
        (m + m0) * zdd,
        m * thdd * (-b * th.cos() + l * s.cos()),
        m * l * phdd * s.cos(),
        m * b * thd * thd * th.sin(),
        -m * l * (thd + phd).powi(2) * s.sin(),
        -f_z,
        c_z * zd,
    ];
    // Eq. (6).
    let e6 = vec![
        (m + m0) * xdd,
        m * thdd * (-b * th.sin() + l * s.sin()),
        m * l * phdd * s.sin(),
        -m * b * thd * thd * th.cos(),
        m * l * (thd + phd).powi(2) * s.cos(),
        m0 * g,
        m * g,
        -f_x,
        c_x * xd,
    ];
    // Eq. (7), with Q_theta = M - c_theta theta_dot - c_phi phi_dot as printed.
    let e7 = vec![
        m0 * r * r * thdd,
        m * zdd * (-b * th.cos() + l * s.cos()),
        m * xdd * (-b * th.sin() + l * s.sin()),
        m * thdd * (b * b + l * l - 2.0 * b * l * ph.cos()),
        m * phdd * (l * l - b * l * ph.cos()),
        2.0 * m * b * l * thd * phd * ph.sin(),
        -m * g * b * th.sin(),
        m * g * l * s.sin(),
        m * b * l * phd * phd * ph.sin(),
        k * th,
        -moment,
        c_theta * thd,
        c_phi * phd,
    ];
    // Eq. (8).
    let e8 = vec![
        m * l * l * phdd,
        m * l * zdd * s.cos(),
        m * l * xdd * s.sin(),
        m * l * thdd * (l - b * ph.cos()),
        -m * b * l * thd * thd * ph.sin(),
        m * g * l * s.sin(),
        c_phi * phd,
    ];
    [e5, e6, e7, e8]
}

/// The terms of eqs. (12)–(15), LHS − RHS; q holds [h_z, h_x, theta, phi].
fn nd_residual_terms(q: &[f64; 4], qd: &[f64; 4], qdd: &[f64; 4], n: &Nd) -> [Vec<f64>; 4] {
    let Nd {
        eps,
        rho,
        beta,
        kbar,
        lambda,
        cz,
        cx,
        ctheta,
        cphi,
        fz,
        mbar,
    } = *n;
    let fx = n.fx();
    let (th, ph) = (q[2], q[3]);
    let [hzd, hxd, thd, phd] = *qd;
    let [hzdd, hxdd, thdd, phdd] = *qdd;
    let s = th + ph;
    // Eq. (12).
    let e12 = vec![
        hzdd,
        eps * thdd * (s.cos() - beta * th.cos()),
        eps * phdd * s.cos(),
        eps * beta * thd * thd * th.sin(),
        -eps * (thd + phd).powi(2) * s.sin(),
        cz * (1.0 - eps) * hzd,
        -fz * (1.0 - eps),
    ];
    // Eq. (13).
    let e13 = vec![
        hxdd,
        eps * thdd * (s.sin() - beta * th.sin()),
        eps * phdd * s.sin(),
        -eps * beta * thd * thd * th.cos(),
        eps * (thd + phd).powi(2) * s.cos(),
        lambda,
        cx * (1.0 - eps) * hxd,
        -fx * (1.0 - eps),
    ];
    // Eq. (14).
    let e14 = vec![
        thdd * (rho * rho * (1.0 - eps) + eps * beta * beta + eps - 2.0 * eps * beta * ph.cos()),
        eps * phdd * (1.0 - beta * ph.cos()),
        eps * hzdd * (s.cos() - beta * th.cos()),
        eps * hxdd * (s.sin() - beta * th.sin()),
        eps * beta * phd * phd * ph.sin(),
        2.0 * eps * beta * thd * phd * ph.sin(),
        -eps * lambda * beta * th.sin(),
        eps * lambda * s.sin(),
        kbar * (1.0 - eps) * th,
        ctheta * (1.0 - eps) * thd,
        eps * cphi * phd,
        -mbar * (1.0 - eps),
    ];
    // Eq. (15).
    let e15 = vec![
        phdd,
        thdd * (1.0 - beta * ph.cos()),
        hzdd * s.cos(),
        hxdd * s.sin(),
        -beta * thd * thd * ph.sin(),
        lambda * s.sin(),
        cphi * phd,
    ];
    [e12, e13, e14, e15]
}

/// The mass matrix of eqs. (5)–(8) (coefficients of [z̈, ẍ, θ̈, φ̈]) and the terms of the
/// forcing (RHS minus the LHS terms free of accelerations), typed separately from the
/// residuals above.
fn dim_mass_forcing(q: &[f64; 4], qd: &[f64; 4], d: &Dim) -> ([[f64; 4]; 4], [Vec<f64>; 4]) {
    let Dim {
        m0,
        m,
        r,
        l,
        b,
        k,
        g,
        c_z,
        c_x,
        c_theta,
        c_phi,
        f_z,
        f_x,
        moment,
    } = *d;
    let (th, ph) = (q[2], q[3]);
    let [zd, xd, thd, phd] = *qd;
    let (cs, ss) = ((th + ph).cos(), (th + ph).sin());
    let az = -b * th.cos() + l * cs;
    let ax = -b * th.sin() + l * ss;
    let w2 = (thd + phd).powi(2);
    let mass = [
        [m + m0, 0.0, m * az, m * l * cs],
        [0.0, m + m0, m * ax, m * l * ss],
        [
            m * az,
            m * ax,
            m0 * r * r + m * (b * b + l * l - 2.0 * b * l * ph.cos()),
            m * (l * l - b * l * ph.cos()),
        ],
        [
            m * l * cs,
            m * l * ss,
            m * l * (l - b * ph.cos()),
            m * l * l,
        ],
    ];
    let forcing = [
        vec![
            f_z,
            -c_z * zd,
            -m * b * thd * thd * th.sin(),
            m * l * w2 * ss,
        ],
        vec![
            f_x,
            -c_x * xd,
            m * b * thd * thd * th.cos(),
            -m * l * w2 * cs,
            -m0 * g,
            -m * g,
        ],
        vec![
            moment,
            -c_theta * thd,
            -c_phi * phd,
            -2.0 * m * b * l * thd * phd * ph.sin(),
            m * g * b * th.sin(),
            -m * g * l * ss,
            -m * b * l * phd * phd * ph.sin(),
            -k * th,
        ],
        vec![
            -c_phi * phd,
            m * b * l * thd * thd * ph.sin(),
            -m * g * l * ss,
        ],
    ];
    (mass, forcing)
}

/// The mass matrix and forcing terms of eqs. (12)–(15).
fn nd_mass_forcing(q: &[f64; 4], qd: &[f64; 4], n: &Nd) -> ([[f64; 4]; 4], [Vec<f64>; 4]) {
    let Nd {
        eps,
        rho,
        beta,
        kbar,
        lambda,
        cz,
        cx,
        ctheta,
        cphi,
        fz,
        mbar,
    } = *n;
    let fx = n.fx();
    let (th, ph) = (q[2], q[3]);
    let [hzd, hxd, thd, phd] = *qd;
    let (cs, ss) = ((th + ph).cos(), (th + ph).sin());
    let cz_coupling = cs - beta * th.cos();
    let cx_coupling = ss - beta * th.sin();
    let w2 = (thd + phd).powi(2);
    let e = 1.0 - eps;
    let mass = [
        [1.0, 0.0, eps * cz_coupling, eps * cs],
        [0.0, 1.0, eps * cx_coupling, eps * ss],
        [
            eps * cz_coupling,
            eps * cx_coupling,
            rho * rho * e + eps * beta * beta + eps - 2.0 * eps * beta * ph.cos(),
            eps * (1.0 - beta * ph.cos()),
        ],
        [cs, ss, 1.0 - beta * ph.cos(), 1.0],
    ];
    let forcing = [
        vec![
            -cz * e * hzd,
            fz * e,
            -eps * beta * thd * thd * th.sin(),
            eps * w2 * ss,
        ],
        vec![
            -cx * e * hxd,
            fx * e,
            eps * beta * thd * thd * th.cos(),
            -eps * w2 * cs,
            -lambda,
        ],
        vec![
            -ctheta * e * thd,
            -eps * cphi * phd,
            mbar * e,
            -eps * beta * phd * phd * ph.sin(),
            -2.0 * eps * beta * thd * phd * ph.sin(),
            eps * lambda * beta * th.sin(),
            -eps * lambda * ss,
            -kbar * e * th,
        ],
        vec![-cphi * phd, beta * thd * thd * ph.sin(), -lambda * ss],
    ];
    (mass, forcing)
}

fn dimensional() -> &'static dyn Model {
    find("slosh_vehicle.dimensional").expect("slosh_vehicle.dimensional is registered")
}

fn nondimensional() -> &'static dyn Model {
    find("slosh_vehicle").expect("slosh_vehicle is registered")
}

fn accelerations(model: &dyn Model, q: &[f64; 4], v: &[f64; 4], p: &[f64]) -> [f64; 4] {
    let a = model.accelerations(q, v, p).unwrap_or_else(|e| {
        panic!(
            "{}: accelerations at q={q:?} v={v:?} p={p:?}: {e}",
            model.info().name
        )
    });
    a.try_into().expect("four accelerations")
}

fn assert_parameters_allowed(model: &dyn Model, p: &[f64]) {
    model
        .info()
        .check_parameters(p)
        .unwrap_or_else(|e| panic!("{}: sampled parameters {p:?}: {e}", model.info().name));
}

/// Checks that the residual terms of each equation sum to zero relative to their size.
fn check_residuals(worst: &mut Worst, eqs: &[&str; 4], terms: &[Vec<f64>; 4], context: &str) {
    for (name, t) in eqs.iter().zip(terms) {
        let (r, scale) = residual_and_scale(t);
        worst.check(relative_error(r, 0.0, scale), TIGHT, || {
            format!("{name}: residual {r:e} of terms {t:?} ({context})")
        });
    }
}

#[test]
fn parameter_layout_matches_the_paper() {
    let dim = dimensional().info();
    let nd = nondimensional().info();
    assert_eq!(dim.parameter_names(), DIM_NAMES);
    assert_eq!(nd.parameter_names(), ND_NAMES);
    for info in [dim, nd] {
        let coordinates: Vec<&str> = info.coordinates.iter().map(|c| c.name).collect();
        assert_eq!(coordinates, ["z", "x", "theta", "phi"]);
        let ignorable: Vec<bool> = info.coordinates.iter().map(|c| c.ignorable).collect();
        assert_eq!(ignorable, [true, true, false, false]);
        assert_eq!(
            info.state_names,
            ["z_dot", "x_dot", "theta", "theta_dot", "phi", "phi_dot"]
        );
    }
    // Baseline values of Section 3.1.
    let baseline = [0.3, 1.1, 1.5, 10.0, 19.6, 0.1, 0.1, 0.1, 0.1, 0.0, 0.0];
    assert_eq!(nd.defaults(), baseline);
    // The derived trim force (21) and the static stability factor S (20).
    let names: Vec<&str> = nd.derived.iter().map(|d| d.name).collect();
    assert_eq!(names, ["Fx", "S"]);
    let mut rng = Rng::new(0x5EED_0001);
    for _ in 0..POINTS {
        let n = Nd::random(&mut rng);
        let derived = nondimensional().derived_parameters(&n.to_vec()).unwrap();
        let error = relative_error(derived[0], n.fx(), n.fx().abs().max(1e-300));
        assert!(
            error <= TIGHT,
            "Fx = {} but lambda/(1-eps) = {} for {n:?}",
            derived[0],
            n.fx()
        );
    }
}

#[test]
fn hand_typed_mass_and_forcing_agree_with_hand_typed_residuals() {
    // Guards the two transcriptions of the paper against each other: M q̈ − F must equal
    // LHS − RHS for any q̈.
    let mut rng = Rng::new(0x5EED_0002);
    let mut worst = Worst::default();
    for i in 0..POINTS {
        let (q, v) = random_state(&mut rng);
        let a = [
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
        ];
        let d = Dim::random(&mut rng);
        let n = Nd::random(&mut rng);
        let cases = [
            (
                dim_mass_forcing(&q, &v, &d),
                dim_residual_terms(&q, &v, &a, &d),
            ),
            (
                nd_mass_forcing(&q, &v, &n),
                nd_residual_terms(&q, &v, &a, &n),
            ),
        ];
        for (c, ((mass, forcing), residual)) in cases.iter().enumerate() {
            for row in 0..4 {
                let mut terms: Vec<f64> = (0..4).map(|j| mass[row][j] * a[j]).collect();
                terms.extend(forcing[row].iter().map(|f| -f));
                let (r1, s1) = residual_and_scale(&terms);
                let (r2, s2) = residual_and_scale(&residual[row]);
                worst.check(relative_error(r1, r2, s1.max(s2)), TIGHT, || {
                    format!("point {i}, case {c}, row {row}")
                });
            }
        }
    }
    worst.finish("hand-typed M, F vs hand-typed residuals");
}

#[test]
fn dimensional_accelerations_satisfy_eqs_5_to_8() {
    let model = dimensional();
    let mut rng = Rng::new(0x5EED_0003);
    let mut worst = Worst::default();
    for i in 0..POINTS {
        let (q, v) = random_state(&mut rng);
        let d = Dim::random(&mut rng);
        let p = d.to_vec();
        assert_parameters_allowed(model, &p);
        let a = accelerations(model, &q, &v, &p);
        let terms = dim_residual_terms(&q, &v, &a, &d);
        check_residuals(
            &mut worst,
            &["eq. (5)", "eq. (6)", "eq. (7)", "eq. (8)"],
            &terms,
            &format!("point {i}: q={q:?} v={v:?} a={a:?} {d:?}"),
        );
    }
    worst.finish("eqs. (5)-(8) at the model's accelerations");
}

#[test]
fn nondimensional_accelerations_satisfy_eqs_12_to_15() {
    let model = nondimensional();
    let mut rng = Rng::new(0x5EED_0004);
    let mut worst = Worst::default();
    for i in 0..POINTS {
        let (q, v) = random_state(&mut rng);
        let n = Nd::random(&mut rng);
        let p = n.to_vec();
        assert_parameters_allowed(model, &p);
        let a = accelerations(model, &q, &v, &p);
        let terms = nd_residual_terms(&q, &v, &a, &n);
        check_residuals(
            &mut worst,
            &["eq. (12)", "eq. (13)", "eq. (14)", "eq. (15)"],
            &terms,
            &format!("point {i}: q={q:?} v={v:?} a={a:?} {n:?}"),
        );
    }
    worst.finish("eqs. (12)-(15) at the model's accelerations");
}

/// Compares a model's M and F with hand-typed ones, after scaling the model's rows by
/// `row_scale` and its columns by `column_scale` (M_hand[i][j] = M[i][j] * row_scale[i] *
/// column_scale[j], F_hand[i] = F[i] * row_scale[i]).
#[allow(clippy::too_many_arguments)]
fn compare_mass_forcing(
    worst: &mut Worst,
    model: &dyn Model,
    q: &[f64; 4],
    v: &[f64; 4],
    p: &[f64],
    hand: &([[f64; 4]; 4], [Vec<f64>; 4]),
    row_scale: [f64; 4],
    column_scale: [f64; 4],
    context: &str,
) {
    let (mass, forcing) = model.mass_forcing(q, v, p).unwrap();
    let (hand_mass, hand_forcing) = hand;
    for i in 0..4 {
        let row_size = max_abs(&hand_mass[i]);
        for j in 0..4 {
            let got = mass[(i, j)] * row_scale[i] * column_scale[j];
            worst.check(
                relative_error(got, hand_mass[i][j], row_size),
                TIGHT,
                || {
                    format!(
                        "{}: M[{i}][{j}] = {got:e}, paper {:e} ({context})",
                        model.info().name,
                        hand_mass[i][j]
                    )
                },
            );
        }
        let (f, f_size) = residual_and_scale(&hand_forcing[i]);
        let got = forcing[i] * row_scale[i];
        // A forcing row can be identically zero only when all its terms are.
        let f_size = if f_size == 0.0 { 1e-300 } else { f_size };
        worst.check(relative_error(got, f, f_size), TIGHT, || {
            format!(
                "{}: F[{i}] = {got:e}, paper {f:e} from terms {:?} ({context})",
                model.info().name,
                hand_forcing[i]
            )
        });
    }
}

#[test]
fn dimensional_mass_and_forcing_are_eqs_5_to_8() {
    let model = dimensional();
    let mut rng = Rng::new(0x5EED_0005);
    let mut worst = Worst::default();
    for i in 0..POINTS {
        let (q, v) = random_state(&mut rng);
        let d = Dim::random(&mut rng);
        let p = d.to_vec();
        let hand = dim_mass_forcing(&q, &v, &d);
        compare_mass_forcing(
            &mut worst,
            model,
            &q,
            &v,
            &p,
            &hand,
            [1.0; 4],
            [1.0; 4],
            &format!("point {i}: q={q:?} v={v:?} {d:?}"),
        );
    }
    worst.finish("M, F of slosh_vehicle.dimensional vs eqs. (5)-(8)");
}

#[test]
fn nondimensional_rows_are_eqs_12_to_15() {
    let model = nondimensional();
    let mut rng = Rng::new(0x5EED_0006);
    let mut worst = Worst::default();
    for i in 0..POINTS {
        let (q, v) = random_state(&mut rng);
        let n = Nd::random(&mut rng);
        let p = n.to_vec();
        let context = format!("point {i}: q={q:?} v={v:?} {n:?}");
        // Directly against (12)-(15).
        let hand = nd_mass_forcing(&q, &v, &n);
        compare_mass_forcing(
            &mut worst, model, &q, &v, &p, &hand, [1.0; 4], [1.0; 4], &context,
        );
        // Against (5)-(8) at dimensional parameters of the same system: with z = l h_z,
        // x = l h_x (eq. (9)), the rows of (12)-(15) are (5)/((m+m0)l), (6)/((m+m0)l),
        // (7)/((m+m0)l^2) and (8)/(m l^2).
        let mass = rng.uniform(0.5, 5000.0);
        let l = rng.uniform(0.1, 3.0);
        let d = n.dimensional(mass, l);
        let qd = [l * q[0], l * q[1], q[2], q[3]];
        let vd = [l * v[0], l * v[1], v[2], v[3]];
        let hand = dim_mass_forcing(&qd, &vd, &d);
        let row_scale = [
            (d.m + d.m0) * l,
            (d.m + d.m0) * l,
            (d.m + d.m0) * l * l,
            d.m * l * l,
        ];
        compare_mass_forcing(
            &mut worst,
            model,
            &q,
            &v,
            &p,
            &hand,
            row_scale,
            [1.0 / l, 1.0 / l, 1.0, 1.0],
            &format!("{context}, total mass {mass}, l {l}"),
        );
    }
    worst.finish("M, F of slosh_vehicle vs eqs. (12)-(15) and scaled (5)-(8)");
}

#[test]
fn decoupled_limit_eps_zero() {
    // At eps = 0 exactly the phi row is eq. (8)/(m l^2) with m = 0: it must stay regular
    // (eq. (15)), and (12)-(14) must reduce to the vehicle without slosh.
    let model = nondimensional();
    let mut rng = Rng::new(0x5EED_0007);
    let mut worst = Worst::default();
    for i in 0..POINTS {
        let (q, v) = random_state(&mut rng);
        let n = Nd {
            eps: 0.0,
            ..Nd::random(&mut rng)
        };
        let p = n.to_vec();
        assert_parameters_allowed(model, &p);
        let context = format!("point {i}: q={q:?} v={v:?} {n:?}");
        let (mass, forcing) = model.mass_forcing(&q, &v, &p).unwrap();
        assert!(
            mass.iter().chain(&forcing).all(|x| x.is_finite()),
            "M or F not finite at eps = 0 ({context}): {mass} {forcing:?}"
        );
        let a = accelerations(model, &q, &v, &p);
        let terms = nd_residual_terms(&q, &v, &a, &n);
        check_residuals(
            &mut worst,
            &["eq. (12)", "eq. (13)", "eq. (14)", "eq. (15)"],
            &terms,
            &context,
        );
        // The vehicle with no slosh: h_z'' = Fz - cz h_z', h_x'' = Fx - lambda - cx h_x'
        // with Fx = lambda, rho^2 theta'' = Mbar - ctheta theta' - kbar theta.
        let vehicle = [
            vec![a[0], -n.fz, n.cz * v[0]],
            vec![a[1], n.cx * v[1]],
            vec![
                n.rho * n.rho * a[2],
                -n.mbar,
                n.ctheta * v[2],
                n.kbar * q[2],
            ],
        ];
        for (k, t) in vehicle.iter().enumerate() {
            let (r, s) = residual_and_scale(t);
            worst.check(relative_error(r, 0.0, s.max(1e-300)), TIGHT, || {
                format!("rigid vehicle equation {k}: terms {t:?} ({context})")
            });
        }
        let e = model.energies(&q, &v, &p).unwrap();
        assert!(
            e.kinetic.is_finite() && e.potential.is_finite() && e.total.is_finite(),
            "energies not finite at eps = 0 ({context}): {e:?}"
        );
        let y = [v[0], v[1], q[2], v[2], q[3], v[3]];
        let mut f = [0.0; 6];
        let mut jy = nalgebra::DMatrix::zeros(6, 6);
        let mut jp = nalgebra::DMatrix::zeros(6, 11);
        model
            .jacobians(&y, &p, &mut f, &mut jy, Some(&mut jp))
            .unwrap_or_else(|e| panic!("jacobians at eps = 0 ({context}): {e}"));
        assert!(
            jy.iter().chain(jp.iter()).all(|x| x.is_finite()),
            "Jacobians not finite at eps = 0 ({context})"
        );
    }
    worst.finish("decoupled limit eps = 0");
}

#[test]
fn nondimensional_model_matches_dimensional_via_eqs_9_to_17() {
    let (nd, dim) = (nondimensional(), dimensional());
    let mut rng = Rng::new(0x5EED_0008);
    let mut accel = Worst::default();
    let mut other = Worst::default();
    for i in 0..POINTS {
        let (q, v) = random_state(&mut rng);
        let n = Nd::random(&mut rng);
        let mass = rng.uniform(0.5, 5000.0);
        let l = rng.uniform(0.1, 3.0);
        let d = n.dimensional(mass, l);
        let (pn, pd) = (n.to_vec(), d.to_vec());
        assert_parameters_allowed(dim, &pd);
        let context = format!("point {i}: q={q:?} v={v:?} {n:?}, total mass {mass}, l {l}");
        // h = z/l, eq. (9): the dimensional state of the same motion.
        let qd = [l * q[0], l * q[1], q[2], q[3]];
        let vd = [l * v[0], l * v[1], v[2], v[3]];
        let an = accelerations(nd, &q, &v, &pn);
        let ad = accelerations(dim, &qd, &vd, &pd);
        let ad_in_nd = [ad[0] / l, ad[1] / l, ad[2], ad[3]];
        // All four are in 1/s^2; the two solves differ by rounding amplified by the
        // conditioning of the mass matrix (eps up to 0.9).
        let size = max_abs(&an).max(1.0);
        for k in 0..4 {
            accel.check(relative_error(ad_in_nd[k], an[k], size), 1e-10, || {
                format!(
                    "q̈[{k}]: dimensional {:e}, nondimensional {:e} ({context})",
                    ad_in_nd[k], an[k]
                )
            });
        }
        // Energies in units of (m0 + m) l^2, generalized forces by virtual work.
        let unit = mass * l * l;
        let (en, ed) = (
            nd.energies(&q, &v, &pn).unwrap(),
            dim.energies(&qd, &vd, &pd).unwrap(),
        );
        let e_size = en.kinetic.abs() + en.potential.abs();
        for (what, a, b) in [
            ("T", ed.kinetic / unit, en.kinetic),
            ("V", ed.potential / unit, en.potential),
            ("E", ed.total / unit, en.total),
        ] {
            other.check(relative_error(a, b, e_size), TIGHT, || {
                format!("{what}: dimensional {a:e}, nondimensional {b:e} ({context})")
            });
        }
        let (gn, gd) = (
            nd.generalized_forces(&q, &v, &pn).unwrap(),
            dim.generalized_forces(&qd, &vd, &pd).unwrap(),
        );
        let gd_in_nd = [
            gd[0] * l / unit,
            gd[1] * l / unit,
            gd[2] / unit,
            gd[3] / unit,
        ];
        let g_size = max_abs(&gn).max(1e-300);
        for k in 0..4 {
            other.check(relative_error(gd_in_nd[k], gn[k], g_size), TIGHT, || {
                format!(
                    "Q[{k}]: dimensional {:e}, nondimensional {:e} ({context})",
                    gd_in_nd[k], gn[k]
                )
            });
        }
    }
    accel.finish("accelerations, nondimensional vs dimensional");
    other.finish("energies and generalized forces, nondimensional vs dimensional");
}
