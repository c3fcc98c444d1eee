//! A CSE'd [`Program`] compiled to a register tape: the straight-line code
//! that `kane gen` writes as Rust, run without a Rust compiler.
//!
//! Registers hold the inputs (the symbols a function reads, in a layout
//! the caller chooses), then the program's numbers, then one result per
//! instruction, so every operand is a register index and running the tape
//! is one pass of array reads and arithmetic, with no expression walking,
//! hashing or allocation once the register file has grown to size.
//!
//! [`model`] builds the tapes of a whole model: the same functions, from
//! the same expressions, that the generated module has.

pub mod model;

use crate::Error;
use crate::cse::{Op, Operand, Program};
use crate::expr::{Func, Number, Symbol};
use rustc_hash::FxHashMap;

/// One instruction: its operands are register indices, its result the
/// next register.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Instr {
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Powi(u32, i32),
    Powf(u32, u32),
    Sqrt(u32),
    Func(Func, u32),
    Atan2(u32, u32),
}

/// A compiled straight-line program.
#[derive(Clone, Debug)]
pub struct Tape {
    /// How many input registers come first.
    inputs: usize,
    /// The numbers, in the registers after the inputs.
    numbers: Vec<f64>,
    code: Vec<Instr>,
    /// The register of each output.
    outputs: Vec<u32>,
}

