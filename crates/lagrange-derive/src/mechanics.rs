//! Euler–Lagrange equations of a spec, for each of its parameter sets (variants).
//!
//! With L(q, q̇, p) = T − V and generalized forces Q, the equations are M(q) q̈ = F(q, q̇) with
//! M = ∂²L/∂q̇∂q̇ᵀ and F = Q + ∂L/∂q − (∂²L/∂q̇∂qᵀ) q̇. For exact Jacobians of the first-order
//! system the generator also differentiates the residual R(q, q̇, q̈) = F − M q̈: at the
//! solution q̈ = M⁻¹F, ∂q̈/∂q = M⁻¹ ∂R/∂q, ∂q̈/∂q̇ = M⁻¹ ∂R/∂q̇ and ∂q̈/∂p = M⁻¹ ∂R/∂p, which
//! contains the (∂M/∂q)·q̈ and (∂M/∂p)·q̈ terms without forming M⁻¹ symbolically.

use crate::error::{Location, SpecError};
use crate::expr::{Exhaustion, ExprId, Graph, SymbolId};
use crate::parse::{Scope, parse_expression};
use crate::simplify::Simplifier;
use crate::spec::{Definition, Energy, LoadKind, Parameter, Source, Spec, closest};
use std::collections::HashMap;

/// The largest size of the equations a variant's code evaluates: the mass matrix and forcing,
/// and the Jacobians, each counted as [`Graph::size`] counts, a subexpression once per
/// generated function however often it is used there (the code computes it once). The code
/// has 10 to 17 bytes of Rust per unit: this is 1.2 to 2 MB, and rustc needs about 3 GB of
/// memory per MB (a 40-link pendulum, 185 000 units and 2.4 MB, took it 8 minutes and
/// 7.2 GB); the 12-mode template needs 16 000, the 300 nested calls of `tests/limits.rs`
/// about 94 000.
pub const MAX_EQUATIONS_SIZE: usize = 120_000;

/// The equations of one variant of a spec, as expressions in one graph.
#[derive(Clone)]
pub struct Equations {
    pub graph: Graph,
    /// Name of the model this variant is known by (`slosh_vehicle`, `slosh_vehicle.dimensional`).
    pub model_name: String,
    /// Name of the parameter set (`nondimensional`, `dimensional`).
    pub variant: String,
    pub doc: String,
    pub coordinates: Vec<CoordinateSymbols>,
    pub parameters: Vec<Parameter>,
    pub parameter_symbols: Vec<SymbolId>,
    /// Derived parameters with their values as expressions of the parameters.
    pub derived: Vec<(Definition, ExprId)>,
    /// M, row-major.
    pub mass: Vec<ExprId>,
    pub forcing: Vec<ExprId>,
    /// Q, one per coordinate (unscaled).
    pub generalized_forces: Vec<ExprId>,
    pub kinetic: Option<ExprId>,
    pub potential: Option<ExprId>,
    pub lagrangian: ExprId,
    /// The Jacobi integral Σ q̇ᵢ ∂L/∂q̇ᵢ − L (= T + V for natural systems).
    pub energy: ExprId,
    /// ∂R/∂q, ∂R/∂q̇ (row-major NQ × NQ) and ∂R/∂p (row-major NQ × NP).
    pub residual_q: Vec<ExprId>,
    pub residual_v: Vec<ExprId>,
    pub residual_p: Vec<ExprId>,
    /// Row scale factors, if the parameterization scales equations.
    pub row_scale: Vec<Option<String>>,
    /// The variant's parameters from the model's own (`base_symbols`), when the spec says how.
    pub from_base: Vec<ExprId>,
    pub base_symbols: Vec<SymbolId>,
}

/// The symbols that belong to one coordinate.
#[derive(Debug, Clone)]
pub struct CoordinateSymbols {
    pub name: String,
    pub doc: String,
    pub unit: String,
    pub ignorable: bool,
    pub position: SymbolId,
    pub velocity: SymbolId,
    pub acceleration: SymbolId,
}

