//! The Lagrangian spec: a TOML file read with serde, checked, with every name and expression
//! remembering where it was written. The format is documented in `docs/spec.md`.

use crate::error::{Location, SourceMap, SpecError};
use crate::parse::KEYWORDS;
use indexmap::IndexMap;
use serde::Deserialize;
use std::collections::HashMap;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    #[serde(default)]
    model: RawModel,
    coordinates: IndexMap<Spanned<String>, Spanned<RawCoordinate>>,
    #[serde(default)]
    parameters: IndexMap<Spanned<String>, Spanned<RawParameter>>,
    #[serde(default)]
    definitions: IndexMap<Spanned<String>, Spanned<String>>,
    energy: Spanned<RawEnergy>,
    #[serde(default)]
    forces: IndexMap<Spanned<String>, Spanned<String>>,
    dissipation: Option<Spanned<RawDissipation>>,
    #[serde(default)]
    loads: IndexMap<Spanned<String>, Spanned<RawLoad>>,
    #[serde(default)]
    parameterizations: IndexMap<Spanned<String>, Spanned<RawParameterization>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct RawDissipation {
    R: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    #[serde(default)]
    doc: String,
    at: Option<Vec<Spanned<String>>>,
    force: Option<Vec<Spanned<String>>>,
    angle: Option<Spanned<String>>,
    moment: Option<Spanned<String>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawModel {
    #[serde(default)]
    doc: String,
    default: Option<Spanned<String>>,
    base: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCoordinate {
    #[serde(default)]
    doc: String,
    #[serde(default)]
    unit: String,
    #[serde(default)]
    ignorable: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameter {
    #[serde(default)]
    doc: String,
    #[serde(default)]
    unit: String,
    default: Spanned<f64>,
    range: Option<Spanned<String>>,
    #[serde(default)]
    input: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct RawEnergy {
    T: Option<Spanned<String>>,
    V: Option<Spanned<String>>,
    L: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameterization {
    #[serde(default)]
    doc: String,
    parameters: IndexMap<Spanned<String>, Spanned<RawParameter>>,
    #[serde(default)]
    derived: IndexMap<Spanned<String>, Spanned<RawDerived>>,
    map: IndexMap<Spanned<String>, Spanned<String>>,
    #[serde(default)]
    scale: IndexMap<Spanned<String>, Spanned<String>>,
    #[serde(default)]
    from_base: IndexMap<Spanned<String>, Spanned<String>>,
    #[serde(default)]
    units: IndexMap<Spanned<String>, Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDerived {
    #[serde(default)]
    doc: String,
    #[serde(default)]
    unit: String,
    value: Spanned<String>,
}

/// An expression as written in the spec, with where its string starts.
#[derive(Debug, Clone)]
pub struct Source {
    pub text: String,
    /// Byte offset of the opening quote of the string in the spec file.
    pub quote_offset: usize,
    /// Location of the opening quote (for messages about the whole expression).
    pub location: Location,
}

/// A name as written in the spec.
#[derive(Debug, Clone)]
pub struct Name {
    pub text: String,
    pub location: Location,
}

/// A generalized coordinate.
#[derive(Debug, Clone)]
pub struct Coordinate {
    pub name: Name,
    pub doc: String,
    pub unit: String,
    /// Cyclic: the equations must not depend on its position, which the first-order state omits.
    pub ignorable: bool,
}

/// An interval of allowed values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub min: f64,
    pub min_inclusive: bool,
    pub max: f64,
    pub max_inclusive: bool,
}

impl Range {
    /// Every real number.
    pub const ALL: Range = Range {
        min: f64::NEG_INFINITY,
        min_inclusive: false,
        max: f64::INFINITY,
        max_inclusive: false,
    };

    /// Whether a value lies in the interval (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        let above = if self.min_inclusive {
            x >= self.min
        } else {
            x > self.min
        };
        let below = if self.max_inclusive {
            x <= self.max
        } else {
            x < self.max
        };
        above && below
    }

    /// Interval notation, `[0, 1)`.
    pub fn notation(&self) -> String {
        format!(
            "{}{}, {}{}",
            if self.min_inclusive { '[' } else { '(' },
            format_bound(self.min),
            format_bound(self.max),
            if self.max_inclusive { ']' } else { ')' }
        )
    }

    /// Parses interval notation: `[0, 1)`, `(0, inf)`, `[-1.5, 2]`.
    pub fn parse(text: &str) -> Result<Range, String> {
        let text = text.trim();
        let expected = "write an interval such as \"[0, 1)\" or \"(0, inf)\"";
        let open = text.chars().next().ok_or(expected)?;
        let close = text.chars().last().ok_or(expected)?;
        let min_inclusive = match open {
            '[' => true,
            '(' => false,
            _ => return Err(format!("a range starts with `[` or `(`: {expected}")),
        };
        let max_inclusive = match close {
            ']' => true,
            ')' => false,
            _ => return Err(format!("a range ends with `]` or `)`: {expected}")),
        };
        let inner = &text[1..text.len() - 1];
        let (lo, hi) = inner
            .split_once(',')
            .ok_or_else(|| format!("a range has two bounds separated by a comma: {expected}"))?;
        let bound = |s: &str| -> Result<f64, String> {
            match s.trim() {
                "inf" | "+inf" | "infinity" => Ok(f64::INFINITY),
                "-inf" | "-infinity" => Ok(f64::NEG_INFINITY),
                other => other
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| format!("`{other}` is not a number: {expected}")),
            }
        };
        let range = Range {
            min: bound(lo)?,
            min_inclusive,
            max: bound(hi)?,
            max_inclusive,
        };
        if (range.min.is_infinite() && min_inclusive) || (range.max.is_infinite() && max_inclusive)
        {
            return Err("an infinite bound is always open: use `(` or `)` there".into());
        }
        if range.min > range.max || (range.min == range.max && !(min_inclusive && max_inclusive)) {
            return Err(format!("the range {text} is empty"));
        }
        Ok(range)
    }
}

fn format_bound(x: f64) -> String {
    if x == f64::INFINITY {
        "inf".into()
    } else if x == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        format!("{x}")
    }
}

/// A parameter with its default and allowed range.
#[derive(Debug, Clone)]
pub struct Parameter {
    pub name: Name,
    pub doc: String,
    pub unit: String,
    pub default: f64,
    pub range: Range,
    /// A force-like parameter (a control force or moment): an input u of the linearized
    /// model x' = A x + B u.
    pub input: bool,
}

/// A force at a point or a moment on a body ([loads]).
#[derive(Debug, Clone)]
pub struct Load {
    pub name: Name,
    pub doc: String,
    pub kind: LoadKind,
}

/// What a load is: Qᵢ += F·∂r/∂qᵢ for a force F at the point r(q), Qᵢ += M ∂ψ/∂qᵢ for a
/// moment M on a body at the angle ψ(q).
#[derive(Debug, Clone)]
pub enum LoadKind {
    Force { at: Vec<Source>, force: Vec<Source> },
    Moment { angle: Source, moment: Source },
}

/// A named expression.
#[derive(Debug, Clone)]
pub struct Definition {
    pub name: Name,
    pub doc: String,
    pub unit: String,
    pub value: Source,
}

/// The energies: `T` and `V`, or `L`.
#[derive(Debug, Clone)]
pub enum Energy {
    KineticPotential {
        kinetic: Source,
        potential: Option<Source>,
    },
    Lagrangian(Source),
}

/// A named set of primary parameters mapped onto the model's own.
#[derive(Debug, Clone)]
pub struct Parameterization {
    pub name: Name,
    pub doc: String,
    pub parameters: Vec<Parameter>,
    /// Quantities computed from the primary parameters (e.g. a trim force), usable in `map`.
    pub derived: Vec<Definition>,
    /// Every model parameter as an expression of the primary and derived ones.
    pub map: Vec<(Name, Source)>,
    /// Optional positive factors that multiply equation rows (by coordinate).
    pub scale: Vec<(Name, Source)>,
    /// Each primary parameter as an expression of the model's own parameters (all or none),
    /// which converts dimensional input into this parameter set.
    pub from_base: Vec<(Name, Source)>,
    /// The units of coordinates in this parameter set where they differ from the spec's
    /// (empty: dimensionless, as a length divided by the unit of length).
    pub units: Vec<(Name, String)>,
}

/// A checked spec.
#[derive(Debug, Clone)]
pub struct Spec {
    pub name: String,
    pub doc: String,
    pub source: SourceMap,
    pub location: Location,
    pub coordinates: Vec<Coordinate>,
    pub parameters: Vec<Parameter>,
    pub definitions: Vec<Definition>,
    pub energy: Energy,
    /// Generalized forces by coordinate.
    pub forces: Vec<(Name, Source)>,
    /// The Rayleigh dissipation function R(q, q̇): Qᵢ += −∂R/∂q̇ᵢ.
    pub dissipation: Option<Source>,
    /// Forces at points and moments on bodies, whose generalized forces are their virtual work.
    pub loads: Vec<Load>,
    pub parameterizations: Vec<Parameterization>,
    /// The parameterization that takes the spec's name, if any.
    pub default: Option<String>,
    /// The name of the variant with the model's own parameters.
    pub base: String,
}

/// Names no spec may define: they have a meaning in expressions or in generated code.
const RESERVED: &[&str] = &[
    "pi", "PI", "dt", "sin", "cos", "tan", "exp", "ln", "log", "sqrt", "powi", "powf", "recip",
    "f64", "self", "Self", "crate", "super",
];

/// Names the generated code already gives a meaning where a spec's names become local
/// variables (`let theta = _q[2];`): its constants and the model's static, and the
/// prelude's variants, which a `let` cannot shadow.
const USED_BY_GENERATED_CODE: &[&str] = &["NQ", "NP", "ND", "MODEL", "Some", "None", "Ok", "Err"];

struct Reader<'a> {
    source: &'a SourceMap,
}

