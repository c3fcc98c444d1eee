//! A model run straight from its file: the compiled tapes of
//! [`kane_codegen::tape::model`] behind the runtime's [`System`], on
//! vectors, so that `kane simulate` integrates a model with the same
//! integrators and driver as generated code, and without a Rust compiler.

use kane_codegen::Error;
use kane_codegen::model::Built;
use kane_codegen::tape::Tape;
use kane_codegen::tape::model::Compiled;
use kane_runtime::nalgebra::{DMatrix, DVector};
use kane_runtime::{ProjectError, Residuals, SolveError, System, project_dynamic, solve_dynamic};
use std::cell::RefCell;

/// The tapes' inputs and registers, reused from call to call.
#[derive(Default)]
struct Scratch {
    inputs: Vec<f64>,
    registers: Vec<f64>,
}

/// A built model with its constants' values, evaluated from tapes.
pub struct Interpreted {
    compiled: Compiled,
    nq: usize,
    nu: usize,
    nc: usize,
    /// Each checked block of `W`, described for
    /// [`SolveError::SingularKinematics`] (which takes a `'static` name,
    /// as generated code's constants are).
    checks: Vec<&'static str>,
    scratch: RefCell<Scratch>,
}

impl Interpreted {
    /// Compiles `b` with its constants at `constants` (in the order of
    /// [`Built::constants`]).
    pub fn new(b: &Built, constants: &[f64]) -> Result<Interpreted, Error> {
        let compiled = Compiled::new(b)?;
        let eq = &b.equations;
        let mut inputs = vec![0.0; compiled.layout.len()];
        inputs[compiled.layout.constants.clone()].copy_from_slice(constants);
        // Leaked once per model read: a handful of short strings.
        let checks = compiled
            .checks
            .iter()
            .map(|c| {
                let names: Vec<String> = c.speeds.iter().map(|s| format!("`{s}`")).collect();
                &*Box::leak(format!("the definitions of {}", names.join(", ")).into_boxed_str())
            })
            .collect();
        Ok(Interpreted {
            nq: eq.coordinates.len(),
            nu: eq.speeds.len(),
            nc: eq.constraints.len(),
            compiled,
            checks,
            scratch: RefCell::new(Scratch {
                inputs,
                registers: Vec::new(),
            }),
        })
    }

    /// The size of the state `(q, u)`.
    pub fn nx(&self) -> usize {
        self.nq + self.nu
    }

    /// Runs `tape` at `(t, q, u, r)` and the speeds' rates `udot`.
    fn run(&self, tape: &Tape, t: f64, q: &[f64], u: &[f64], r: &[f64], udot: &[f64]) -> Vec<f64> {
        let s = &mut *self.scratch.borrow_mut();
        let l = &self.compiled.layout;
        s.inputs[l.t] = t;
        s.inputs[l.q.clone()].copy_from_slice(q);
        s.inputs[l.u.clone()].copy_from_slice(u);
        s.inputs[l.r.clone()].copy_from_slice(r);
        s.inputs[l.udot.clone()].copy_from_slice(udot);
        let mut out = vec![0.0; tape.len()];
        tape.run(&s.inputs, &mut s.registers, &mut out);
        out
    }

    /// `run` at a state `x = (q, u)`, with the rates unknown (zero; only
    /// outputs read them).
    fn at(&self, tape: &Tape, t: f64, x: &[f64], r: &[f64]) -> Vec<f64> {
        let (q, u) = x.split_at(self.nq);
        self.run(tape, t, q, u, r, &vec![0.0; self.nu])
    }

    /// A matrix of `rows` from the row-major start of `v`, and the rest.
    fn matrix(v: &[f64], rows: usize, cols: usize) -> (DMatrix<f64>, DVector<f64>) {
        let (m, rest) = v.split_at(rows * cols);
        (DMatrix::from_row_slice(rows, cols, m), DVector::from_column_slice(rest))
    }