impl Equations {
    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }

    /// Number of parameters.
    pub fn np(&self) -> usize {
        self.parameters.len()
    }

    /// Names of the first-order state: positions of the non-ignorable coordinates and all
    /// velocities, in coordinate order (`z_dot, x_dot, theta, theta_dot, phi, phi_dot`).
    pub fn state_names(&self) -> Vec<String> {
        let mut names = Vec::new();
        for c in &self.coordinates {
            if !c.ignorable {
                names.push(c.name.clone());
            }
            names.push(format!("{}_dot", c.name));
        }
        names
    }
}

/// What names mean in one kind of expression of the spec.
struct SpecScope<'a> {
    names: HashMap<String, ExprId>,
    /// Names that exist in the spec but may not be used here, with the reason.
    unavailable: HashMap<String, String>,
    positions: &'a [SymbolId],
    velocities: &'a [SymbolId],
    accelerations: &'a [SymbolId],
    /// Whether `dt()` is meaningful here (not in parameter expressions).
    allow_dt: bool,
}

impl Scope for SpecScope<'_> {
    fn resolve(
        &mut self,
        _graph: &mut Graph,
        name: &str,
    ) -> Result<ExprId, (String, Option<String>)> {
        if let Some(&e) = self.names.get(name) {
            return Ok(e);
        }
        if let Some(reason) = self.unavailable.get(name) {
            return Err((format!("`{name}` cannot be used here: {reason}"), None));
        }
        // Sorted, so that the suggestion does not depend on the hash map's order.
        let mut sorted: Vec<&str> = self.names.keys().map(String::as_str).collect();
        sorted.sort();
        let help = match closest(name, &sorted) {
            Some(c) => format!("did you mean `{c}`?"),
            None => format!("known names here: {}", sorted.join(", ")),
        };
        Err((format!("unknown symbol `{name}`"), Some(help)))
    }

    fn time_derivative(&mut self, graph: &mut Graph, e: ExprId) -> Result<ExprId, String> {
        if !self.allow_dt {
            return Err("`dt` cannot be used here: parameters do not depend on time".into());
        }
        let free = graph.free_symbols(&[e]);
        if let Some(s) = free
            .iter()
            .find(|s| self.velocities.contains(s) || self.accelerations.contains(s))
        {
            return Err(format!(
                "dt() of an expression that contains the velocity `{}` would need accelerations, which the equations may not contain",
                graph.symbol_name(*s)
            ));
        }
        let mut terms = Vec::new();
        for (q, v) in self.positions.iter().zip(self.velocities) {
            let dq = graph.diff(e, *q);
            if !graph.is_zero(dq) {
                let vel = graph.symbol_expr(*v);
                terms.push(graph.mul(dq, vel));
            }
        }
        Ok(graph.sum(&terms))
    }
}

/// The parameters a variant exposes and how the spec's own parameters map onto them.
struct VariantPlan<'a> {
    model_name: String,
    variant: String,
    doc: String,
    parameters: Vec<Parameter>,
    derived: &'a [Definition],
    /// Expression of each model parameter in terms of the variant's (None: the parameter itself).
    map: Option<&'a [(crate::spec::Name, Source)]>,
    scale: &'a [(crate::spec::Name, Source)],
    from_base: &'a [(crate::spec::Name, Source)],
    /// Coordinate units of this variant that differ from the spec's.
    units: &'a [(crate::spec::Name, String)],
}

/// Derives the equations of every variant of a spec: its own parameter set and each
/// parameterization. The variant named by `[model] default` takes the spec's name.
pub fn derive_all(spec: &Spec) -> Result<Vec<Equations>, SpecError> {
    let name_of = |variant: &str| {
        if spec.default.as_deref() == Some(variant)
            || (spec.default.is_none() && variant == spec.base)
        {
            spec.name.clone()
        } else {
            format!("{}.{variant}", spec.name)
        }
    };
    let mut plans = vec![VariantPlan {
        model_name: name_of(&spec.base),
        variant: spec.base.clone(),
        doc: spec.doc.clone(),
        parameters: spec.parameters.clone(),
        derived: &[],
        map: None,
        scale: &[],
        from_base: &[],
        units: &[],
    }];
    for p in &spec.parameterizations {
        plans.push(VariantPlan {
            model_name: name_of(&p.name.text),
            variant: p.name.text.clone(),
            doc: if p.doc.is_empty() {
                spec.doc.clone()
            } else {
                format!("{}\n\n{}", spec.doc, p.doc)
            },
            parameters: p.parameters.clone(),
            derived: &p.derived,
            map: Some(&p.map),
            scale: &p.scale,
            from_base: &p.from_base,
            units: &p.units,
        });
    }
    // The variants are independent: one thread each.
    crate::parallel_map(&plans, |plan| derive(spec, plan))
        .into_iter()
        .collect()
}