impl Reader<'_> {
    fn at(&self, offset: usize) -> Location {
        self.source.location(offset)
    }

    fn name(&self, key: &Spanned<String>) -> Name {
        Name {
            text: key.get_ref().clone(),
            location: self.at(key.span().start),
        }
    }

    fn expression(&self, value: &Spanned<String>) -> Source {
        Source {
            text: value.get_ref().clone(),
            quote_offset: value.span().start,
            location: self.at(value.span().start),
        }
    }

    fn parameter(
        &self,
        key: &Spanned<String>,
        raw: &Spanned<RawParameter>,
    ) -> Result<Parameter, SpecError> {
        let name = self.name(key);
        let p = raw.get_ref();
        let range = match &p.range {
            None => Range::ALL,
            Some(text) => Range::parse(text.get_ref()).map_err(|m| {
                SpecError::new(
                    self.at(text.span().start),
                    format!("bad range for `{}`: {m}", name.text),
                )
            })?,
        };
        let default = *p.default.get_ref();
        if !default.is_finite() || !range.contains(default) {
            return Err(SpecError::new(
                self.at(p.default.span().start),
                format!(
                    "the default {} of `{}` is outside its range {}",
                    default,
                    name.text,
                    range.notation()
                ),
            )
            .help("change `default` or `range` so that the default is allowed"));
        }
        Ok(Parameter {
            name,
            doc: p.doc.clone(),
            unit: p.unit.clone(),
            default,
            range,
            input: p.input,
        })
    }
}

