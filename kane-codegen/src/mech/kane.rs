//! Kane's method: generalized active and inertia forces, the mass matrix and
//! forcing, and constraints with their multipliers.
//!
//! Constraints use the augmented form
//!
//! ```text
//! M(q,t) u' = f(q,u,t,r) + Aᵀ λ,     A(q,t) u' = c(q,u,t)
//! ```
//!
//! with every speed kept and one multiplier per constraint row, rather than
//! Kane's reduction to independent speeds. The reasons: the multipliers are
//! exactly the constraint forces the knee reports (a row `n · v_P = 0` makes
//! `λ` the force along `n` at `P`, in newtons), the equations stay small (no
//! symbolic inverse of the dependent block), and the numeric solve each step
//! is one dense factorisation of size `n + m`. The reduced equations, where
//! needed, come from [`crate::linearize`].

use super::body::{Load, Particle, RigidBody};
use super::composite;
use super::linsolve::Check;
use super::sources::{Moving, Source, Sources};
use super::system::System;
use super::vector::{Components, Vector, add3, cross3, dot3};
use crate::Error;
use crate::diff::diff;
use crate::eval::{Env, eval_many};
use crate::expr::{Expr, Number, Symbol};
use crate::subs::Substitution;
use nalgebra::{DMatrix, DVector};

/// Whether a constraint restricts speeds or the configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConstraintKind {
    /// `e(q, u, t) = 0`, linear in the speeds.
    Motion,
    /// `g(q, t) = 0`, enforced through its time derivative.
    Configuration,
}

/// A named constraint.
#[derive(Clone, Debug)]
pub struct Constraint {
    /// The multiplier's name (reported as a force or torque).
    pub multiplier: String,
    /// Which kind.
    pub kind: ConstraintKind,
    /// The constraint expression (`e` or `g`).
    pub expr: Expr,
}

/// Everything Kane's method needs: the system, the speeds and coordinates,
/// the bodies, loads and constraints.
pub struct KanesMethod<'s> {
    sys: &'s System,
    coordinates: Vec<Symbol>,
    speeds: Vec<Symbol>,
    bodies: Vec<RigidBody>,
    particles: Vec<Particle>,
    loads: Vec<Load>,
    gravity: Option<Vector>,
    constraints: Vec<Constraint>,
    form: InertiaForm,
}

/// How the bodies' share of `M` and `f` is formed; every form gives the
/// same values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InertiaForm {
    /// Whichever takes fewer operations after CSE, where both are cheap to
    /// form (up to [`COMPARED`] bodies times speeds squared); composite
    /// bodies beyond.
    #[default]
    Fewest,
    /// The textbook sums over partial velocities, `M_rs = Σ m v_r·v_s +
    /// ω_r·I·ω_s`: O(n³) for a chain of n links.
    PartialVelocities,
    /// Composite rigid bodies (`composite`): O(n²) for a chain.
    CompositeBodies,
}

/// The equations of motion, symbolically.
#[derive(Clone, Debug)]
pub struct Equations {
    /// Generalized coordinates, in order.
    pub coordinates: Vec<Symbol>,
    /// Generalized speeds, in order.
    pub speeds: Vec<Symbol>,
    /// `q'` for each coordinate, in terms of `q`, `u`, `t`.
    pub kinematics: Vec<Expr>,
    /// Where `q'` is solved from general speeds `u = W(q) q' + b`: the test
    /// of each symbolic block of `W`, to apply before trusting `q'`.
    pub kinematic_checks: Vec<Check>,
    /// Generalized active forces `F_r`.
    pub fr: Vec<Expr>,
    /// Generalized inertia forces `F_r*` (containing `u'`).
    pub fr_star: Vec<Expr>,
    /// The mass matrix `M`, symmetric, row-major.
    pub mass_matrix: Vec<Vec<Expr>>,
    /// The forcing `f` (no `u'`).
    pub forcing: Vec<Expr>,
    /// Constraint names, kinds and expressions, one per row of `A`.
    pub constraints: Vec<Constraint>,
    /// `A` in `A u + b = 0` (velocity level) and `A u' = c`.
    pub constraint_matrix: Vec<Vec<Expr>>,
    /// `b` in `A u + b = 0`.
    pub constraint_bias: Vec<Expr>,
    /// `c` in `A u' = c`.
    pub constraint_rhs: Vec<Expr>,
    /// Kinetic energy.
    pub kinetic_energy: Expr,
    /// Gravitational potential energy, zero at the origin.
    pub potential_energy: Expr,
    /// Subexpressions named by the model (its intermediate variables), for
    /// the listing and generated code: the first name of a node wins.
    pub labels: Vec<(Expr, String)>,
    /// The numbers the model wrote as decimals, which the listing prints
    /// as written (`9.81`) rather than as the exact fractions they are.
    pub decimals: Vec<Number>,
    /// What each entry of `M` and `f` is formed from.
    pub sources: Sources,
}

