//! Energy and momentum of the whole model (`ke()`, `pe()`, `momentum()`,
//! `angular_momentum(P)`): sums over its bodies and particles and, for the
//! potential energy, its gravity and springs.

use super::Builder;
use crate::expr::Expr;
use crate::mech::{PointId, RigidBody, Vector, cross3};
use kane_dsl::Diagnostic;
use kane_dsl::model::{self as m, Whole};
use std::cell::RefCell;

/// What the sums are formed from, and the sums once formed.
pub(super) struct Sums {
    bodies: Vec<m::Body>,
    particles: Vec<m::Particle>,
    gravity: Option<m::Expr>,
    springs: Vec<m::Load>,
    kinetic: RefCell<Option<Expr>>,
    potential: RefCell<Option<Expr>>,
    momentum: RefCell<Option<Vector>>,
}

impl Sums {
    pub(super) fn new(model: &m::Model) -> Sums {
        Sums {
            bodies: model.bodies.clone(),
            particles: model.particles.clone(),
            gravity: model.gravity.clone(),
            springs: model
                .loads
                .iter()
                .filter(|l| matches!(l, m::Load::Spring { .. }))
                .cloned()
                .collect(),
            kinetic: RefCell::new(None),
            potential: RefCell::new(None),
            momentum: RefCell::new(None),
        }
    }
}

/// `cache`'s value, or `form`'s, kept in `cache`.
fn once<T: Clone>(
    cache: &RefCell<Option<T>>,
    form: impl FnOnce() -> Result<T, Box<Diagnostic>>,
) -> Result<T, Box<Diagnostic>> {
    if let Some(v) = cache.borrow().clone() {
        return Ok(v);
    }
    let v = form()?;
    *cache.borrow_mut() = Some(v.clone());
    Ok(v)
}

impl Builder {
    /// The value of `ke()` and the others, at `e` for errors.
    pub(super) fn whole(&self, e: &m::Expr, w: Whole) -> Result<super::lower::Value, Box<Diagnostic>> {
        use super::lower::Value::{Scalar, Vector as V};
        Ok(match w {
            Whole::KineticEnergy => Scalar(once(&self.sums.kinetic, || self.kinetic_energy(e))?),
            Whole::PotentialEnergy => Scalar(self.potential_energy()?),
            Whole::Momentum => V(once(&self.sums.momentum, || self.momentum(e))?),
            Whole::AngularMomentum(p) => {
                let p = *self
                    .points
                    .get(p)
                    .ok_or_else(|| self.fail(e, "a point is used before it is defined"))?;
                V(self.angular_momentum(e, p)?)
            }
        })
    }

    /// Each mass: its value, its point and, for a body, the body.
    #[allow(clippy::type_complexity)]
    fn masses(&self) -> Result<Vec<(Expr, PointId, Option<RigidBody>)>, Box<Diagnostic>> {
        let mut out = Vec::new();
        for b in &self.sums.bodies {
            let body = self.rigid_body(b)?;
            out.push((body.mass, body.mass_center, Some(body)));
        }
        for p in &self.sums.particles {
            out.push((self.scalar(&p.mass)?, self.points[p.point], None));
        }
        Ok(out)
    }

    /// `I·ω` of a body, in its frame, and `ω` there.
    fn spin(&self, e: &m::Expr, b: &RigidBody) -> Result<(Vector, Vector), Box<Diagnostic>> {
        let w = self.system.omega(b.frame).map_err(|x| self.fail(e, x))?;
        let wb = self.system.express(&w, b.frame);
        let iw = b.inertia.dot_components(&wb);
        Ok((Vector::new(b.frame, wb), Vector::new(b.frame, iw)))
    }

    /// `Σ ½ m v·v + ½ ω·I·ω`, velocities in N.
    fn kinetic_energy(&self, e: &m::Expr) -> Result<Expr, Box<Diagnostic>> {
        let mut terms = Vec::new();
        for (mass, p, body) in self.masses()? {
            let v = self.system.velocity(p).map_err(|x| self.fail(e, x))?;
            terms.push(mass * self.system.dot(&v, &v) / 2);
            if let Some(b) = body {
                let (w, iw) = self.spin(e, &b)?;
                terms.push(self.system.dot(&w, &iw) / 2);
            }
        }
        Ok(crate::expr::build::add(terms))
    }

    /// `Σ m v`, velocities in N.
    fn momentum(&self, e: &m::Expr) -> Result<Vector, Box<Diagnostic>> {
        let mut total = Vector::zero();
        for (mass, p, _) in self.masses()? {
            total += self.system.velocity(p).map_err(|x| self.fail(e, x))? * mass;
        }
        Ok(total)
    }

    /// `Σ r × m v + I·ω` about `about`, with `r` from `about` and the
    /// velocities in N.
    fn angular_momentum(&self, e: &m::Expr, about: PointId) -> Result<Vector, Box<Diagnostic>> {
        let n = self.system.newtonian();
        let mut total = [Expr::zero(); 3];
        for (mass, p, body) in self.masses()? {
            let r = self.system.express(&self.system.position(p, about), n);
            let v = self.system.velocity(p).map_err(|x| self.fail(e, x))?;
            let mv = self.system.express(&(v * mass), n);
            let moment = cross3(&r, &mv);
            for k in 0..3 {
                total[k] += moment[k];
            }
            if let Some(b) = body {
                let (_, iw) = self.spin(e, &b)?;
                let iw = self.system.express(&iw, n);
                for k in 0..3 {
                    total[k] += iw[k];
                }
            }
        }
        Ok(Vector::new(n, total))
    }

    /// The potential energy of gravity, zero at the origin, and of the
    /// springs, `½ k (|r| - l0)²`.
    pub(super) fn potential_energy(&self) -> Result<Expr, Box<Diagnostic>> {
        once(&self.sums.potential, || {
            let mut terms = Vec::new();
            if let Some(g) = &self.sums.gravity {
                let g = self.vector(g)?;
                for (mass, p, _) in self.masses()? {
                    let r = self.system.position(p, self.system.origin());
                    terms.push(-mass * self.system.dot(&g, &r));
                }
            }
            for s in &self.sums.springs {
                if let m::Load::Spring {
                    a,
                    b,
                    stiffness,
                    length,
                } = s
                {
                    let r = self.system.position(self.points[*b], self.points[*a]);
                    let stretch = self.system.magnitude(&r) - self.scalar(length)?;
                    terms.push(Expr::rational(1, 2) * self.scalar(stiffness)? * stretch * stretch);
                }
            }
            Ok(crate::expr::build::add(terms))
        })
    }
}
