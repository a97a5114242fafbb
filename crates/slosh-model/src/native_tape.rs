//! A tape compiled to machine code at run time (Cranelift), for specs read without a rebuild:
//! the same operations, in the same order, as [`lagrange_derive::tape::Tape::eval`] over
//! `f64`, at about the speed of the generated code instead of an interpreter's.
//!
//! The compiled function takes a pointer to the inputs and one to the outputs; it reads and
//! writes nothing else, and [`NativeTape::eval`] checks both lengths before it calls it.

use cranelift_codegen::ir::{AbiParam, InstBuilder, MemFlagsData, Signature, Value, types};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module, default_libcall_names};
use lagrange_derive::expr::Func;
use lagrange_derive::tape::{Op, Tape};
use std::sync::Mutex;

/// The compiled function: inputs, outputs.
type Compiled = unsafe extern "C" fn(*const f64, *mut f64);

/// A tape as machine code.
pub struct NativeTape {
    function: Compiled,
    inputs: usize,
    outputs: usize,
    /// Owns the code `function` points into; freed on drop (a `Mutex` only to make it `Sync`:
    /// nothing touches the module after compilation but the drop).
    module: Mutex<Option<JITModule>>,
}

impl Drop for NativeTape {
    fn drop(&mut self) {
        let module = self.module.get_mut().ok().and_then(Option::take);
        if let Some(module) = module {
            // SAFETY: `function` is private to this value, which is being dropped: no call of
            // it is running (`eval` borrows self) and none can follow.
            unsafe { module.free_memory() }
        }
    }
}

extern "C" fn sin(x: f64) -> f64 {
    x.sin()
}
extern "C" fn cos(x: f64) -> f64 {
    x.cos()
}
extern "C" fn tan(x: f64) -> f64 {
    x.tan()
}
extern "C" fn exp(x: f64) -> f64 {
    x.exp()
}
extern "C" fn ln(x: f64) -> f64 {
    x.ln()
}
extern "C" fn powf(x: f64, y: f64) -> f64 {
    x.powf(y)
}
extern "C" fn powi(x: f64, n: i32) -> f64 {
    x.powi(n)
}

/// The functions the compiled code calls, by the names it imports them under.
const IMPORTS: [(&str, *const u8); 7] = [
    ("slosh_sin", sin as *const u8),
    ("slosh_cos", cos as *const u8),
    ("slosh_tan", tan as *const u8),
    ("slosh_exp", exp as *const u8),
    ("slosh_ln", ln as *const u8),
    ("slosh_powf", powf as *const u8),
    ("slosh_powi", powi as *const u8),
];

/// Integer powers up to this are multiplications (as `powi` does); larger ones call `powi`.
const MAX_UNROLLED_POWER: u32 = 16;

impl NativeTape {
    /// Compiles `tape` for this machine; an error says why it cannot be (an unsupported
    /// processor, say), and the caller keeps the interpreted tape.
    pub fn compile(tape: &Tape) -> Result<NativeTape, String> {
        NativeTape::build(tape, false)
    }

    /// Compiles the values of `tape` and their derivatives along a direction: it takes the
    /// inputs, then their tangents, and gives the outputs, then theirs (the `Dual64`
    /// evaluation of the tape, as machine code).
    pub fn compile_tangent(tape: &Tape) -> Result<NativeTape, String> {
        NativeTape::build(tape, true)
    }