/// The equations evaluated at one state.
#[derive(Clone, Debug)]
pub struct Evaluated {
    /// `M`.
    pub mass_matrix: DMatrix<f64>,
    /// `f`.
    pub forcing: DVector<f64>,
    /// `A`.
    pub constraint_matrix: DMatrix<f64>,
    /// `c`.
    pub constraint_rhs: DVector<f64>,
    /// `u'`.
    pub udot: DVector<f64>,
    /// `λ`, one per constraint row.
    pub multipliers: DVector<f64>,
    /// `q'`, the coordinates' rates.
    pub qdot: DVector<f64>,
}

/// Up to this many bodies times speeds squared, [`InertiaForm::Fewest`]
/// forms the bodies' share of `M` and `f` both ways and keeps the one with
/// fewer operations; beyond it the sums over partial velocities (O(n³) for
/// a chain) would cost more time than they could save.
pub const COMPARED: usize = 4096;

/// `M` (full) and `f`.
struct MassForcing {
    mass: Vec<Vec<Expr>>,
    forcing: Vec<Expr>,
}

impl MassForcing {
    fn zero(n: usize) -> MassForcing {
        MassForcing {
            mass: vec![vec![Expr::zero(); n]; n],
            forcing: vec![Expr::zero(); n],
        }
    }

    /// The full matrix from its upper triangle.
    fn symmetric(self) -> MassForcing {
        let n = self.forcing.len();
        let mass = (0..n)
            .map(|r| (0..n).map(|s| self.mass[r.min(s)][r.max(s)]).collect())
            .collect();
        MassForcing { mass, ..self }
    }

    fn plus(&self, o: &MassForcing) -> MassForcing {
        let add = |a: &[Expr], b: &[Expr]| a.iter().zip(b).map(|(x, y)| *x + *y).collect::<Vec<_>>();
        MassForcing {
            mass: self.mass.iter().zip(&o.mass).map(|(a, b)| add(a, b)).collect(),
            forcing: add(&self.forcing, &o.forcing),
        }
    }

    /// The operations of `M`'s upper triangle and `f` after CSE.
    fn op_count(&self) -> usize {
        let mut outputs: Vec<Expr> = self
            .mass
            .iter()
            .enumerate()
            .flat_map(|(r, row)| row[r..].to_vec())
            .collect();
        outputs.extend(&self.forcing);
        crate::cse::Program::new(&outputs).op_count()
    }
}

fn speed_zero(speeds: &[Symbol], rates: bool) -> Substitution {
    Substitution::new(speeds.iter().map(|&u| {
        let s = if rates { u.rate().expect("speeds have rates") } else { u };
        (Expr::sym(s), Expr::zero())
    }))
}