    /// `M` and `f` at `(t, x)`.
    fn mass_forcing(&self, t: f64, x: &[f64], r: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        Self::matrix(&self.at(&self.compiled.mass_forcing, t, x, r), self.nu, self.nu)
    }

    /// The outputs at `(t, x)` with the speeds' rates `udot`.
    pub fn outputs(&self, t: f64, x: &[f64], r: &[f64], udot: &[f64]) -> Vec<f64> {
        let (q, u) = x.split_at(self.nq);
        self.run(&self.compiled.outputs, t, q, u, r, udot)
    }

    /// The kinetic energy and the potential energy of gravity and the
    /// springs at `(t, x)`.
    pub fn energy(&self, t: f64, x: &[f64], r: &[f64]) -> (f64, f64) {
        let e = self.at(&self.compiled.energy, t, x, r);
        (e[0], e[1])
    }

    /// Fails where a checked block of `W` is singular to working precision.
    fn regular(&self, t: f64, x: &[f64], r: &[f64]) -> Result<(), SolveError> {
        if self.checks.is_empty() {
            return Ok(());
        }
        let values = self.at(&self.compiled.kinematic_checks, t, x, r);
        for ((pair, check), name) in values.chunks(2).zip(&self.compiled.checks).zip(&self.checks) {
            // Written so that a NaN fails the test too.
            let regular = pair[0] * pair[0] > check.threshold * pair[1];
            if !regular {
                return Err(SolveError::SingularKinematics(name));
            }
        }
        Ok(())
    }

    /// `g` and `∂g/∂q` at `q`.
    fn position(&self, t: f64, q: &[f64], r: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        let nh = self.compiled.nh;
        let v = self.run(
            &self.compiled.position_constraints,
            t,
            q,
            &vec![0.0; self.nu],
            r,
            &vec![0.0; self.nu],
        );
        let (g, jac) = v.split_at(nh);
        (DVector::from_column_slice(g), DMatrix::from_row_slice(nh, self.nq, jac))
    }

    /// `A` and `b` of `A u + b = 0` at `(q, u)`.
    fn velocity(&self, t: f64, q: &[f64], u: &[f64], r: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let v = self.run(&self.compiled.velocity_constraints, t, q, u, r, &vec![0.0; self.nu]);
        Self::matrix(&v, self.nc, self.nu)
    }
}

impl System<Vec<f64>, Vec<f64>, Vec<f64>> for Interpreted {
    fn rhs(&self, t: f64, x: &Vec<f64>, r: &Vec<f64>) -> Result<(Vec<f64>, Vec<f64>), SolveError> {
        self.regular(t, x, r)?;
        let mut dx = self.at(&self.compiled.kinematics, t, x, r);
        let (m, f) = self.mass_forcing(t, x, r);
        let v = self.at(&self.compiled.acceleration_constraints, t, x, r);
        let (a, c) = Self::matrix(&v, self.nc, self.nu);
        let (ud, lambda) = solve_dynamic(&m, &f, &a, &c)?;
        dx.extend(ud.iter());
        Ok((dx, lambda.as_slice().to_vec()))
    }

    fn residuals(&self, t: f64, x: &Vec<f64>, r: &Vec<f64>) -> Residuals {
        let (q, u) = x.split_at(self.nq);
        let (g, _) = self.position(t, q, r);
        let (a, b) = self.velocity(t, q, u, r);
        let v = a * DVector::from_column_slice(u) + b;
        Residuals::of(g.as_slice(), v.as_slice())
    }

    fn project(&self, t: f64, x: &mut Vec<f64>, r: &Vec<f64>, tol: f64) -> Result<Residuals, ProjectError> {
        let (q, u) = x.split_at_mut(self.nq);
        project_dynamic(
            |q| self.position(t, q, r),
            |q, u| {
                let xu: Vec<f64> = q.iter().chain(u).copied().collect();
                let (m, _) = self.mass_forcing(t, &xu, r);
                let (a, b) = self.velocity(t, q, u, r);
                (m, a, b)
            },
            q,
            u,
            tol,
        )
    }
}