impl Tape {
    /// Compiles `prog`, reading each symbol from the input register
    /// `slot(symbol)` of `inputs`. A symbol without a slot, an external
    /// function (it needs a host's code) or a number out of the range of
    /// `f64` is an error.
    pub fn compile(prog: &Program, inputs: usize, slot: impl Fn(Symbol) -> Option<usize>) -> Result<Tape, Error> {
        let mut numbers = Vec::new();
        let mut numbered: FxHashMap<Number, u32> = FxHashMap::default();
        for op in &prog.instrs {
            for o in operands(op)? {
                if let Operand::Num(n) = o {
                    let x = n.to_f64();
                    if !x.is_finite() {
                        return Err(Error::Model(format!(
                            "a coefficient of the equations is {x}, out of the range of f64"
                        )));
                    }
                    numbered.entry(n).or_insert_with(|| {
                        numbers.push(x);
                        (inputs + numbers.len() - 1) as u32
                    });
                }
            }
        }
        // Outputs may be bare numbers too.
        for &o in &prog.outputs {
            if let Operand::Num(n) = o {
                let x = n.to_f64();
                numbered.entry(n).or_insert_with(|| {
                    numbers.push(x);
                    (inputs + numbers.len() - 1) as u32
                });
            }
        }
        let base = inputs + numbers.len();
        let register = |o: Operand| -> Result<u32, Error> {
            Ok(match o {
                Operand::Num(n) => numbered[&n],
                Operand::Sym(s) => {
                    slot(s).ok_or_else(|| Error::Model(format!("`{s}` has no place in the compiled equations")))? as u32
                }
                Operand::Tmp(i) => (base + i as usize) as u32,
            })
        };
        let code = prog
            .instrs
            .iter()
            .map(|op| {
                let r = &register;
                Ok(match op {
                    Op::Add(a, b) => Instr::Add(r(*a)?, r(*b)?),
                    Op::Sub(a, b) => Instr::Sub(r(*a)?, r(*b)?),
                    Op::Mul(a, b) => Instr::Mul(r(*a)?, r(*b)?),
                    Op::Div(a, b) => Instr::Div(r(*a)?, r(*b)?),
                    Op::Neg(a) => Instr::Neg(r(*a)?),
                    Op::Powi(a, n) => Instr::Powi(r(*a)?, *n),
                    Op::Powf(a, b) => Instr::Powf(r(*a)?, r(*b)?),
                    Op::Sqrt(a) => Instr::Sqrt(r(*a)?),
                    Op::Func(f, a) => Instr::Func(*f, r(*a)?),
                    Op::Atan2(y, x) => Instr::Atan2(r(*y)?, r(*x)?),
                    Op::Ext { .. } => unreachable!("refused by `operands`"),
                })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let outputs = prog.outputs.iter().map(|&o| register(o)).collect::<Result<_, _>>()?;
        Ok(Tape {
            inputs,
            numbers,
            code,
            outputs,
        })
    }

    /// The number of outputs.
    pub fn len(&self) -> usize {
        self.outputs.len()
    }

    /// Whether the tape has no outputs.
    pub fn is_empty(&self) -> bool {
        self.outputs.is_empty()
    }

    /// The number of instructions (the operation count after CSE).
    pub fn op_count(&self) -> usize {
        self.code.len()
    }

    /// Runs the tape on `inputs` (as many as it was compiled for), writing
    /// its outputs to `out`; `registers` is scratch space, kept between
    /// calls so that it is allocated once.
    pub fn run(&self, inputs: &[f64], registers: &mut Vec<f64>, out: &mut [f64]) {
        assert_eq!(inputs.len(), self.inputs, "the tape's inputs");
        assert_eq!(out.len(), self.outputs.len(), "the tape's outputs");
        registers.clear();
        registers.reserve(self.inputs + self.numbers.len() + self.code.len());
        registers.extend_from_slice(inputs);
        registers.extend_from_slice(&self.numbers);
        for instr in &self.code {
            let r = registers.as_slice();
            let at = |i: u32| r[i as usize];
            let v = match *instr {
                Instr::Add(a, b) => at(a) + at(b),
                Instr::Sub(a, b) => at(a) - at(b),
                Instr::Mul(a, b) => at(a) * at(b),
                Instr::Div(a, b) => at(a) / at(b),
                Instr::Neg(a) => -at(a),
                Instr::Powi(a, n) => at(a).powi(n),
                Instr::Powf(a, b) => at(a).powf(at(b)),
                Instr::Sqrt(a) => at(a).sqrt(),
                Instr::Func(f, a) => f.apply(at(a)),
                Instr::Atan2(y, x) => at(y).atan2(at(x)),
            };
            registers.push(v);
        }
        for (o, &k) in out.iter_mut().zip(&self.outputs) {
            *o = registers[k as usize];
        }
    }
}

/// The operands of `op`, or an error for an external function.
fn operands(op: &Op) -> Result<Vec<Operand>, Error> {
    Ok(match op {
        Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Powf(a, b) | Op::Atan2(a, b) => {
            vec![*a, *b]
        }
        Op::Neg(a) | Op::Powi(a, _) | Op::Sqrt(a) | Op::Func(_, a) => vec![*a],
        Op::Ext { f, .. } => {
            return Err(Error::Model(format!(
                "external function `{}` is host code, which only a compiled model has: use `kane gen` \
                 and the runtime for this model",
                f.name()
            )));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::Values;
    use crate::expr::{Expr, SymKind};

    #[test]
    fn a_tape_computes_what_the_program_does() {
        let (x, y) = (
            Symbol::new("x", SymKind::Coordinate),
            Symbol::new("y", SymKind::Constant),
        );
        let (ex, ey) = (Expr::sym(x), Expr::sym(y));
        let outputs = [
            (ex.sin() * ey + Expr::int(3)).pow(Expr::int(2)) / (ey.cos() - Expr::rational(1, 3)),
            ey.atan2(ex) - ex.sqrt() + ex.pow(Expr::rational(3, 2)) + (-ex).exp(),
            Expr::rational(5, 4),
        ];
        let prog = Program::new(&outputs);
        let tape = Tape::compile(&prog, 2, |s| [x, y].iter().position(|&v| v == s)).expect("compiles");
        let mut values = Values::new();
        let (vx, vy) = (0.7, -1.3);
        values.set(x, vx);
        values.set(y, vy);
        let expected = prog.eval(&values).expect("evaluates");
        let (mut registers, mut out) = (Vec::new(), [0.0; 3]);
        tape.run(&[vx, vy], &mut registers, &mut out);
        assert_eq!(out.to_vec(), expected, "the same operations in the same order");
        let by_hand = (vx.sin() * vy + 3.0).powi(2) / (vy.cos() - 1.0 / 3.0);
        assert!((out[0] - by_hand).abs() < 1e-14 * by_hand.abs());
        assert_eq!(out[2], 1.25);
        assert_eq!(tape.op_count(), prog.op_count());
    }

    #[test]
    fn an_unplaced_symbol_is_an_error() {
        let x = Symbol::new("x", SymKind::Coordinate);
        let prog = Program::new(&[Expr::sym(x).sin()]);
        let err = Tape::compile(&prog, 0, |_| None).expect_err("x has no slot");
        assert!(err.to_string().contains("`x`"), "{err}");
    }
}
