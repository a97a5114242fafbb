//! Spec text for families of models that are tedious to type: a vehicle carrying N pendulum
//! slosh modes. The output is an ordinary spec, to be saved in `models/` (where it becomes a
//! model like any other) or fed to the generator directly, as the scaling benchmark does.
//!
//! `cargo run -q -p slosh-templates -- modes 4 > crates/slosh-model/models/slosh_vehicle_4modes.toml`

use std::fmt::Write as _;

/// The spec of a rigid vehicle in planar flight carrying `modes` pendulum slosh modes, the
/// paper's model (Nickkawde, Harish, Ananthkrishnan) generalized: pendulum i has its mass
/// m_i, length l_i, hinge distance b_i and damping c_phi_i, all in the vehicle plane, its
/// damping entering as the paper's does (on the pendulum and on the pitch equations). The
/// default parameterization is non-dimensional as the paper's: the first pendulum length is
/// the unit of length, the total mass the unit of mass, and the axial force is the trim
/// F̄x = λ/(1 − Σεᵢ). The model is named `slosh_vehicle_{modes}modes`.
pub fn slosh_modes(modes: usize) -> String {
    assert!(modes >= 1, "a slosh-modes spec needs at least one mode");
    let n = modes;
    let all = |f: &dyn Fn(usize) -> String, sep: &str| (1..=n).map(f).collect::<Vec<_>>().join(sep);
    // Defaults: the paper's pendulum first, then lighter and shorter ones (higher modes).
    let eps = |i: usize| if i == 1 { 0.3 } else { 0.1 / (i * i) as f64 };
    let ell = |i: usize| 1.0 / i as f64;
    let beta = |i: usize| 1.5 - 0.1 * (i - 1) as f64;
    let total_mass = 1000.0;
    let (l1, g) = (0.5, 9.8);
    let m0 = total_mass * (1.0 - (1..=n).map(eps).sum::<f64>());
    let vehicle = format!("1 - {}", all(&|i| format!("eps{i}"), " - "));
    let number = |x: f64| {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0');
        if s.ends_with('.') {
            format!("{s}0")
        } else {
            s.to_string()
        }
    };

    let mut s = String::new();
    let _ = writeln!(
        s,
        "# A rigid vehicle in planar flight (axial x, transverse z, pitch theta) carrying {n} slosh\n\
         # mode{plural} modelled as pendulums (phi1{more}), the model of Nickkawde, Harish and\n\
         # Ananthkrishnan with more modes. Written by `slosh-templates modes {n}`.\n",
        plural = if n == 1 { "" } else { "s" },
        more = if n == 1 {
            String::new()
        } else {
            format!(" ... phi{n}")
        },
    );
    let _ = writeln!(
        s,
        "[model]\ndoc = \"Rigid vehicle in planar flight with {n} pendulum slosh mode{}.\"\n\
         default = \"nondimensional\"\nbase = \"dimensional\"\n",
        if n == 1 { "" } else { "s" }
    );
    s.push_str("[coordinates]\n");
    s.push_str("z = { doc = \"transverse displacement of the vehicle centre of mass\", unit = \"m\", ignorable = true }\n");
    s.push_str("x = { doc = \"axial displacement of the vehicle centre of mass\", unit = \"m\", ignorable = true }\n");
    s.push_str("theta = { doc = \"pitch angle of the vehicle\", unit = \"rad\" }\n");
    for i in 1..=n {
        let _ = writeln!(
            s,
            "phi{i} = {{ doc = \"angle of slosh pendulum {i} from the vehicle axis\", unit = \"rad\" }}"
        );
    }

    s.push_str("\n[parameters]\n");
    let _ = writeln!(
        s,
        "m0 = {{ doc = \"mass of the rigid vehicle (with the non-sloshing liquid)\", unit = \"kg\", default = {}, range = \"(0, inf)\" }}",
        number(m0)
    );
    for i in 1..=n {
        let _ = writeln!(
            s,
            "m{i} = {{ doc = \"mass of slosh pendulum {i}\", unit = \"kg\", default = {}, range = \"(0, inf)\" }}",
            number(total_mass * eps(i))
        );
    }
    s.push_str("R = { doc = \"radius of gyration of the rigid vehicle about its centre of mass\", unit = \"m\", default = 0.55, range = \"(0, inf)\" }\n");
    for i in 1..=n {
        let _ = writeln!(
            s,
            "l{i} = {{ doc = \"length of slosh pendulum {i}\", unit = \"m\", default = {}, range = \"(0, inf)\" }}",
            number(l1 * ell(i))
        );
    }
    for i in 1..=n {
        let _ = writeln!(
            s,
            "b{i} = {{ doc = \"distance of the hinge of pendulum {i} above the vehicle centre of mass\", unit = \"m\", default = {} }}",
            number(l1 * beta(i))
        );
    }
    let _ = writeln!(
        s,
        "k = {{ doc = \"pitch stiffness\", unit = \"N m/rad\", default = {} }}",
        number(10.0 * m0 * l1 * l1)
    );
    let _ = writeln!(
        s,
        "g = {{ doc = \"acceleration due to gravity\", unit = \"m/s^2\", default = {g}, range = \"[0, inf)\" }}"
    );
    for (name, what, unit, value) in [
        ("c_z", "damping of the transverse motion", "N s/m", 0.1 * m0),
        ("c_x", "damping of the axial motion", "N s/m", 0.1 * m0),
        (
            "c_theta",
            "damping of the pitch motion",
            "N m s/rad",
            0.1 * m0 * l1 * l1,
        ),
    ] {
        let _ = writeln!(
            s,
            "{name} = {{ doc = \"{what}\", unit = \"{unit}\", default = {}, range = \"[0, inf)\" }}",
            number(value)
        );
    }
    for i in 1..=n {
        let _ = writeln!(
            s,
            "c_phi{i} = {{ doc = \"damping of slosh pendulum {i}\", unit = \"N m s/rad\", default = {}, range = \"[0, inf)\" }}",
            number(0.1 * total_mass * eps(i) * (l1 * ell(i)).powi(2))
        );
    }
    s.push_str(
        "F_z = { doc = \"transverse control force\", input = true, unit = \"N\", default = 0.0 }\n",
    );
    let _ = writeln!(
        s,
        "F_x = {{ doc = \"axial control force (thrust)\", input = true, unit = \"N\", default = {} }}",
        number(total_mass * g)
    );
    s.push_str(
        "M = { doc = \"pitching moment about the vehicle centre of mass\", input = true, unit = \"N m\", default = 0.0 }\n",
    );

    s.push_str("\n[definitions]\n# Positions of the pendulum masses, as eq. (1) of the paper.\n");
    for i in 1..=n {
        let _ = writeln!(
            s,
            "x_p{i} = \"x + b{i}*theta.cos() - l{i}*(theta + phi{i}).cos()\"\n\
             z_p{i} = \"z - b{i}*theta.sin() + l{i}*(theta + phi{i}).sin()\""
        );
    }
    let _ = writeln!(
        s,
        "\n[energy]\nT = \"0.5*m0*(dt(x).powi(2) + dt(z).powi(2)) + 0.5*m0*R.powi(2)*dt(theta).powi(2) + {}\"\n\
         V = \"m0*g*x + {} + 0.5*k*theta.powi(2)\"",
        all(
            &|i| format!("0.5*m{i}*(dt(x_p{i}).powi(2) + dt(z_p{i}).powi(2))"),
            " + "
        ),
        all(&|i| format!("m{i}*g*x_p{i}"), " + "),
    );
    let _ = writeln!(
        s,
        "\n[forces]\n# As the paper's eqs. (5)-(8): each slosh damper also acts on the pitch equation.\n\
         z = \"F_z - c_z*dt(z)\"\nx = \"F_x - c_x*dt(x)\"\ntheta = \"M - c_theta*dt(theta) - {}\"",
        all(&|i| format!("c_phi{i}*dt(phi{i})"), " - ")
    );
    for i in 1..=n {
        let _ = writeln!(s, "phi{i} = \"-c_phi{i}*dt(phi{i})\"");
    }

    let _ = writeln!(
        s,
        "\n# Non-dimensional as the paper's eqs. (9)-(17): the first pendulum length is the unit of\n\
         # length and the total mass the unit of mass; the axial force is the trim (21).\n\
         [parameterizations.nondimensional]\n\
         doc = \"Non-dimensional parameters as the paper's, with the axial force at the trim.\"\n\n\
         [parameterizations.nondimensional.parameters]"
    );
    for i in 1..=n {
        let _ = writeln!(
            s,
            "eps{i} = {{ doc = \"mass fraction of slosh pendulum {i}, m{i}/(m0 + m1 + ...)\", default = {}, range = \"[0, 1)\" }}",
            number(eps(i))
        );
    }
    s.push_str("rho = { doc = \"non-dimensional radius of gyration R/l1\", default = 1.1, range = \"(0, inf)\" }\n");
    for i in 1..=n {
        let _ = writeln!(
            s,
            "beta{i} = {{ doc = \"non-dimensional hinge distance b{i}/l1\", default = {} }}",
            number(beta(i))
        );
    }
    for i in 2..=n {
        let _ = writeln!(
            s,
            "ell{i} = {{ doc = \"length of pendulum {i} relative to the first, l{i}/l1\", default = {}, range = \"(0, inf)\" }}",
            number(ell(i))
        );
    }
    s.push_str(
        "kbar = { doc = \"pitch stiffness k/(m0 l1^2)\", unit = \"1/s^2\", default = 10.0 }\n\
         lambda = { doc = \"slosh frequency parameter g/l1\", unit = \"1/s^2\", default = 19.6, range = \"[0, inf)\" }\n\
         cz = { doc = \"transverse damping c_z/m0\", unit = \"1/s\", default = 0.1, range = \"[0, inf)\" }\n\
         cx = { doc = \"axial damping c_x/m0\", unit = \"1/s\", default = 0.1, range = \"[0, inf)\" }\n\
         ctheta = { doc = \"pitch damping c_theta/(m0 l1^2)\", unit = \"1/s\", default = 0.1, range = \"[0, inf)\" }\n",
    );
    for i in 1..=n {
        let _ = writeln!(
            s,
            "cphi{i} = {{ doc = \"damping of slosh pendulum {i}, c_phi{i}/(m{i} l{i}^2)\", unit = \"1/s\", default = 0.1, range = \"[0, inf)\" }}"
        );
    }
    s.push_str(
        "Fz = { doc = \"transverse force F_z/(m0 l1)\", input = true, unit = \"1/s^2\", default = 0.0 }\n\
         Mbar = { doc = \"pitching moment M/(m0 l1^2)\", input = true, unit = \"1/s^2\", default = 0.0 }\n",
    );
    let _ = writeln!(
        s,
        "\n[parameterizations.nondimensional.derived]\n\
         Fx = {{ doc = \"axial force F_x/(m0 l1) at the trim, which balances gravity\", unit = \"1/s^2\", value = \"lambda/({vehicle})\" }}\n\
         S = {{ doc = \"static stability factor, eq. (20) for {n} mode{}: the trivial equilibrium is statically unstable where it is negative\", unit = \"1/s^2\", value = \"kbar - lambda*({})/({vehicle})\" }}",
        if n == 1 { "" } else { "s" },
        all(&|i| format!("eps{i}*beta{i}"), " + "),
    );
    let _ = writeln!(
        s,
        "\n[parameterizations.nondimensional.map]\nm0 = \"{vehicle}\""
    );
    for i in 1..=n {
        let _ = writeln!(s, "m{i} = \"eps{i}\"");
    }
    s.push_str("R = \"rho\"\nl1 = \"1\"\n");
    for i in 2..=n {
        let _ = writeln!(s, "l{i} = \"ell{i}\"");
    }
    for i in 1..=n {
        let _ = writeln!(s, "b{i} = \"beta{i}\"");
    }
    let _ = writeln!(
        s,
        "k = \"kbar*({vehicle})\"\ng = \"lambda\"\nc_z = \"cz*({vehicle})\"\nc_x = \"cx*({vehicle})\"\n\
         c_theta = \"ctheta*({vehicle})\""
    );
    for i in 1..=n {
        let length = if i == 1 {
            String::new()
        } else {
            format!("*ell{i}.powi(2)")
        };
        let _ = writeln!(s, "c_phi{i} = \"cphi{i}*eps{i}{length}\"");
    }
    let _ = writeln!(
        s,
        "F_z = \"Fz*({vehicle})\"\nF_x = \"Fx*({vehicle})\"\nM = \"Mbar*({vehicle})\""
    );

    let masses = format!("m0 + {}", all(&|i| format!("m{i}"), " + "));
    s.push_str("\n[parameterizations.nondimensional.from_base]\n");
    for i in 1..=n {
        let _ = writeln!(s, "eps{i} = \"m{i}/({masses})\"");
    }
    s.push_str("rho = \"R/l1\"\n");
    for i in 1..=n {
        let _ = writeln!(s, "beta{i} = \"b{i}/l1\"");
    }
    for i in 2..=n {
        let _ = writeln!(s, "ell{i} = \"l{i}/l1\"");
    }
    s.push_str(
        "kbar = \"k/(m0*l1.powi(2))\"\nlambda = \"g/l1\"\ncz = \"c_z/m0\"\ncx = \"c_x/m0\"\n\
         ctheta = \"c_theta/(m0*l1.powi(2))\"\n",
    );
    for i in 1..=n {
        let _ = writeln!(s, "cphi{i} = \"c_phi{i}/(m{i}*l{i}.powi(2))\"");
    }
    s.push_str("Fz = \"F_z/(m0*l1)\"\nMbar = \"M/(m0*l1.powi(2))\"\n");

    s.push_str(
        "\n[parameterizations.nondimensional.scale]\n\
         # Each pendulum equation divided by its mass fraction stays regular as it goes to zero.\n",
    );
    for i in 1..=n {
        let _ = writeln!(s, "phi{i} = \"1/eps{i}\"");
    }
    s.push_str(UNITS);
    s
}

/// The coordinates of the non-dimensional set: lengths in units of the first pendulum's.
const UNITS: &str = "\n[parameterizations.nondimensional.units]\n\
# Lengths in units of l1: h_z = z/l1 and h_x = x/l1 are dimensionless.\n\
z = \"\"\nx = \"\"\n";