impl<'s> KanesMethod<'s> {
    /// Kane's method on `sys` with the given coordinates and speeds. Every
    /// coordinate must have a kinematical differential equation in `sys`.
    pub fn new(sys: &'s System, coordinates: &[Symbol], speeds: &[Symbol]) -> KanesMethod<'s> {
        KanesMethod {
            sys,
            coordinates: coordinates.to_vec(),
            speeds: speeds.to_vec(),
            bodies: Vec::new(),
            particles: Vec::new(),
            loads: Vec::new(),
            gravity: None,
            constraints: Vec::new(),
            form: InertiaForm::Fewest,
        }
    }

    /// Chooses how the bodies' share of `M` and `f` is formed (tests
    /// compare the forms; the default is [`InertiaForm::Fewest`]).
    pub fn inertia_form(&mut self, form: InertiaForm) -> &mut Self {
        self.form = form;
        self
    }

    /// Adds a rigid body.
    pub fn body(&mut self, b: RigidBody) -> &mut Self {
        self.bodies.push(b);
        self
    }

    /// Adds a particle.
    pub fn particle(&mut self, p: Particle) -> &mut Self {
        self.particles.push(p);
        self
    }

    /// Adds a load.
    pub fn load(&mut self, l: Load) -> &mut Self {
        self.loads.push(l);
        self
    }

    /// Uniform gravity: the acceleration vector `g` acts on every mass.
    pub fn gravity(&mut self, g: Vector) -> &mut Self {
        self.gravity = Some(g);
        self
    }

    /// A motion constraint `e = 0`, `e` linear in the speeds.
    pub fn motion_constraint(&mut self, multiplier: &str, e: Expr) -> &mut Self {
        self.constraints.push(Constraint {
            multiplier: multiplier.to_owned(),
            kind: ConstraintKind::Motion,
            expr: e,
        });
        self
    }

    /// A configuration constraint `g(q, t) = 0`.
    pub fn configuration_constraint(&mut self, multiplier: &str, g: Expr) -> &mut Self {
        self.constraints.push(Constraint {
            multiplier: multiplier.to_owned(),
            kind: ConstraintKind::Configuration,
            expr: g,
        });
        self
    }

    /// Prescribes `q = h` (a function of time or of other coordinates); the
    /// multiplier is the generalized force that drives it.
    pub fn prescribe(&mut self, multiplier: &str, q: Symbol, h: Expr) -> &mut Self {
        self.configuration_constraint(multiplier, Expr::sym(q) - h)
    }

    /// Each mass with its position from the origin.
    fn masses(&self) -> Vec<(Expr, Vector)> {
        let at = |p| self.sys.position(p, self.sys.origin());
        let bodies = self.bodies.iter().map(|b| (b.mass, at(b.mass_center)));
        bodies
            .chain(self.particles.iter().map(|p| (p.mass, at(p.point))))
            .collect()
    }

    /// Forms the equations of motion.
    pub fn equations(&self) -> Result<Equations, Error> {
        let sys = self.sys;
        let n = self.speeds.len();
        let kinematics = self
            .coordinates
            .iter()
            .map(|&q| {
                sys.rate(q)
                    .ok_or_else(|| Error::Model(format!("coordinate `{q}` has no kinematical differential equation")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut no_udot = speed_zero(&self.speeds, true);
        let newtonian = sys.newtonian();
        // Each vector is written in one frame before any dot product: the
        // body's own frame for bodies, so that every product involves one
        // relative rotation instead of pairs of chains.
        let partials =
            |c: &Components| -> Vec<Components> { self.speeds.iter().map(|&u| c.map(|e| diff(e, u))).collect() };
        // The generalized active force of one load.
        let active = |load: &Load| -> Result<Vec<Expr>, Error> {
            let (vel, load) = match load {
                Load::Force { point, force } => (sys.velocity(*point)?, force),
                Load::Torque { frame, torque } => (sys.omega(*frame)?, torque),
            };
            let f = load.terms().last().map_or(newtonian, |t| t.0);
            let lf = sys.express(load, f);
            Ok(partials(&sys.express(&vel, f)).iter().map(|vr| dot3(vr, &lf)).collect())
        };
        let weight = |m: Expr, point| self.gravity.as_ref().map(|g| Load::Force { point, force: g * m });

        // Kane's F_r* for the listing, and the sums over partial velocities
        // that M and f take from particles and, where they are formed, from
        // bodies.
        let textbook = match self.form {
            InertiaForm::Fewest => self.bodies.len() * n * n <= COMPARED,
            InertiaForm::PartialVelocities => true,
            InertiaForm::CompositeBodies => false,
        };
        let mut fr_star = vec![Expr::zero(); n];
        let mut shared = MassForcing::zero(n);
        let mut summed = MassForcing::zero(n);
        let mut fr_weights = vec![Expr::zero(); n];
        let mut kinetic = Vec::new();
        let nonzero = |c: &Components| c.iter().any(|e| !e.is_zero());
        let mut moving = Vec::new();

        // Translational inertia of bodies and particles.
        let masses = self
            .bodies
            .iter()
            .enumerate()
            .map(|(k, b)| (b.mass, b.mass_center, Some(b.frame), Source::Body(k)))
            .chain(
                self.particles
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (p.mass, p.point, None, Source::Particle(k))),
            );
        for (m, p, frame, source) in masses {
            let sums = if frame.is_none() {
                Some(&mut shared)
            } else {
                textbook.then_some(&mut summed)
            };
            let vel = sys.velocity(p)?;
            let f = frame.or_else(|| vel.terms().last().map(|t| t.0)).unwrap_or(newtonian);
            let v = sys.express(&vel, f);
            let a = sys.rate_in(&v, f)?;
            let a_bias = a.map(|e| no_udot.apply(e));
            let vr = partials(&v);
            let weights = match weight(m, p) {
                Some(load) => active(&load)?,
                None => vec![Expr::zero(); n],
            };
            for r in 0..n {
                fr_star[r] -= m * dot3(&a, &vr[r]);
                fr_weights[r] += weights[r];
            }
            moving.push(Moving {
                source,
                linear: vr.iter().map(nonzero).collect(),
                angular: Vec::new(),
                weighed: weights.iter().map(|w| !w.is_zero()).collect(),
            });
            if let Some(sums) = sums {
                for r in 0..n {
                    sums.forcing[r] += weights[r] - m * dot3(&a_bias, &vr[r]);
                    for (s, vs) in vr.iter().enumerate().skip(r) {
                        sums.mass[r][s] += m * dot3(&vr[r], vs);
                    }
                }
            }
            kinetic.push(m * dot3(&v, &v) / 2);
        }
        // Rotational inertia of bodies, in the frame their inertia is given in.
        for (k, b) in self.bodies.iter().enumerate() {
            let f = b.inertia.frame;
            let w = sys.express(&sys.omega(b.frame)?, f);
            let alpha = sys.rate_in(&w, f)?;
            let iw = b.inertia.dot_components(&w);
            let ia = b.inertia.dot_components(&alpha);
            let gyro = cross3(&w, &iw);
            let torque = add3(&ia, &gyro);
            let torque_bias = add3(&ia.map(|e| no_udot.apply(e)), &gyro);
            let wr = partials(&w);
            let iwr: Vec<Components> = wr.iter().map(|x| b.inertia.dot_components(x)).collect();
            moving[k].angular = wr.iter().map(nonzero).collect();
            for r in 0..n {
                fr_star[r] -= dot3(&torque, &wr[r]);
                if textbook {
                    summed.forcing[r] -= dot3(&torque_bias, &wr[r]);
                    for (s, iws) in iwr.iter().enumerate().skip(r) {
                        summed.mass[r][s] += dot3(&wr[r], iws);
                    }
                }
            }
            kinetic.push(dot3(&w, &iw) / 2);
        }
        // Generalized active forces of the applied loads, each in the frame
        // of its last term.
        let mut fr = fr_weights;
        let mut loaded = Vec::with_capacity(self.loads.len());
        for load in &self.loads {
            let xs = active(load)?;
            loaded.push(xs.iter().map(|x| !x.is_zero()).collect());
            for (r, x) in xs.into_iter().enumerate() {
                fr[r] += x;
                shared.forcing[r] += x;
            }
        }
        let shared = shared.symmetric();
        let by_sums = shared.plus(&summed.symmetric());
        let MassForcing { mass, forcing } = if self.form == InertiaForm::PartialVelocities {
            by_sums
        } else {
            let c = composite::bodies(sys, &self.speeds, &self.bodies, self.gravity.as_ref(), &mut no_udot)?;
            let by_composite = shared.plus(&MassForcing {
                mass: c.mass,
                forcing: c.forcing,
            });
            // With few bodies the recursion has little to share, and the
            // sums can take fewer operations (a free body, the knee).
            if textbook && by_sums.op_count() < by_composite.op_count() {
                by_sums
            } else {
                by_composite
            }
        };
        let potential = match &self.gravity {
            Some(g) => self.masses().iter().map(|(m, r)| -*m * sys.dot(g, r)).sum(),
            None => Expr::zero(),
        };
        let (constraint_matrix, constraint_bias, constraint_rhs) = self.constraint_terms(&mut no_udot)?;
        Ok(Equations {
            coordinates: self.coordinates.clone(),
            speeds: self.speeds.clone(),
            kinematics,
            kinematic_checks: self.sys.kinematic_checks().to_vec(),
            fr,
            fr_star,
            mass_matrix: mass,
            forcing,
            constraints: self.constraints.clone(),
            constraint_matrix,
            constraint_bias,
            constraint_rhs,
            kinetic_energy: kinetic.into_iter().sum(),
            potential_energy: potential,
            labels: Vec::new(),
            decimals: Vec::new(),
            sources: Sources::new(n, &moving, &loaded),
        })
    }

    #[allow(clippy::type_complexity)]
    fn constraint_terms(&self, no_udot: &mut Substitution) -> Result<(Vec<Vec<Expr>>, Vec<Expr>, Vec<Expr>), Error> {
        if self.constraints.len() > self.speeds.len() {
            return Err(Error::Model(format!(
                "{} constraints but only {} generalized speeds",
                self.constraints.len(),
                self.speeds.len()
            )));
        }
        let mut no_u = speed_zero(&self.speeds, false);
        let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
        for con in &self.constraints {
            let e = match con.kind {
                ConstraintKind::Motion => con.expr,
                ConstraintKind::Configuration => {
                    if self.speeds.iter().any(|&u| !diff(con.expr, u).is_zero()) {
                        return Err(Error::Model(format!(
                            "configuration constraint `{}` depends on speeds; declare it as a motion constraint",
                            con.multiplier
                        )));
                    }
                    self.sys.dt(con.expr)?
                }
            };
            let row: Vec<Expr> = self.speeds.iter().map(|&u| diff(e, u)).collect();
            if row.iter().any(|&x| self.speeds.iter().any(|&u| !diff(x, u).is_zero())) {
                return Err(Error::Model(format!(
                    "constraint `{}` is not linear in the speeds",
                    con.multiplier
                )));
            }
            let edot = self.sys.dt(e)?;
            a.push(row);
            b.push(no_u.apply(e));
            c.push(-no_udot.apply(edot));
        }
        Ok((a, b, c))
    }
}

impl Equations {
    /// Every expression the equations consist of, for evaluation and CSE:
    /// `M` (row-major), `f`, `A` (row-major), `c`, `q'`.
    pub fn outputs(&self) -> Vec<Expr> {
        let mut v: Vec<Expr> = self.mass_matrix.iter().flatten().copied().collect();
        v.extend(&self.forcing);
        v.extend(self.constraint_matrix.iter().flatten());
        v.extend(&self.constraint_rhs);
        v.extend(&self.kinematics);
        v
    }

    /// Fails with [`Error::SingularKinematics`] if a block of `W` in the
    /// speeds' definitions is singular (to working precision) at `env`.
    pub fn check_kinematics(&self, env: &dyn Env) -> Result<(), Error> {
        for check in &self.kinematic_checks {
            let v = eval_many(&[check.det, check.scale], env)?;
            if !check.regular(v[0], v[1]) {
                return Err(Error::SingularKinematics {
                    speeds: check.rows.iter().map(|&r| self.speeds[r].name()).collect(),
                    ratio: if v[0] == 0.0 { 0.0 } else { (v[0] * v[0] / v[1]).sqrt() },
                });
            }
        }
        Ok(())
    }

    /// Evaluates the equations at a state and solves for `u'` and `λ`.
    pub fn evaluate(&self, env: &dyn Env) -> Result<Evaluated, Error> {
        self.check_kinematics(env)?;
        let (n, m) = (self.speeds.len(), self.constraints.len());
        let vals = eval_many(&self.outputs(), env)?;
        let mut it = vals.into_iter();
        let mut take = |k: usize| -> Vec<f64> { it.by_ref().take(k).collect() };
        let mass_matrix = DMatrix::from_row_slice(n, n, &take(n * n));
        let forcing = DVector::from_vec(take(n));
        let constraint_matrix = DMatrix::from_row_slice(m, n, &take(m * n));
        let constraint_rhs = DVector::from_vec(take(m));
        let qdot = DVector::from_vec(take(self.kinematics.len()));
        let (udot, multipliers) = solve_augmented(&mass_matrix, &forcing, &constraint_matrix, &constraint_rhs)?;
        Ok(Evaluated {
            mass_matrix,
            forcing,
            constraint_matrix,
            constraint_rhs,
            udot,
            multipliers,
            qdot,
        })
    }
}

/// Solves `M u' = f + Aᵀ λ`, `A u' = c` the way the generated code's
/// runtime does (`kane_runtime::solve`), so that the two agree to rounding
/// even where `M` is ill-conditioned: by Cholesky factorisations of `M` and
/// of `A M⁻¹ Aᵀ` where both are positive definite, else by a dense LU of
/// the augmented matrix. Rows of `A` that are numerically dependent
/// (redundant or tangent constraints, see [`super::rank`]) are an error
/// naming them by number (`#1` for the first row), not a solve with
/// meaningless multipliers; callers that know the constraints' names check
/// first with [`super::rank::check`].
pub fn solve_augmented(
    m: &DMatrix<f64>,
    f: &DVector<f64>,
    a: &DMatrix<f64>,
    c: &DVector<f64>,
) -> Result<(DVector<f64>, DVector<f64>), Error> {
    let rows: Vec<String> = (1..=a.nrows()).map(|r| format!("#{r}")).collect();
    let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
    super::rank::check(a, &rows, "the constraint matrix A")?;
    let finite = |x: &DVector<f64>, l: &DVector<f64>| x.iter().chain(l.iter()).all(|v| v.is_finite());
    if let Some(chol) = m.clone().cholesky() {
        let free = chol.solve(f);
        let minv_at = chol.solve(&a.transpose());
        if let Some(schur) = (a * &minv_at).cholesky() {
            let lambda = schur.solve(&(c - a * &free));
            let ud = free + &minv_at * &lambda;
            if finite(&ud, &lambda) {
                return Ok((ud, lambda));
            }
        }
    }
    let (n, k) = (m.nrows(), a.nrows());
    let mut s = DMatrix::zeros(n + k, n + k);
    s.view_mut((0, 0), (n, n)).copy_from(m);
    s.view_mut((0, n), (n, k)).copy_from(&(-a.transpose()));
    s.view_mut((n, 0), (k, n)).copy_from(a);
    let mut rhs = DVector::zeros(n + k);
    rhs.rows_mut(0, n).copy_from(f);
    rhs.rows_mut(n, k).copy_from(c);
    let x = s
        .lu()
        .solve(&rhs)
        .ok_or_else(|| Error::Model("the mass matrix or constraint matrix is singular".into()))?;
    if x.iter().any(|v| !v.is_finite()) {
        return Err(Error::Model("the constrained solve produced a non-finite value".into()));
    }
    Ok((x.rows(0, n).into_owned(), x.rows(n, k).into_owned()))
}