fn expr_error(spec: &Spec, source: &Source, e: crate::parse::ExprError) -> SpecError {
    let location = spec
        .source
        .location_in_string(source.quote_offset, e.line, e.column);
    let err = SpecError::new(location, e.message);
    match e.help {
        Some(h) => err.help(h),
        None => err,
    }
}

/// The places of the spec's expressions, by the origin their nodes carry in the graph (see
/// [`Graph::set_origin`]; origin 0 is the derivation's own), so that an error about growth
/// can point at the expression it came from.
#[derive(Default)]
struct Origins(Vec<Location>);

impl Origins {
    /// Parses one expression of the spec, its nodes labelled with its place.
    fn parse(
        &mut self,
        spec: &Spec,
        graph: &mut Graph,
        source: &Source,
        scope: &mut SpecScope,
    ) -> Result<ExprId, SpecError> {
        self.0.push(source.location.clone());
        graph.set_origin(self.0.len() as u32);
        let parsed =
            parse_expression(graph, &source.text, scope).map_err(|e| expr_error(spec, source, e));
        graph.set_origin(0);
        parsed
    }

    /// The place of the expression the nodes of `origin` came from, or `otherwise`.
    fn place(&self, origin: Option<u32>, otherwise: &Location) -> Location {
        origin
            .and_then(|o| self.0.get((o as usize).checked_sub(1)?))
            .unwrap_or(otherwise)
            .clone()
    }
}

/// Stops the derivation when a coefficient overflowed or the graph's budget ran out while
/// deriving `what`, pointing at the expression whose derivatives grew (or at `at`).
fn check_growth(
    spec: &Spec,
    graph: &Graph,
    origins: &Origins,
    what: &str,
    at: &Location,
) -> Result<(), SpecError> {
    if graph.overflowed() {
        return Err(SpecError::new(
            at.clone(),
            format!(
                "an exact coefficient outgrew 128-bit integers, or an integer exponent ±2³¹, while \
                 deriving {what} of `{}`",
                spec.name
            ),
        )
        .help(
            "write long or very large/small decimals as parameters instead of literals, and \
             powers as parameters or with fewer nested powi",
        ));
    }
    let Some(exhaustion) = graph.exhausted() else {
        return Ok(());
    };
    let place = origins.place(graph.exhausted_origin(), at);
    let budget = graph.budget();
    Err(match exhaustion {
        Exhaustion::Size => SpecError::new(
            place,
            format!(
                "the derivatives of this expression grew past the generator's budget ({} nodes and operands) while deriving {what} of `{}`",
                budget.size, spec.name
            ),
        )
        .help(GROWTH_HELP),
        Exhaustion::Depth => SpecError::new(
            place,
            format!(
                "the derivatives of this expression nest deeper than the generator's budget ({} operations) while deriving {what} of `{}`",
                budget.depth, spec.name
            ),
        )
        .help("nest fewer functions (a definition that applies one to the previous nests one level deeper)"),
    })
}

/// What to do about expressions whose derivatives grow too much: the help of the errors of
/// both budgets, the graph's and the generated code's.
const GROWTH_HELP: &str = "the product rule turns a product of n factors that depend on the coordinates into n products of n factors, and the equations and their Jacobians differentiate it up to three times: use fewer such factors (a sum grows far less than a product), or split the model";

/// The size of the equations the generated code evaluates, counted as rows are derived: each
/// node once per generated function, however many rows share it, as in [`Graph::size`].
struct EquationsSize {
    counted: Vec<bool>,
    size: usize,
}

impl EquationsSize {
    fn new() -> EquationsSize {
        EquationsSize {
            counted: Vec::new(),
            size: 0,
        }
    }

