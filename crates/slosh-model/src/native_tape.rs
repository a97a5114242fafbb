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
        let mut flags = settings::builder();
        for (name, value) in [("opt_level", "speed"), ("use_colocated_libcalls", "false")] {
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
        let id = define(&mut module, tape)?;
        module.finalize_definitions().map_err(|e| e.to_string())?;
        let code = module.get_finalized_function(id);
        // SAFETY: `code` is the entry of the function just defined with the signature
        // (pointer, pointer) → (), which is `Compiled`'s.
        let function = unsafe { std::mem::transmute::<*const u8, Compiled>(code) };
        Ok(NativeTape {
            function,
            inputs: tape.inputs(),
            outputs: tape.outputs(),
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

/// Declares and defines the tape's function in `module`.
fn define(module: &mut JITModule, tape: &Tape) -> Result<FuncId, String> {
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
    let call = |b: &mut FunctionBuilder, name: &str, args: &[Value]| -> Value {
        let k = IMPORTS
            .iter()
            .position(|(n, _)| *n == name)
            .expect("imported");
        let inst = b.ins().call(imported[k], args);
        b.inst_results(inst)[0]
    };
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    b.switch_to_block(entry);
    b.seal_block(entry);
    let (input, output) = (b.block_params(entry)[0], b.block_params(entry)[1]);
    let flags = MemFlagsData::trusted();
    let offset = |k: usize| i32::try_from(8 * k).expect("tapes are far smaller than 2 GiB");

    let mut values: Vec<Value> = Vec::with_capacity(tape.ops().len());
    for op in tape.ops() {
        let v = match *op {
            Op::Input(i) => b.ins().load(types::F64, flags, input, offset(i)),
            Op::Const(c) => b.ins().f64const(c),
            Op::Sum(c, start, end) => {
                let mut acc = b.ins().f64const(c);
                for &(w, s) in &tape.terms()[start..end] {
                    let term = if w == 1.0 {
                        values[s]
                    } else {
                        let w = b.ins().f64const(w);
                        b.ins().fmul(values[s], w)
                    };
                    acc = b.ins().fadd(acc, term);
                }
                acc
            }
            Op::Product(c, start, end) => {
                let mut acc = b.ins().f64const(c);
                for &(s, n) in &tape.factors()[start..end] {
                    let x = values[s];
                    let factor = match n {
                        1 => x,
                        -1 => {
                            let one = b.ins().f64const(1.0);
                            b.ins().fdiv(one, x)
                        }
                        2 => b.ins().fmul(x, x),
                        _ if n.unsigned_abs() <= MAX_UNROLLED_POWER => {
                            let p = power(&mut b, x, n.unsigned_abs());
                            if n < 0 {
                                let one = b.ins().f64const(1.0);
                                b.ins().fdiv(one, p)
                            } else {
                                p
                            }
                        }
                        _ => {
                            let n = b.ins().iconst(types::I32, i64::from(n));
                            call(&mut b, "slosh_powi", &[x, n])
                        }
                    };
                    acc = b.ins().fmul(acc, factor);
                }
                acc
            }
            Op::Func(f, a) => {
                let a = values[a];
                match f {
                    Func::Sqrt => b.ins().sqrt(a),
                    Func::Sin => call(&mut b, "slosh_sin", &[a]),
                    Func::Cos => call(&mut b, "slosh_cos", &[a]),
                    Func::Tan => call(&mut b, "slosh_tan", &[a]),
                    Func::Exp => call(&mut b, "slosh_exp", &[a]),
                    Func::Ln => call(&mut b, "slosh_ln", &[a]),
                }
            }
            Op::Pow(a, e) => call(&mut b, "slosh_powf", &[values[a], values[e]]),
        };
        values.push(v);
    }
    for (k, &slot) in tape.output_slots().iter().enumerate() {
        b.ins().store(flags, values[slot], output, offset(k));
    }
    b.ins().return_(&[]);
    b.finalize(module.target_config());
    module
        .define_function(id, &mut context)
        .map_err(|e| e.to_string())?;
    module.clear_context(&mut context);
    Ok(id)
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

    /// Every kind of operation, compiled, against the interpreter and against the graph's own
    /// evaluation, at points spread over several decades.
    #[test]
    fn compiled_tapes_agree_with_the_interpreter() {
        let mut g = Graph::new();
        let (x, y, z) = (g.symbol("x"), g.symbol("y"), g.symbol("z"));
        let mut roots = Vec::new();
        for f in [
            Func::Sin,
            Func::Cos,
            Func::Tan,
            Func::Exp,
            Func::Ln,
            Func::Sqrt,
        ] {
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
        }
    }
}