    fn build(tape: &Tape, tangent: bool) -> Result<NativeTape, String> {
        let mut flags = settings::builder();
        // The verifier checks the IR a front end builds; this one's is straight-line loads,
        // arithmetic, calls and stores, checked by the tests against the interpreter.
        // Tangents are compiled in every process that traces a curve and evaluated a few
        // thousand times: the single-pass register allocator compiles them in under half the
        // time (the paper's model 4.2–4.5 → 1.8–2.0 ms, four modes 16.9–18.9 → 5.8 ms) for code
        // 10–19% slower, a gain below ~6000 evaluations (docs/performance.md, "Specs at run
        // time"). The tapes of a spec read at run time serve every evaluation of its field:
        // there the better allocation pays.
        let allocator = if tangent {
            "single_pass"
        } else {
            "backtracking"
        };
        for (name, value) in [
            ("opt_level", "speed"),
            ("use_colocated_libcalls", "false"),
            ("enable_verifier", "false"),
            ("regalloc_algorithm", allocator),
        ] {
            flags.set(name, value).map_err(|e| e.to_string())?;
        }
        let isa = cranelift_native::builder()
            .map_err(|e| e.to_string())?
            .finish(settings::Flags::new(flags))
            .map_err(|e| e.to_string())?;
        let mut builder = JITBuilder::with_isa(isa, default_libcall_names());
        for (name, address) in IMPORTS {
            builder.symbol(name, address);
        }
        let mut module = JITModule::new(builder);
        let id = define(&mut module, tape, tangent)?;
        module.finalize_definitions().map_err(|e| e.to_string())?;
        let code = module.get_finalized_function(id);
        // SAFETY: `code` is the entry of the function just defined with the signature
        // (pointer, pointer) → (), which is `Compiled`'s.
        let function = unsafe { std::mem::transmute::<*const u8, Compiled>(code) };
        Ok(NativeTape {
            function,
            inputs: tape.inputs() * (1 + usize::from(tangent)),
            outputs: tape.outputs() * (1 + usize::from(tangent)),
            module: Mutex::new(Some(module)),
        })
    }

    /// Evaluates every output at `inputs` into `out`.
    pub fn eval(&self, inputs: &[f64], out: &mut [f64]) {
        assert_eq!(inputs.len(), self.inputs, "one value per input");
        assert_eq!(out.len(), self.outputs, "one place per output");
        // SAFETY: the function reads `self.inputs` values from the first pointer and writes
        // `self.outputs` values to the second, and nothing else; both lengths were checked.
        unsafe { (self.function)(inputs.as_ptr(), out.as_mut_ptr()) }
    }
}

/// Declares and defines the tape's function in `module`: its values, and with `tangent` also
/// their derivatives along a direction (forward mode: the inputs' tangents follow their
/// values, the outputs' tangents theirs).
fn define(module: &mut JITModule, tape: &Tape, tangent: bool) -> Result<FuncId, String> {
    let pointer = module.target_config().pointer_type();
    let mut signature = module.make_signature();
    signature.params.push(AbiParam::new(pointer));
    signature.params.push(AbiParam::new(pointer));
    let id = module
        .declare_function("tape", Linkage::Export, &signature)
        .map_err(|e| e.to_string())?;
    let unary = call_signature(module, &[types::F64]);
    let binary = call_signature(module, &[types::F64, types::F64]);
    let integer = call_signature(module, &[types::F64, types::I32]);
    let mut imports = Vec::new();
    for (name, _) in IMPORTS {
        let sig = match name {
            "slosh_powf" => &binary,
            "slosh_powi" => &integer,
            _ => &unary,
        };
        imports.push(
            module
                .declare_function(name, Linkage::Import, sig)
                .map_err(|e| e.to_string())?,
        );
    }

    let mut context = module.make_context();
    context.func.signature = signature;
    let mut builder_context = FunctionBuilderContext::new();
    let mut b = FunctionBuilder::new(&mut context.func, &mut builder_context);
    let imported: Vec<_> = imports
        .iter()
        .map(|&f| module.declare_func_in_func(f, b.func))
        .collect();
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    b.switch_to_block(entry);
    b.seal_block(entry);
    let (input, output) = (b.block_params(entry)[0], b.block_params(entry)[1]);
    let mut e = Emitter { b, imported, input };
    let flags = MemFlagsData::trusted();
    let offset = |k: usize| i32::try_from(8 * k).expect("tapes are far smaller than 2 GiB");

    // Each slot's value, and its tangent (None where it is zero: constants and what only
    // they feed).
    let mut values: Vec<Value> = Vec::with_capacity(tape.ops().len());
    let mut tangents: Vec<Option<Value>> = Vec::with_capacity(tape.ops().len());
    for op in tape.ops() {
        let v = e.value(tape, op, &values);
        let d = match *op {
            _ if !tangent => None,
            Op::Input(i) => Some(e.load(tape.inputs() + i)),
            _ => e.tangent(tape, op, v, &values, &tangents),
        };
        values.push(v);
        tangents.push(d);
    }
    let outputs = tape.output_slots();
    for (k, &slot) in outputs.iter().enumerate() {
        e.b.ins().store(flags, values[slot], output, offset(k));
        if tangent {
            let d = tangents[slot].unwrap_or_else(|| e.b.ins().f64const(0.0));
            e.b.ins().store(flags, d, output, offset(outputs.len() + k));
        }
    }
    e.b.ins().return_(&[]);
    e.b.finalize(module.target_config());
    module
        .define_function(id, &mut context)
        .map_err(|e| e.to_string())?;
    module.clear_context(&mut context);
    Ok(id)
}