    /// Starts counting the equations of another generated function, which computes the
    /// subexpressions it shares with the previous ones again.
    fn next_function(&mut self) {
        self.counted.clear();
    }

    /// Counts the nodes of `roots` not counted yet; an error, naming `what` and pointing at
    /// the expression the largest new node came from, past [`MAX_EQUATIONS_SIZE`].
    fn add(
        &mut self,
        spec: &Spec,
        graph: &Graph,
        roots: &[ExprId],
        origins: &Origins,
        what: &str,
        at: &Location,
    ) -> Result<(), SpecError> {
        self.counted.resize(graph.len(), false);
        let mut largest: Option<(usize, ExprId)> = None;
        let mut stack = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut self.counted[id.index()], true) {
                continue;
            }
            let children = graph.children(id);
            let size = 1 + children.len();
            self.size += size;
            // Nodes the derivation makes itself (origin 0) tell nothing about the spec.
            if graph.origin(id) != 0 && largest.is_none_or(|(s, _)| size > s) {
                largest = Some((size, id));
            }
            stack.extend(children);
        }
        if self.size <= MAX_EQUATIONS_SIZE {
            return Ok(());
        }
        let origin = largest.map(|(_, id)| graph.origin(id));
        Err(SpecError::new(
            origins.place(origin, at),
            format!(
                "the equations of `{}` grew past the generator's budget for generated code ({MAX_EQUATIONS_SIZE} nodes and operands, 1.2 to 2 MB of Rust, which rustc would need several GB to compile) with {what}, the largest part from this expression",
                spec.name,
            ),
        )
        .help(GROWTH_HELP))
    }
}

