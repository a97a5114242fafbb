//! The tapes of a model's mass matrix and forcing and of its residual's Jacobians, on which
//! exact second and third derivatives are evaluated in hyper-dual numbers; and their bytes,
//! written at build time beside the generated code so that a compiled model has them without
//! deriving its spec again at run time (which took most of a short command's time).

use crate::expr::Func;
use crate::mechanics::Equations;
use crate::tape::{Op, Tape};

/// The tapes of one model (its equations as [`crate::factor::for_code`] gives them).
#[derive(Clone, Debug)]
pub struct ModelTapes {
    /// M (row-major) and F over (q, q̇, p).
    pub mass_forcing: Tape,
    /// ∂R/∂q, ∂R/∂q̇ (row-major NQ × NQ) and ∂R/∂p (row-major NQ × NP) of R = F − M q̈ over
    /// (q, q̇, q̈, p).
    pub residual: Tape,
    /// Per coordinate: whether it is ignorable (its position not in the first-order state).
    pub ignorable: Vec<bool>,
    pub np: usize,
}

/// The first bytes of [`ModelTapes::to_bytes`], with the format's version.
const MAGIC: &[u8; 8] = b"tapes/1\n";

/// The first bytes of a tapes file of a model that has none ([`ModelTapes::none`]).
const NONE: &str = "no tapes: ";

impl ModelTapes {
    /// From a model's equations; an error names a symbol M, F or the Jacobians use that is
    /// not a coordinate, velocity, acceleration or parameter.
    pub fn new(eq: &Equations) -> Result<ModelTapes, String> {
        let positions = eq.coordinates.iter().map(|c| c.position);
        let velocities = eq.coordinates.iter().map(|c| c.velocity);
        let accelerations = eq.coordinates.iter().map(|c| c.acceleration);
        let inputs: Vec<_> = positions
            .clone()
            .chain(velocities.clone())
            .chain(eq.parameter_symbols.iter().copied())
            .collect();
        let roots: Vec<_> = eq.mass.iter().chain(&eq.forcing).copied().collect();
        let mass_forcing = Tape::new(&eq.graph, &roots, &inputs)
            .map_err(|s| format!("M or F depends on `{s}`, which is no input"))?;
        let residual_inputs: Vec<_> = positions
            .chain(velocities)
            .chain(accelerations)
            .chain(eq.parameter_symbols.iter().copied())
            .collect();
        let residual_roots: Vec<_> = eq
            .residual_q
            .iter()
            .chain(&eq.residual_v)
            .chain(&eq.residual_p)
            .copied()
            .collect();
        let residual = Tape::new(&eq.graph, &residual_roots, &residual_inputs)
            .map_err(|s| format!("the Jacobians depend on `{s}`, which is no input"))?;
        Ok(ModelTapes {
            mass_forcing,
            residual,
            ignorable: eq.coordinates.iter().map(|c| c.ignorable).collect(),
            np: eq.np(),
        })
    }

    /// The content of a tapes file for a model without tapes: `why`, which
    /// [`ModelTapes::from_bytes`] gives back as its error.
    pub fn none(why: &str) -> Vec<u8> {
        format!("{NONE}{why}").into_bytes()
    }

    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.ignorable.len()
    }

    /// The tapes as bytes (little-endian), read back by [`ModelTapes::from_bytes`].
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        put(&mut out, self.ignorable.len());
        out.extend(self.ignorable.iter().map(|&b| u8::from(b)));
        put(&mut out, self.np);
        for tape in [&self.mass_forcing, &self.residual] {
            write_tape(&mut out, tape);
        }
        out
    }

    /// The tapes from [`ModelTapes::to_bytes`]; an error says what is malformed.
    pub fn from_bytes(bytes: &[u8]) -> Result<ModelTapes, String> {
        if let Some(why) = bytes.strip_prefix(NONE.as_bytes()) {
            return Err(String::from_utf8_lossy(why).into_owned());
        }
        let mut r = Reader { bytes, at: 0 };
        if r.take(MAGIC.len())? != MAGIC {
            return Err("not a file of model tapes (or of another version)".into());
        }
        let nq = r.count()?;
        let ignorable = r.take(nq)?.iter().map(|&b| b != 0).collect();
        let np = r.count()?;
        let mass_forcing = read_tape(&mut r)?;
        let residual = read_tape(&mut r)?;
        if r.at != bytes.len() {
            return Err(format!("{} bytes after the tapes", bytes.len() - r.at));
        }
        let shapes = [
            (&mass_forcing, 2 * nq + np, nq * nq + nq),
            (&residual, 3 * nq + np, 2 * nq * nq + nq * np),
        ];
        for (tape, inputs, outputs) in shapes {
            if (tape.inputs(), tape.outputs()) != (inputs, outputs) {
                return Err(format!(
                    "a tape of {} inputs and {} outputs for {nq} coordinates and {np} parameters",
                    tape.inputs(),
                    tape.outputs()
                ));
            }
        }
        Ok(ModelTapes {
            mass_forcing,
            residual,
            ignorable,
            np,
        })
    }
}

fn put(out: &mut Vec<u8>, n: usize) {
    out.extend((n as u64).to_le_bytes());
}

fn put_f64(out: &mut Vec<u8>, x: f64) {
    out.extend(x.to_bits().to_le_bytes());
}