/// The function under construction, the functions it may call and its inputs' address.
struct Emitter<'a> {
    b: FunctionBuilder<'a>,
    imported: Vec<cranelift_codegen::ir::FuncRef>,
    input: Value,
}

impl Emitter<'_> {
    /// The k-th input value.
    fn load(&mut self, k: usize) -> Value {
        let offset = i32::try_from(8 * k).expect("tapes are far smaller than 2 GiB");
        let flags = MemFlagsData::trusted();
        self.b.ins().load(types::F64, flags, self.input, offset)
    }

    fn call(&mut self, name: &str, args: &[Value]) -> Value {
        let k = IMPORTS
            .iter()
            .position(|(n, _)| *n == name)
            .expect("imported");
        let inst = self.b.ins().call(self.imported[k], args);
        self.b.inst_results(inst)[0]
    }

    fn constant(&mut self, c: f64) -> Value {
        self.b.ins().f64const(c)
    }

    /// The value of `op`.
    fn value(&mut self, tape: &Tape, op: &Op, values: &[Value]) -> Value {
        match *op {
            Op::Input(i) => self.load(i),
            Op::Const(c) => self.constant(c),
            Op::Sum(c, start, end) => {
                let mut acc = self.constant(c);
                for &(w, s) in &tape.terms()[start..end] {
                    let term = self.scaled(w, values[s]);
                    acc = self.b.ins().fadd(acc, term);
                }
                acc
            }
            Op::Product(c, start, end) => {
                let mut acc = self.constant(c);
                for &(s, n) in &tape.factors()[start..end] {
                    let factor = self.powi(values[s], n);
                    acc = self.b.ins().fmul(acc, factor);
                }
                acc
            }
            Op::Func(f, a) => {
                let a = values[a];
                match f {
                    Func::Sqrt => self.b.ins().sqrt(a),
                    Func::Sin => self.call("slosh_sin", &[a]),
                    Func::Cos => self.call("slosh_cos", &[a]),
                    Func::Tan => self.call("slosh_tan", &[a]),
                    Func::Exp => self.call("slosh_exp", &[a]),
                    Func::Ln => self.call("slosh_ln", &[a]),
                }
            }
            Op::Pow(a, e) => self.call("slosh_powf", &[values[a], values[e]]),
        }
    }

    /// The tangent of `op`, whose value is `v`: the chain rule on the operands' tangents.
    fn tangent(
        &mut self,
        tape: &Tape,
        op: &Op,
        v: Value,
        values: &[Value],
        tangents: &[Option<Value>],
    ) -> Option<Value> {
        match *op {
            Op::Input(_) | Op::Const(_) => None,
            Op::Sum(_, start, end) => {
                let mut acc: Option<Value> = None;
                for &(w, s) in &tape.terms()[start..end] {
                    if let Some(d) = tangents[s] {
                        let term = self.scaled(w, d);
                        acc = Some(match acc {
                            Some(a) => self.b.ins().fadd(a, term),
                            None => term,
                        });
                    }
                }
                acc
            }
            Op::Product(c, start, end) => {
                // (acc, d acc) through the factors: d(acc·g) = d acc·g + acc·dg.
                let mut acc = self.constant(c);
                let mut d_acc: Option<Value> = None;
                for &(s, n) in &tape.factors()[start..end] {
                    let g = self.powi(values[s], n);
                    let dg = tangents[s].map(|dx| {
                        // d(x^n) = n x^(n−1) dx.
                        let lower = self.powi(values[s], n - 1);
                        let n = self.constant(f64::from(n));
                        let slope = self.b.ins().fmul(n, lower);
                        self.b.ins().fmul(slope, dx)
                    });
                    d_acc = match (d_acc, dg) {
                        (None, None) => None,
                        (Some(da), None) => Some(self.b.ins().fmul(da, g)),
                        (None, Some(dg)) => Some(self.b.ins().fmul(acc, dg)),
                        (Some(da), Some(dg)) => {
                            let first = self.b.ins().fmul(da, g);
                            let second = self.b.ins().fmul(acc, dg);
                            Some(self.b.ins().fadd(first, second))
                        }
                    };
                    acc = self.b.ins().fmul(acc, g);
                }
                d_acc
            }
            Op::Func(f, a) => {
                let da = tangents[a]?;
                let x = values[a];
                let slope = match f {
                    Func::Sin => self.call("slosh_cos", &[x]),
                    Func::Cos => {
                        let s = self.call("slosh_sin", &[x]);
                        self.b.ins().fneg(s)
                    }
                    Func::Tan => {
                        let one = self.constant(1.0);
                        let square = self.b.ins().fmul(v, v);
                        self.b.ins().fadd(one, square)
                    }
                    Func::Exp => v,
                    Func::Ln => {
                        let one = self.constant(1.0);
                        self.b.ins().fdiv(one, x)
                    }
                    Func::Sqrt => {
                        let half = self.constant(0.5);
                        self.b.ins().fdiv(half, v)
                    }
                };
                Some(self.b.ins().fmul(slope, da))
            }
            Op::Pow(a, e) => {
                // d(a^e) = a^e (de ln a + e da / a).
                let (x, y) = (values[a], values[e]);
                let mut rate: Option<Value> = None;
                if let Some(de) = tangents[e] {
                    let ln = self.call("slosh_ln", &[x]);
                    rate = Some(self.b.ins().fmul(de, ln));
                }
                if let Some(da) = tangents[a] {
                    let ratio = self.b.ins().fdiv(da, x);
                    let term = self.b.ins().fmul(y, ratio);
                    rate = Some(match rate {
                        Some(r) => self.b.ins().fadd(r, term),
                        None => term,
                    });
                }
                rate.map(|r| self.b.ins().fmul(v, r))
            }
        }
    }

    /// w·x, without the multiplication when w is one.
    fn scaled(&mut self, w: f64, x: Value) -> Value {
        if w == 1.0 {
            x
        } else {
            let w = self.constant(w);
            self.b.ins().fmul(x, w)
        }
    }

    /// x^n for an integer n: multiplications up to [`MAX_UNROLLED_POWER`], else a call.
    fn powi(&mut self, x: Value, n: i32) -> Value {
        match n {
            0 => self.constant(1.0),
            1 => x,
            -1 => {
                let one = self.constant(1.0);
                self.b.ins().fdiv(one, x)
            }
            2 => self.b.ins().fmul(x, x),
            _ if n.unsigned_abs() <= MAX_UNROLLED_POWER => {
                let p = power(&mut self.b, x, n.unsigned_abs());
                if n < 0 {
                    let one = self.constant(1.0);
                    self.b.ins().fdiv(one, p)
                } else {
                    p
                }
            }
            _ => {
                let n = self.b.ins().iconst(types::I32, i64::from(n));
                self.call("slosh_powi", &[x, n])
            }
        }
    }
}