fn derive(spec: &Spec, plan: &VariantPlan) -> Result<Equations, SpecError> {
    let mut graph = Graph::new();
    let mut simplifier = Simplifier::new();
    let mut origins = Origins::default();
    let mut coordinates = Vec::new();
    for c in &spec.coordinates {
        let position = graph.symbol_id(&c.name.text);
        let velocity = graph.symbol_id(&format!("{}_dot", c.name.text));
        let acceleration = graph.symbol_id(&format!("{}_ddot", c.name.text));
        coordinates.push(CoordinateSymbols {
            name: c.name.text.clone(),
            doc: c.doc.clone(),
            unit: plan
                .units
                .iter()
                .find(|(n, _)| n.text == c.name.text)
                .map_or_else(|| c.unit.clone(), |(_, u)| u.clone()),
            ignorable: c.ignorable,
            position,
            velocity,
            acceleration,
        });
    }
    let positions: Vec<SymbolId> = coordinates.iter().map(|c| c.position).collect();
    let velocities: Vec<SymbolId> = coordinates.iter().map(|c| c.velocity).collect();
    let accelerations: Vec<SymbolId> = coordinates.iter().map(|c| c.acceleration).collect();

    // Parameter expressions: the variant's parameters and derived quantities only.
    let mut state_reason: HashMap<String, String> = HashMap::new();
    for c in &coordinates {
        for n in [
            c.name.clone(),
            format!("{}_dot", c.name),
            format!("{}_ddot", c.name),
        ] {
            state_reason.insert(n, "parameter expressions cannot depend on the state".into());
        }
    }
    let mut parameter_scope = SpecScope {
        names: HashMap::new(),
        unavailable: state_reason.clone(),
        positions: &positions,
        velocities: &velocities,
        accelerations: &accelerations,
        allow_dt: false,
    };
    let mut parameter_symbols = Vec::new();
    for p in &plan.parameters {
        let id = graph.symbol_id(&p.name.text);
        parameter_symbols.push(id);
        let e = graph.symbol_expr(id);
        parameter_scope.names.insert(p.name.text.clone(), e);
    }
    if plan.map.is_some() {
        for p in &spec.parameters {
            parameter_scope.unavailable.insert(
                p.name.text.clone(),
                format!(
                    "it is a parameter of the model; write it through the parameters of `{}`",
                    plan.variant
                ),
            );
        }
    }
    for d in plan.derived {
        parameter_scope
            .unavailable
            .insert(d.name.text.clone(), "it is defined further down".into());
    }
    let mut derived = Vec::new();
    for d in plan.derived {
        let e = origins.parse(spec, &mut graph, &d.value, &mut parameter_scope)?;
        parameter_scope.unavailable.remove(&d.name.text);
        parameter_scope.names.insert(d.name.text.clone(), e);
        derived.push((d.clone(), simplifier.simplify(&mut graph, e)));
    }

    // The conversion from the model's own parameters (own symbols `_base_NAME`, so that they
    // cannot meet the variant's), in the order of the variant's parameters.
    let mut base_scope = SpecScope {
        names: HashMap::new(),
        unavailable: state_reason.clone(),
        positions: &positions,
        velocities: &velocities,
        accelerations: &accelerations,
        allow_dt: false,
    };
    let mut base_symbols = Vec::new();
    if !plan.from_base.is_empty() {
        for p in &spec.parameters {
            let id = graph.symbol_id(&format!("_base_{}", p.name.text));
            base_symbols.push(id);
            let e = graph.symbol_expr(id);
            base_scope.names.insert(p.name.text.clone(), e);
        }
    }
    let mut from_base = Vec::new();
    for p in &plan.parameters {
        if let Some((_, source)) = plan.from_base.iter().find(|(t, _)| t.text == p.name.text) {
            let e = origins.parse(spec, &mut graph, source, &mut base_scope)?;
            from_base.push(e);
        }
    }

    // The model's own parameters, as the variant sees them.
    let mut model_scope = SpecScope {
        names: HashMap::new(),
        unavailable: HashMap::new(),
        positions: &positions,
        velocities: &velocities,
        accelerations: &accelerations,
        allow_dt: true,
    };
    match plan.map {
        None => {
            for (p, &id) in plan.parameters.iter().zip(&parameter_symbols) {
                let e = graph.symbol_expr(id);
                model_scope.names.insert(p.name.text.clone(), e);
            }
        }
        Some(map) => {
            for (target, source) in map {
                let e = origins.parse(spec, &mut graph, source, &mut parameter_scope)?;
                model_scope.names.insert(target.text.clone(), e);
            }
        }
    }
    for c in &coordinates {
        let e = graph.symbol_expr(c.position);
        model_scope.names.insert(c.name.clone(), e);
        let e = graph.symbol_expr(c.velocity);
        model_scope.names.insert(format!("{}_dot", c.name), e);
        model_scope.unavailable.insert(
            format!("{}_ddot", c.name),
            "accelerations may not appear in a Lagrangian or in generalized forces".into(),
        );
    }
    for d in &spec.definitions {
        model_scope.unavailable.insert(
            d.name.text.clone(),
            "it is defined further down; move its definition above this use".into(),
        );
    }
    for d in &spec.definitions {
        let e = origins.parse(spec, &mut graph, &d.value, &mut model_scope)?;
        model_scope.unavailable.remove(&d.name.text);
        model_scope.names.insert(d.name.text.clone(), e);
    }
    let mut parse =
        |graph: &mut Graph, source: &Source| origins.parse(spec, graph, source, &mut model_scope);
    let (kinetic, potential, lagrangian, energy_source) = match &spec.energy {
        Energy::KineticPotential { kinetic, potential } => {
            let t = parse(&mut graph, kinetic)?;
            let v = match potential {
                Some(v) => parse(&mut graph, v)?,
                None => graph.int(0),
            };
            let l = graph.sub(t, v);
            (Some(t), Some(v), l, kinetic)
        }
        Energy::Lagrangian(l) => (None, None, parse(&mut graph, l)?, l),
    };
    let (kinetic, potential, lagrangian) = (
        kinetic.map(|t| simplifier.simplify(&mut graph, t)),
        potential.map(|v| simplifier.simplify(&mut graph, v)),
        simplifier.simplify(&mut graph, lagrangian),
    );
    let mut generalized_forces = vec![graph.int(0); coordinates.len()];
    for (target, source) in &spec.forces {
        let i = coordinates
            .iter()
            .position(|c| c.name == target.text)
            .expect("force targets are checked when the spec is read");
        let q = parse(&mut graph, source)?;
        generalized_forces[i] = graph.add(generalized_forces[i], q);
    }
    if let Some(source) = &spec.dissipation {
        let r = parse(&mut graph, source)?;
        for (i, c) in coordinates.iter().enumerate() {
            let d = graph.diff(r, c.velocity);
            generalized_forces[i] = graph.sub(generalized_forces[i], d);
        }
    }
    for load in &spec.loads {
        // Virtual work: the generalized force of F at r(q) is F·∂r/∂qᵢ, of M on ψ(q) M ∂ψ/∂qᵢ.
        let pairs: Vec<(&Source, &Source)> = match &load.kind {
            LoadKind::Force { at, force } => at.iter().zip(force).collect(),
            LoadKind::Moment { angle, moment } => vec![(angle, moment)],
        };
        for (place, value) in pairs {
            let r = parse(&mut graph, place)?;
            if let Some(s) = graph
                .free_symbols(&[r])
                .into_iter()
                .find(|s| velocities.contains(s))
            {
                return Err(SpecError::new(
                    place.location.clone(),
                    format!(
                        "the point or angle of the load `{}` depends on the velocity `{}`",
                        load.name.text,
                        graph.symbol_name(s)
                    ),
                )
                .help("a point or an angle is a function of the coordinates; velocities go into the force or moment"));
            }
            let f = parse(&mut graph, value)?;
            for (i, &q) in positions.iter().enumerate() {
                let dr = graph.diff(r, q);
                let work = graph.mul(f, dr);
                generalized_forces[i] = graph.add(generalized_forces[i], work);
            }
        }
    }
    for q in &mut generalized_forces {
        *q = simplifier.simplify(&mut graph, *q);
    }
    for (i, q) in generalized_forces.iter().enumerate() {
        let accel = graph
            .free_symbols(&[*q])
            .into_iter()
            .find(|s| accelerations.contains(s));
        if let Some(s) = accel {
            // From [forces] if it is there, else from a load or the dissipation.
            let location = spec
                .forces
                .iter()
                .find(|(t, _)| t.text == coordinates[i].name)
                .map_or(spec.location.clone(), |(_, source)| source.location.clone());
            return Err(SpecError::new(
                location,
                format!(
                    "the force on `{}` contains the acceleration `{}`",
                    coordinates[i].name,
                    graph.symbol_name(s)
                ),
            ));
        }
    }

    // Euler–Lagrange.
    let nq = coordinates.len();
    let at = energy_source.location.clone();
    let momenta: Vec<ExprId> = velocities
        .iter()
        .map(|&v| graph.diff(lagrangian, v))
        .collect();
    check_growth(spec, &graph, &origins, "the momenta", &at)?;
    let mut mass = Vec::with_capacity(nq * nq);
    for (i, &p) in momenta.iter().enumerate() {
        for &v in &velocities {
            let m = graph.diff(p, v);
            mass.push(simplifier.simplify(&mut graph, m));
        }
        let what = format!("the mass matrix row of `{}`", coordinates[i].name);
        check_growth(spec, &graph, &origins, &what, &at)?;
    }
    for (k, &m) in mass.iter().enumerate() {
        if let Some(s) = graph
            .free_symbols(&[m])
            .into_iter()
            .find(|s| velocities.contains(s))
        {
            return Err(SpecError::new(
                at,
                format!(
                    "the mass matrix entry M[{}, {}] depends on the velocity `{}`",
                    coordinates[k / nq].name,
                    coordinates[k % nq].name,
                    graph.symbol_name(s)
                ),
            )
            .help("the kinetic energy must be quadratic in the velocities (at most a linear term besides) so that M does not depend on them"));
        }
    }
    let mut forcing = Vec::with_capacity(nq);
    for i in 0..nq {
        let mut terms = vec![generalized_forces[i], graph.diff(lagrangian, positions[i])];
        for j in 0..nq {
            let dp = graph.diff(momenta[i], positions[j]);
            if !graph.is_zero(dp) {
                let v = graph.symbol_expr(velocities[j]);
                let t = graph.mul(dp, v);
                terms.push(graph.neg(t));
            }
        }
        let f = graph.sum(&terms);
        forcing.push(simplifier.simplify(&mut graph, f));
        let what = format!("the forcing of `{}`", coordinates[i].name);
        check_growth(spec, &graph, &origins, &what, &at)?;
    }
    for (k, c) in coordinates.iter().enumerate().filter(|(_, c)| c.ignorable) {
        let rows = mass.chunks(nq).zip(&forcing).enumerate();
        for (row, (m_row, f)) in rows {
            let mut roots = m_row.to_vec();
            roots.push(*f);
            if graph.free_symbols(&roots).contains(&positions[k]) {
                let location = spec.coordinates[k].name.location.clone();
                return Err(SpecError::new(
                    location,
                    format!(
                        "`{}` is marked ignorable, but the equation of `{}` depends on its position",
                        c.name, coordinates[row].name
                    ),
                )
                .help("remove `ignorable = true`, or check T, V and the forces for this coordinate"));
            }
        }
    }

    // Row scaling (a positive factor per equation, e.g. 1/eps to keep the eps → 0 limit regular).
    let mut row_scale = vec![None; nq];
    for (target, source) in plan.scale {
        let i = coordinates
            .iter()
            .position(|c| c.name == target.text)
            .expect("scale targets are checked when the spec is read");
        let factor = origins.parse(spec, &mut graph, source, &mut parameter_scope)?;
        for j in 0..nq {
            let m = graph.scale_distributed(factor, mass[i * nq + j]);
            mass[i * nq + j] = simplifier.simplify(&mut graph, m);
        }
        let f = graph.scale_distributed(factor, forcing[i]);
        forcing[i] = simplifier.simplify(&mut graph, f);
        row_scale[i] = Some(source.text.clone());
    }
    check_growth(spec, &graph, &origins, "the scaled rows", &at)?;
    let mut equations_size = EquationsSize::new();
    for (i, c) in coordinates.iter().enumerate() {
        let mut row = mass[i * nq..(i + 1) * nq].to_vec();
        row.push(forcing[i]);
        let what = format!("the mass matrix and forcing rows of `{}`", c.name);
        equations_size.add(spec, &graph, &row, &origins, &what, &at)?;
    }
    equations_size.next_function();

    // Residual R = F − M q̈ and its derivatives.
    let mut residual = Vec::with_capacity(nq);
    for i in 0..nq {
        let mut terms = vec![forcing[i]];
        for j in 0..nq {
            let a = graph.symbol_expr(accelerations[j]);
            let t = graph.mul(mass[i * nq + j], a);
            terms.push(graph.neg(t));
        }
        residual.push(graph.sum(&terms));
    }
    let mut residual_q = Vec::with_capacity(nq * nq);
    let mut residual_v = Vec::with_capacity(nq * nq);
    let mut residual_p = Vec::with_capacity(nq * parameter_symbols.len());
    for (i, &r) in residual.iter().enumerate() {
        let mut row = Vec::with_capacity(2 * nq + parameter_symbols.len());
        let wrt = coordinates
            .iter()
            .map(|c| c.position)
            .chain(coordinates.iter().map(|c| c.velocity))
            .chain(parameter_symbols.iter().copied());
        for s in wrt {
            let d = graph.diff(r, s);
            row.push(simplifier.simplify(&mut graph, d));
        }
        let what = format!("the Jacobian row of `{}`", coordinates[i].name);
        check_growth(spec, &graph, &origins, &what, &at)?;
        equations_size.add(spec, &graph, &row, &origins, &what, &at)?;
        residual_q.extend(&row[..nq]);
        residual_v.extend(&row[nq..2 * nq]);
        residual_p.extend(&row[2 * nq..]);
    }

    let mut jacobi = vec![graph.neg(lagrangian)];
    for (p, &v) in momenta.iter().zip(&velocities) {
        let v = graph.symbol_expr(v);
        jacobi.push(graph.mul(*p, v));
    }
    let energy = graph.sum(&jacobi);
    let energy = simplifier.simplify(&mut graph, energy);

    let equations = Equations {
        graph,
        model_name: plan.model_name.clone(),
        variant: plan.variant.clone(),
        doc: plan.doc.clone(),
        coordinates,
        parameters: plan.parameters.clone(),
        parameter_symbols,
        derived,
        mass,
        forcing,
        generalized_forces,
        kinetic,
        potential,
        lagrangian,
        energy,
        residual_q,
        residual_v,
        residual_p,
        row_scale,
        from_base,
        base_symbols,
    };
    check_definite(&equations, &at)?;
    Ok(equations)
}