/// Checks that a name can be a symbol in expressions and an identifier in generated Rust
/// (a variable, or a module for the names of specs and variants).
fn check_identifier(name: &Name) -> Result<(), SpecError> {
    let text = &name.text;
    let valid = !text.is_empty()
        && text.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !KEYWORDS.contains(&text.as_str());
    if !valid {
        return Err(SpecError::new(
            name.location.clone(),
            format!("`{text}` is not a valid name"),
        )
        .help(
            "names start with a letter and contain letters, digits and `_` (not a Rust keyword)",
        ));
    }
    if RESERVED.contains(&text.as_str()) {
        return Err(
            SpecError::new(name.location.clone(), format!("`{text}` is reserved"))
                .help("choose another name: this one already means something in expressions"),
        );
    }
    if USED_BY_GENERATED_CODE.contains(&text.as_str()) {
        return Err(
            SpecError::new(name.location.clone(), format!("`{text}` is reserved"))
                .help("choose another name: the generated code already uses this one"),
        );
    }
    Ok(())
}

/// Records names in one namespace and reports a duplicate with both places.
#[derive(Default)]
struct Namespace {
    seen: HashMap<String, (Location, &'static str)>,
}

impl Namespace {
    fn declare(&mut self, name: &Name, kind: &'static str) -> Result<(), SpecError> {
        check_identifier(name)?;
        if let Some((earlier, earlier_kind)) = self.seen.get(&name.text) {
            return Err(SpecError::new(
                name.location.clone(),
                format!(
                    "duplicate name `{}`: already a {earlier_kind} at {}:{}",
                    name.text, earlier.line, earlier.column
                ),
            )
            .help("every coordinate, velocity, parameter and definition needs its own name"));
        }
        self.seen
            .insert(name.text.clone(), (name.location.clone(), kind));
        Ok(())
    }
}

/// Reads and checks a spec from its text; `file` is used in messages and `name` is the model
/// name (normally the file stem).
pub fn parse_spec(file: &str, name: &str, text: &str) -> Result<Spec, SpecError> {
    let source = SourceMap::new(file, text);
    let raw: RawSpec = toml::from_str(text).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        SpecError::new(source.location(offset), e.message().trim().to_string())
            .help("see docs/spec.md for the spec format")
    })?;
    let reader = Reader { source: &source };
    let model_name = Name {
        text: name.to_string(),
        location: source.location(0),
    };
    check_identifier(&model_name).map_err(|e| {
        e.help("the model takes its name from the spec's file name, which must be a valid identifier such as `slosh_vehicle.toml`")
    })?;

    let mut names = Namespace::default();
    let mut coordinates = Vec::new();
    for (key, raw_coordinate) in &raw.coordinates {
        let name = reader.name(key);
        names.declare(&name, "coordinate")?;
        let velocity = Name {
            text: format!("{}_dot", name.text),
            location: name.location.clone(),
        };
        names.declare(&velocity, "velocity")?;
        let acceleration = Name {
            text: format!("{}_ddot", name.text),
            location: name.location.clone(),
        };
        names.declare(&acceleration, "acceleration")?;
        let c = raw_coordinate.get_ref();
        coordinates.push(Coordinate {
            name,
            doc: c.doc.clone(),
            unit: c.unit.clone(),
            ignorable: c.ignorable,
        });
    }
    if coordinates.is_empty() {
        return Err(
            SpecError::new(source.location(0), "the spec has no coordinates")
                .help("add a [coordinates] table with at least one coordinate"),
        );
    }

    let mut parameters = Vec::new();
    for (key, raw_parameter) in &raw.parameters {
        let parameter = reader.parameter(key, raw_parameter)?;
        names.declare(&parameter.name, "parameter")?;
        parameters.push(parameter);
    }

    let mut definitions = Vec::new();
    for (key, value) in &raw.definitions {
        let name = reader.name(key);
        names.declare(&name, "definition")?;
        definitions.push(Definition {
            name,
            doc: String::new(),
            unit: String::new(),
            value: reader.expression(value),
        });
    }

    let energy_at = reader.at(raw.energy.span().start);
    let e = raw.energy.get_ref();
    let energy = match (&e.T, &e.V, &e.L) {
        (Some(t), v, None) => Energy::KineticPotential {
            kinetic: reader.expression(t),
            potential: v.as_ref().map(|v| reader.expression(v)),
        },
        (None, None, Some(l)) => Energy::Lagrangian(reader.expression(l)),
        (None, Some(_), None) => {
            return Err(SpecError::new(energy_at, "[energy] has V but no T")
                .help("give the kinetic energy T (and V), or the Lagrangian L"));
        }
        (None, None, None) => {
            return Err(SpecError::new(energy_at, "[energy] is empty")
                .help("give the kinetic energy T and potential energy V, or the Lagrangian L"));
        }
        (_, _, Some(l)) => {
            return Err(
                SpecError::new(reader.at(l.span().start), "[energy] gives both L and T/V")
                    .help("give either T and V, or L = T - V, not both"),
            );
        }
    };

    let mut forces = Vec::new();
    for (key, value) in &raw.forces {
        let name = reader.name(key);
        if !coordinates.iter().any(|c| c.name.text == name.text) {
            let known: Vec<&str> = coordinates.iter().map(|c| c.name.text.as_str()).collect();
            return Err(SpecError::new(
                name.location.clone(),
                format!("force on an unknown coordinate `{}`", name.text),
            )
            .help(format!(
                "[forces] keys are coordinates: {}{}",
                known.join(", "),
                suggestion(&name.text, &known)
            )));
        }
        forces.push((name, reader.expression(value)));
    }

    let dissipation = raw
        .dissipation
        .as_ref()
        .map(|d| reader.expression(&d.get_ref().R));
    let mut loads = Vec::new();
    for (key, value) in &raw.loads {
        let name = reader.name(key);
        let load = value.get_ref();
        let list = |items: &[Spanned<String>]| {
            items
                .iter()
                .map(|e| reader.expression(e))
                .collect::<Vec<_>>()
        };
        let kind = match (&load.at, &load.force, &load.angle, &load.moment) {
            (Some(at), Some(force), None, None)
                if at.len() == force.len() && (1..=3).contains(&at.len()) =>
            {
                LoadKind::Force {
                    at: list(at),
                    force: list(force),
                }
            }
            (Some(at), Some(force), None, None) => {
                return Err(SpecError::new(
                    name.location.clone(),
                    format!(
                        "the load `{}` has a point of {} components and a force of {}",
                        name.text,
                        at.len(),
                        force.len()
                    ),
                )
                .help("give both as 1 to 3 components in the same axes: at = [\"x_p\", \"z_p\"], force = [\"Fx\", \"Fz\"]"));
            }
            (None, None, Some(angle), Some(moment)) => LoadKind::Moment {
                angle: reader.expression(angle),
                moment: reader.expression(moment),
            },
            _ => {
                return Err(SpecError::new(
                    name.location.clone(),
                    format!("the load `{}` is neither a force nor a moment", name.text),
                )
                .help("a force has `at` (the point) and `force` (its components); a moment has `angle` (of the body) and `moment`"));
            }
        };
        loads.push(Load {
            name,
            doc: load.doc.clone(),
            kind,
        });
    }

    let mut parameterizations = Vec::new();
    for (key, raw_p) in &raw.parameterizations {
        let name = reader.name(key);
        check_identifier(&name)?;
        let rp = raw_p.get_ref();
        // Primary and derived names live in their own namespace: they are not mixed with
        // the model's parameters in any expression.
        let mut own = Namespace::default();
        for c in &coordinates {
            own.declare(&c.name, "coordinate")?;
            for suffix in ["_dot", "_ddot"] {
                let n = Name {
                    text: format!("{}{suffix}", c.name.text),
                    location: c.name.location.clone(),
                };
                own.declare(&n, "velocity")?;
            }
        }
        let mut primary = Vec::new();
        for (k, v) in &rp.parameters {
            let parameter = reader.parameter(k, v)?;
            own.declare(&parameter.name, "parameter")?;
            primary.push(parameter);
        }
        let mut derived = Vec::new();
        for (k, v) in &rp.derived {
            let dname = reader.name(k);
            own.declare(&dname, "derived parameter")?;
            let d = v.get_ref();
            derived.push(Definition {
                name: dname,
                doc: d.doc.clone(),
                unit: d.unit.clone(),
                value: reader.expression(&d.value),
            });
        }
        let mut map = Vec::new();
        for (k, v) in &rp.map {
            let target = reader.name(k);
            if !parameters.iter().any(|p| p.name.text == target.text) {
                let known: Vec<&str> = parameters.iter().map(|p| p.name.text.as_str()).collect();
                return Err(SpecError::new(
                    target.location.clone(),
                    format!(
                        "`{}` in the map of `{}` is not a parameter of the model",
                        target.text, name.text
                    ),
                )
                .help(format!(
                    "map the model's parameters: {}{}",
                    known.join(", "),
                    suggestion(&target.text, &known)
                )));
            }
            map.push((target, reader.expression(v)));
        }
        let missing: Vec<&str> = parameters
            .iter()
            .filter(|p| !map.iter().any(|(t, _)| t.text == p.name.text))
            .map(|p| p.name.text.as_str())
            .collect();
        if !missing.is_empty() {
            return Err(SpecError::new(
                reader.at(raw_p.span().start),
                format!(
                    "parameterization `{}` does not map {}",
                    name.text,
                    missing
                        .iter()
                        .map(|m| format!("`{m}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
            .help("its [map] must give every parameter of the model as an expression"));
        }
        let mut scale = Vec::new();
        for (k, v) in &rp.scale {
            let target = reader.name(k);
            if !coordinates.iter().any(|c| c.name.text == target.text) {
                let known: Vec<&str> = coordinates.iter().map(|c| c.name.text.as_str()).collect();
                return Err(SpecError::new(
                    target.location.clone(),
                    format!("scale of an unknown coordinate `{}`", target.text),
                )
                .help(format!(
                    "[scale] keys are coordinates: {}{}",
                    known.join(", "),
                    suggestion(&target.text, &known)
                )));
            }
            scale.push((target, reader.expression(v)));
        }
        let mut units = Vec::new();
        for (k, v) in &rp.units {
            let target = reader.name(k);
            if !coordinates.iter().any(|c| c.name.text == target.text) {
                let known: Vec<&str> = coordinates.iter().map(|c| c.name.text.as_str()).collect();
                return Err(SpecError::new(
                    target.location.clone(),
                    format!("unit of an unknown coordinate `{}`", target.text),
                )
                .help(format!(
                    "[units] keys are coordinates: {}{}",
                    known.join(", "),
                    suggestion(&target.text, &known)
                )));
            }
            units.push((target, v.get_ref().clone()));
        }
        let mut from_base = Vec::new();
        for (k, v) in &rp.from_base {
            let target = reader.name(k);
            if !primary.iter().any(|p| p.name.text == target.text) {
                let known: Vec<&str> = primary.iter().map(|p| p.name.text.as_str()).collect();
                return Err(SpecError::new(
                    target.location.clone(),
                    format!(
                        "`{}` in [from_base] of `{}` is not one of its parameters",
                        target.text, name.text
                    ),
                )
                .help(format!(
                    "[from_base] gives each of {} from the model's parameters{}",
                    known.join(", "),
                    suggestion(&target.text, &known)
                )));
            }
            from_base.push((target, reader.expression(v)));
        }
        if !from_base.is_empty()
            && let Some(missing) = primary
                .iter()
                .find(|p| !from_base.iter().any(|(t, _)| t.text == p.name.text))
        {
            return Err(SpecError::new(
                missing.name.location.clone(),
                format!(
                    "`{}` of `{}` has no [from_base] expression",
                    missing.name.text, name.text
                ),
            )
            .help("give every parameter of the set from the model's parameters, or none"));
        }
        parameterizations.push(Parameterization {
            name,
            doc: rp.doc.clone(),
            parameters: primary,
            derived,
            map,
            scale,
            from_base,
            units,
        });
    }

    // The base names a module of the registry, and a model `SPEC.BASE`.
    let base = match &raw.model.base {
        None => "dimensional".to_string(),
        Some(b) => {
            let base = reader.name(b);
            check_identifier(&base)?;
            base.text
        }
    };
    let default = match &raw.model.default {
        None => None,
        Some(d) => {
            let known: Vec<&str> = parameterizations
                .iter()
                .map(|p| p.name.text.as_str())
                .collect();
            if !known.contains(&d.get_ref().as_str()) {
                return Err(SpecError::new(
                    reader.at(d.span().start),
                    format!("`default = \"{}\"` names no parameterization", d.get_ref()),
                )
                .help(format!(
                    "parameterizations of this spec: {}{}",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    },
                    suggestion(d.get_ref(), &known)
                )));
            }
            Some(d.get_ref().clone())
        }
    };
    if parameterizations.iter().any(|p| p.name.text == base) {
        let p = parameterizations
            .iter()
            .find(|p| p.name.text == base)
            .expect("found");
        return Err(SpecError::new(
            p.name.location.clone(),
            format!("parameterization `{base}` has the name of the model's own parameter set"),
        )
        .help("rename it, or set [model] base = \"...\" to another name"));
    }

    Ok(Spec {
        name: name.to_string(),
        doc: raw.model.doc.clone(),
        location: source.location(0),
        source,
        coordinates,
        parameters,
        definitions,
        energy,
        forces,
        dissipation,
        loads,
        parameterizations,
        default,
        base,
    })
}

/// `" (did you mean `x`?)"` for the closest known name, or nothing.
pub fn suggestion(name: &str, known: &[&str]) -> String {
    closest(name, known).map_or_else(String::new, |c| format!("; did you mean `{c}`?"))
}

/// The known name closest to `name`, if any is close enough to be a likely typo.
pub fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    known
        .iter()
        .map(|k| (strsim::damerau_levenshtein(name, k), *k))
        .filter(|(d, k)| *d <= 2.max(k.len() / 3) && *d < k.len().max(name.len()))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}