/// x^n by squaring, n ≥ 1.
fn power(b: &mut FunctionBuilder, x: Value, n: u32) -> Value {
    let mut result: Option<Value> = None;
    let (mut base, mut n) = (x, n);
    loop {
        if n & 1 == 1 {
            result = Some(match result {
                Some(r) => b.ins().fmul(r, base),
                None => base,
            });
        }
        n >>= 1;
        if n == 0 {
            return result.expect("n ≥ 1");
        }
        base = b.ins().fmul(base, base);
    }
}

fn call_signature(module: &JITModule, params: &[types::Type]) -> Signature {
    let mut signature = module.make_signature();
    signature
        .params
        .extend(params.iter().map(|&t| AbiParam::new(t)));
    signature.returns.push(AbiParam::new(types::F64));
    signature
}

#[cfg(test)]
mod tests {
    use super::NativeTape;
    use lagrange_derive::expr::{Func, Graph, Rational};
    use lagrange_derive::tape::Tape;
    use num_dual::Dual64;

    /// Every kind of operation, compiled, against the interpreter and against the graph's own
    /// evaluation, at points spread over several decades.
    #[test]
    fn compiled_tapes_agree_with_the_interpreter() {
        let mut g = Graph::new();
        let (x, y, z) = (g.symbol("x"), g.symbol("y"), g.symbol("z"));
        let mut roots = Vec::new();
        for f in Func::ALL {
            roots.push(g.func(f, x));
        }
        for n in [2, 3, -1, -2, 7, 16, 17, -23, 40] {
            roots.push(g.powi(y, n));
        }
        roots.push(g.pow(x, y));
        let third = g.constant(Rational::new(1, 3));
        roots.push(g.pow(z, third));
        let weighted = g.linear_combination(&[
            (Rational::new(3, 2), x),
            (Rational::integer(-1), y),
            (Rational::new(-7, 5), roots[0]),
        ]);
        roots.push(weighted);
        let c = g.constant(Rational::new(5, 4));
        let scaled = g.product(&[c, x, roots[1], roots[7]]);
        roots.push(scaled);
        let tape =
            Tape::new(&g, &roots, &[0, 1, 2].map(lagrange_derive::expr::SymbolId)).expect("inputs");
        let native = NativeTape::compile(&tape).expect("this machine has a code generator");
        let tangent = NativeTape::compile_tangent(&tape).expect("a code generator");
        for point in [
            [0.3, 1.7, 2.0],
            [1.2e-3, 0.5, 9.0e3],
            [2.5, 1.3e1, 1e-8],
            [0.9, -1.1, 3.0],
        ] {
            let mut interpreted = vec![0.0; tape.outputs()];
            tape.eval(&point, &mut Vec::new(), &mut interpreted);
            let mut compiled = vec![0.0; tape.outputs()];
            native.eval(&point, &mut compiled);
            let reference = g.eval(&roots, &point);
            for (k, ((a, b), r)) in compiled
                .iter()
                .zip(&interpreted)
                .zip(&reference)
                .enumerate()
            {
                let scale = a.abs().max(1e-300);
                assert!(
                    (a - b).abs() <= 1e-13 * scale && (a - r).abs() <= 1e-13 * scale,
                    "output {k} at {point:?}: compiled {a}, interpreted {b}, graph {r}"
                );
            }
            // Along a direction: against dual numbers through the interpreter.
            let direction = [0.7, -1.3, 0.4];
            let duals: Vec<Dual64> = (0..3)
                .map(|i| Dual64::new(point[i], direction[i]))
                .collect();
            let mut expected = vec![Dual64::from(0.0); tape.outputs()];
            tape.eval(&duals, &mut Vec::new(), &mut expected);
            let mut both = vec![0.0; 2 * tape.outputs()];
            tangent.eval(&[point, direction].concat(), &mut both);
            let (values, derivatives) = both.split_at(tape.outputs());
            for (k, e) in expected.iter().enumerate() {
                let close =
                    |a: f64, b: f64| (a - b).abs() <= 1e-13 * a.abs().max(b.abs()).max(1e-300);
                assert!(
                    close(values[k], e.re) && close(derivatives[k], e.eps),
                    "output {k} at {point:?}: ({}, {}) against dual ({}, {})",
                    values[k],
                    derivatives[k],
                    e.re,
                    e.eps
                );
            }
        }
    }
}