fn write_tape(out: &mut Vec<u8>, tape: &Tape) {
    put(out, tape.inputs());
    put(out, tape.ops().len());
    for op in tape.ops() {
        match *op {
            Op::Input(i) => {
                out.push(0);
                put(out, i);
            }
            Op::Const(c) => {
                out.push(1);
                put_f64(out, c);
            }
            Op::Sum(c, start, end) => {
                out.push(2);
                put_f64(out, c);
                put(out, start);
                put(out, end);
            }
            Op::Product(c, start, end) => {
                out.push(3);
                put_f64(out, c);
                put(out, start);
                put(out, end);
            }
            Op::Func(f, a) => {
                out.push(4);
                let code = Func::ALL.iter().position(|&g| g == f);
                out.push(code.expect("every function is in Func::ALL") as u8);
                put(out, a);
            }
            Op::Pow(a, b) => {
                out.push(5);
                put(out, a);
                put(out, b);
            }
        }
    }
    put(out, tape.terms().len());
    for &(w, s) in tape.terms() {
        put_f64(out, w);
        put(out, s);
    }
    put(out, tape.factors().len());
    for &(s, n) in tape.factors() {
        put(out, s);
        out.extend(n.to_le_bytes());
    }
    put(out, tape.output_slots().len());
    for &s in tape.output_slots() {
        put(out, s);
    }
}

fn read_tape(r: &mut Reader) -> Result<Tape, String> {
    let inputs = r.count()?;
    let n = r.count()?;
    let mut ops = Vec::with_capacity(n);
    for _ in 0..n {
        let op = match r.take(1)?[0] {
            0 => Op::Input(r.count()?),
            1 => Op::Const(r.f64()?),
            2 => Op::Sum(r.f64()?, r.count()?, r.count()?),
            3 => Op::Product(r.f64()?, r.count()?, r.count()?),
            4 => {
                let code = r.take(1)?[0];
                let f = *Func::ALL
                    .get(code as usize)
                    .ok_or_else(|| format!("no function of code {code}"))?;
                Op::Func(f, r.count()?)
            }
            5 => Op::Pow(r.count()?, r.count()?),
            tag => return Err(format!("no operation of code {tag}")),
        };
        ops.push(op);
    }
    let terms = (0..r.count()?)
        .map(|_| Ok((r.f64()?, r.count()?)))
        .collect::<Result<_, String>>()?;
    let factors = (0..r.count()?)
        .map(|_| {
            let slot = r.count()?;
            let exponent = i32::from_le_bytes(r.take(4)?.try_into().expect("4 bytes"));
            Ok((slot, exponent))
        })
        .collect::<Result<_, String>>()?;
    let outputs = (0..r.count()?)
        .map(|_| r.count())
        .collect::<Result<_, String>>()?;
    Tape::from_parts(ops, terms, factors, outputs, inputs)
}

/// Reads the bytes in order; running past their end is an error, not a panic.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| format!("the tapes end early (byte {})", self.bytes.len()))?;
        let taken = &self.bytes[self.at..end];
        self.at = end;
        Ok(taken)
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }

    /// A count or an index, which cannot exceed the bytes' length by much in a valid file.
    fn count(&mut self) -> Result<usize, String> {
        let n = self.u64()?;
        usize::try_from(n)
            .ok()
            .filter(|&n| n <= self.bytes.len().saturating_mul(8))
            .ok_or_else(|| format!("a count of {n} in {} bytes of tapes", self.bytes.len()))
    }

    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_tapes() -> ModelTapes {
        let text = include_str!("../../slosh-model/models/slosh_vehicle.toml");
        let eq = crate::derive_model("slosh_vehicle.toml", "slosh_vehicle", text, "slosh_vehicle")
            .expect("the paper's spec derives");
        ModelTapes::new(&crate::factor::for_code(&eq)).expect("tapes")
    }

    #[test]
    fn bytes_give_back_tapes_that_evaluate_bit_for_bit_alike() {
        let tapes = paper_tapes();
        let read = ModelTapes::from_bytes(&tapes.to_bytes()).expect("reads");
        assert_eq!(read.ignorable, tapes.ignorable);
        assert_eq!(read.np, tapes.np);
        for (a, b) in [
            (&tapes.mass_forcing, &read.mass_forcing),
            (&tapes.residual, &read.residual),
        ] {
            let inputs: Vec<f64> = (0..a.inputs()).map(|k| 0.1 + 0.37 * k as f64).collect();
            let (mut out_a, mut out_b) = (vec![0.0; a.outputs()], vec![0.0; b.outputs()]);
            a.eval(&inputs, &mut Vec::new(), &mut out_a);
            b.eval(&inputs, &mut Vec::new(), &mut out_b);
            assert!(out_a.iter().any(|x| *x != 0.0));
            assert_eq!(
                out_a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                out_b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
        assert_eq!(read.to_bytes(), tapes.to_bytes());
    }

    #[test]
    fn malformed_bytes_are_an_error_not_a_panic() {
        let bytes = paper_tapes().to_bytes();
        assert!(ModelTapes::from_bytes(b"").is_err());
        assert!(ModelTapes::from_bytes(b"tapes/0\n").is_err());
        // Every truncation, and a byte past the end.
        for end in (0..bytes.len()).step_by(97) {
            let e = ModelTapes::from_bytes(&bytes[..end]).expect_err("truncated");
            assert!(e.contains("end early") || e.contains("not a file"), "{e}");
        }
        let why = ModelTapes::from_bytes(&ModelTapes::none("M depends on `t`")).unwrap_err();
        assert_eq!(why, "M depends on `t`");
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(
            ModelTapes::from_bytes(&longer)
                .unwrap_err()
                .contains("after")
        );
        // Flipping any one byte never panics (it may still read as valid tapes).
        for k in (MAGIC.len()..bytes.len()).step_by(13) {
            let mut flipped = bytes.clone();
            flipped[k] ^= 0xA5;
            let _ = ModelTapes::from_bytes(&flipped);
        }
    }
}