/// Checks that the parameter expressions are finite and M is non-singular at the defaults, at
/// the origin and at a few fixed configurations; `at` (the energy expression, from which M is
/// derived) is where problems with M are reported.
fn check_definite(eq: &Equations, at: &Location) -> Result<(), SpecError> {
    let nq = eq.nq();
    let mut values = vec![f64::NAN; eq.graph.symbol_count()];
    for (p, s) in eq.parameters.iter().zip(&eq.parameter_symbols) {
        values[s.0 as usize] = p.default;
    }
    for (d, e) in &eq.derived {
        let v = eq.graph.eval(&[*e], &values)[0];
        if !v.is_finite() {
            return Err(SpecError::new(
                d.value.location.clone(),
                format!(
                    "the derived parameter `{}` of `{}` is {v} at the defaults",
                    d.name.text, eq.model_name
                ),
            ));
        }
    }
    // Fixed, irregular configurations: the origin and points that avoid special angles.
    let configurations = [0.0, 0.37, -1.21, 2.03];
    for &base in &configurations {
        for (i, c) in eq.coordinates.iter().enumerate() {
            values[c.position.0 as usize] = base * (1.0 + 0.29 * i as f64);
            values[c.velocity.0 as usize] = 0.0;
        }
        let m = eq.graph.eval(&eq.mass, &values);
        if let Some(bad) = m.iter().position(|x| !x.is_finite()) {
            return Err(SpecError::new(
                at.clone(),
                format!(
                    "the mass matrix entry M[{}, {}] of `{}` is not finite at the default parameters",
                    eq.coordinates[bad / nq].name,
                    eq.coordinates[bad % nq].name,
                    eq.model_name
                ),
            )
            .help("check the parameter defaults, the map and the scale factors for divisions by zero"));
        }
        for (i, c) in eq.coordinates.iter().enumerate() {
            // A row that is zero only at the point checked is a mass matrix singular there,
            // reported below with the point.
            let identically_zero = eq.mass[i * nq..(i + 1) * nq]
                .iter()
                .all(|&e| eq.graph.is_zero(e));
            if identically_zero && m[i * nq..(i + 1) * nq].iter().all(|&x| x == 0.0) {
                return Err(SpecError::new(
                    at.clone(),
                    format!(
                        "the mass matrix of `{}` is singular: the coordinate `{}` has no inertia",
                        eq.model_name, c.name
                    ),
                )
                .help(format!(
                    "T must contain dt({}) (or a velocity that depends on it)",
                    c.name
                )));
            }
        }
        if let Some(ratio) = singular_ratio(&m, nq) {
            let point: Vec<String> = eq
                .coordinates
                .iter()
                .map(|c| format!("{}={}", c.name, values[c.position.0 as usize]))
                .collect();
            return Err(SpecError::new(
                at.clone(),
                format!(
                    "the mass matrix of `{}` is singular at the default parameters and {} (smallest/largest pivot {ratio:.1e})",
                    eq.model_name,
                    point.join(", ")
                ),
            )
            .help("two coordinates describe the same motion, a mass is zero at its default, or M vanishes at this configuration (M must be regular at q = 0 and at three other points the generator checks)"));
        }
    }
    Ok(())
}

/// Gaussian elimination with partial pivoting; the ratio of the smallest to the largest pivot
/// when it is below 1e-12 (numerically singular), otherwise None.
fn singular_ratio(m: &[f64], n: usize) -> Option<f64> {
    let mut a = m.to_vec();
    let scale = a.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let mut smallest = f64::INFINITY;
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))
            .expect("non-empty");
        for k in 0..n {
            a.swap(col * n + k, pivot * n + k);
        }
        let p = a[col * n + col];
        smallest = smallest.min(p.abs());
        if p == 0.0 {
            break;
        }
        for row in col + 1..n {
            let factor = a[row * n + col] / p;
            for k in col..n {
                a[row * n + k] -= factor * a[col * n + k];
            }
        }
    }
    // A matrix of zeros is singular (0/0 would pass as NaN).
    let ratio = if scale == 0.0 { 0.0 } else { smallest / scale };
    (ratio < 1e-12).then_some(ratio)
}
