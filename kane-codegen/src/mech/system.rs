//! The kinematic system: frames, their orientations and angular velocities,
//! points and their velocities, all relative to one Newtonian frame.

use super::linsolve::Check;
use super::rotation::{self, Mat3};
use super::vector::{Components, Vector, add3, cross3};
use crate::Error;
use crate::diff::TimeDerivative;
use crate::expr::{Expr, Symbol};
use rustc_hash::FxHashMap;
use std::cell::RefCell;

/// A reference frame in a [`System`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct FrameId(pub(crate) u32);

/// A point in a [`System`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct PointId(pub(crate) u32);

/// How a frame's angular velocity in its parent follows from its
/// orientation. Kept symbolic until asked for, so kinematical differential
/// equations may be declared after the frames.
enum Orientation {
    Root,
    /// `angle` about `axis` (components in the parent).
    Simple {
        axis: [Expr; 3],
        angle: Expr,
    },
    /// Body-fixed rotations about coordinate axes.
    Sequence {
        axes: [usize; 3],
        angles: [Expr; 3],
    },
    /// Direction cosines only.
    Dcm,
    /// Set explicitly by the user.
    Explicit(Vector),
}

struct FrameData {
    name: String,
    /// Frames between this one and the Newtonian frame.
    depth: u32,
    /// The parent frame and `C` with `v_parent = C v_self`.
    parent: Option<(FrameId, Mat3)>,
    orientation: Orientation,
}

struct PointData {
    name: String,
    /// Points between this one and the origin.
    depth: u32,
    /// The parent point and the position of this point from it.
    parent: Option<(PointId, Vector)>,
    /// A velocity in the Newtonian frame set explicitly.
    velocity: Option<Vector>,
}

/// Frames and points, with the kinematical differential equations used to
/// differentiate them in time.
pub struct System {
    frames: Vec<FrameData>,
    points: Vec<PointData>,
    td: RefCell<TimeDerivative>,
    dcm_cache: RefCell<FxHashMap<(FrameId, FrameId), Mat3>>,
    omega_cache: RefCell<FxHashMap<FrameId, Vector>>,
    velocity_cache: RefCell<FxHashMap<PointId, Vector>>,
    kinematic_checks: Vec<Check>,
}

impl Default for System {
    fn default() -> Self {
        Self::new("N", "O")
    }
}

impl System {
    /// A system with a Newtonian frame and an origin point fixed in it.
    pub fn new(newtonian: &str, origin: &str) -> System {
        System {
            frames: vec![FrameData {
                name: newtonian.to_owned(),
                depth: 0,
                parent: None,
                orientation: Orientation::Root,
            }],
            points: vec![PointData {
                name: origin.to_owned(),
                depth: 0,
                parent: None,
                velocity: Some(Vector::zero()),
            }],
            td: RefCell::new(TimeDerivative::new()),
            dcm_cache: RefCell::default(),
            omega_cache: RefCell::default(),
            velocity_cache: RefCell::default(),
            kinematic_checks: Vec::new(),
        }
    }

    /// The Newtonian frame.
    pub fn newtonian(&self) -> FrameId {
        FrameId(0)
    }

    /// The origin, fixed in the Newtonian frame.
    pub fn origin(&self) -> PointId {
        PointId(0)
    }

    /// Declares the kinematical differential equation `q' = rate`.
    pub fn set_rate(&mut self, q: Symbol, rate: Expr) {
        self.td.get_mut().set_rate(q, rate);
        self.clear_caches();
    }

    fn clear_caches(&mut self) {
        self.omega_cache.get_mut().clear();
        self.velocity_cache.get_mut().clear();
    }

    /// Declares general generalized speeds: `speeds[i] = defs[i]`, where
    /// each definition is linear in the coordinate rates `q'` (symbols of
    /// kind [`crate::SymKind::CoordinateRate`]), `u = W(q) q' + b(q, t)`.
    /// Solves for `q'` symbolically, exactly wherever `W` is regular, and
    /// declares the resulting kinematical differential equations; the
    /// [`System::kinematic_checks`] say at run time whether `W` is regular.
    pub fn speeds_from_rates(&mut self, coordinates: &[Symbol], speeds: &[Symbol], defs: &[Expr]) -> Result<(), Error> {
        if coordinates.len() != speeds.len() || speeds.len() != defs.len() {
            return Err(Error::Model(format!(
                "{} coordinates, {} speeds and {} definitions: they must match",
                coordinates.len(),
                speeds.len(),
                defs.len()
            )));
        }
        let rates: Vec<Symbol> = coordinates
            .iter()
            .map(|q| {
                q.rate()
                    .ok_or_else(|| Error::Model(format!("`{q}` is not a coordinate")))
            })
            .collect::<Result<_, _>>()?;
        let mut zero = crate::subs::Substitution::new(rates.iter().map(|&r| (Expr::sym(r), Expr::zero())));
        let w: Vec<Vec<Expr>> = defs
            .iter()
            .map(|&d| rates.iter().map(|&r| crate::diff::diff(d, r)).collect())
            .collect();
        let rhs: Vec<Expr> = speeds
            .iter()
            .zip(defs)
            .map(|(&u, &d)| Expr::sym(u) - zero.apply(d))
            .collect();
        for (row, d) in w.iter().zip(defs) {
            if row
                .iter()
                .any(|&x| rates.iter().any(|&r| !crate::diff::diff(x, r).is_zero()))
            {
                return Err(Error::Model(format!(
                    "speed definition `{d}` is not linear in the coordinate rates"
                )));
            }
        }
        let solution = super::linsolve::solve(w, rhs)?;
        for (&q, r) in coordinates.iter().zip(solution.x) {
            self.set_rate(q, r);
        }
        self.kinematic_checks = solution.checks;
        Ok(())
    }

    /// The regularity checks of the speeds' definitions `u = W(q) q' + b`:
    /// one for each diagonal block of `W` whose determinant depends on the
    /// state or the constants.
    pub fn kinematic_checks(&self) -> &[Check] {
        &self.kinematic_checks
    }

    /// The declared rate of a symbol, if any.
    pub fn rate(&self, q: Symbol) -> Option<Expr> {
        self.td.borrow().rate(q)
    }

    /// The total time derivative of a scalar.
    pub fn dt(&self, e: Expr) -> Result<Expr, Error> {
        self.td.borrow_mut().dt(e)
    }

    /// A frame's name.
    pub fn frame_name(&self, f: FrameId) -> &str {
        &self.frames[f.0 as usize].name
    }

    /// A point's name.
    pub fn point_name(&self, p: PointId) -> &str {
        &self.points[p.0 as usize].name
    }

    fn add_frame(&mut self, name: &str, parent: FrameId, dcm: Mat3, orientation: Orientation) -> FrameId {
        let depth = self.frames[parent.0 as usize].depth + 1;
        self.frames.push(FrameData {
            name: name.to_owned(),
            depth,
            parent: Some((parent, dcm)),
            orientation,
        });
        FrameId(self.frames.len() as u32 - 1)
    }

    /// A frame rotated from `parent` by `angle` about the unit `axis`
    /// (components in `parent`). Its angular velocity is `angle' axis`.
    pub fn frame_simple(&mut self, name: &str, parent: FrameId, axis: [Expr; 3], angle: Expr) -> FrameId {
        self.add_frame(
            name,
            parent,
            rotation::axis_angle(axis, angle),
            Orientation::Simple { axis, angle },
        )
    }

    /// A frame oriented by a body-fixed sequence (`"123"`, `"313"`, ...):
    /// rotate by `angles[0]` about the first axis, then by `angles[1]` about
    /// the second axis of the once-rotated frame, and so on.
    pub fn frame_body_fixed(
        &mut self,
        name: &str,
        parent: FrameId,
        seq: &str,
        angles: [Expr; 3],
    ) -> Result<FrameId, Error> {
        let axes = rotation::parse_sequence(seq)?;
        Ok(self.frame_sequence(name, parent, axes, angles))
    }

    /// A frame oriented by a space-fixed sequence: each rotation is about an
    /// axis of `parent`. Equivalent to the body-fixed sequence reversed.
    pub fn frame_space_fixed(
        &mut self,
        name: &str,
        parent: FrameId,
        seq: &str,
        angles: [Expr; 3],
    ) -> Result<FrameId, Error> {
        let [a, b, c] = rotation::parse_sequence(seq)?;
        let [x, y, z] = angles;
        Ok(self.frame_sequence(name, parent, [c, b, a], [z, y, x]))
    }

    fn frame_sequence(&mut self, name: &str, parent: FrameId, axes: [usize; 3], angles: [Expr; 3]) -> FrameId {
        let r = |k: usize| rotation::axis_angle(rotation::unit_axis(axes[k]), angles[k]);
        let dcm = rotation::matmul(&rotation::matmul(&r(0), &r(1)), &r(2));
        self.add_frame(name, parent, dcm, Orientation::Sequence { axes, angles })
    }

    /// A frame given by its direction cosines: `dcm` has `v_parent = C
    /// v_child`, so its columns are the child's basis in the parent. The
    /// angular velocity is derived from `Cᵀ C'`.
    pub fn frame_dcm(&mut self, name: &str, parent: FrameId, dcm: Mat3) -> FrameId {
        self.add_frame(name, parent, dcm, Orientation::Dcm)
    }

    /// Replaces a frame's angular velocity in its parent by a simpler but
    /// equal form (AUTOLEV's `W_B_A> = ...`). The caller vouches for it.
    pub fn set_angular_velocity(&mut self, f: FrameId, w: Vector) {
        self.frames[f.0 as usize].orientation = Orientation::Explicit(w);
        self.clear_caches();
    }

    /// The angular velocity of `f` in its parent, from its orientation and
    /// the current kinematical differential equations.
    fn relative_omega(&self, f: FrameId) -> Result<Vector, Error> {
        let data = &self.frames[f.0 as usize];
        let Some((_, dcm)) = &data.parent else {
            return Ok(Vector::zero());
        };
        Ok(match &data.orientation {
            Orientation::Root => Vector::zero(),
            Orientation::Explicit(w) => w.clone(),
            Orientation::Simple { axis, angle } => {
                let rate = self.dt(*angle)?;
                // The axis has the same components in the child, where they
                // combine better with vectors fixed in the child.
                Vector::new(f, axis.map(|a| a * rate))
            }
            Orientation::Sequence { axes, angles } => {
                // Each rate about its own axis, carried forward through the
                // later rotations: w <- R_k^T w + rate_k e_k.
                let mut w = [Expr::zero(); 3];
                for k in 0..3 {
                    let r = rotation::axis_angle(rotation::unit_axis(axes[k]), angles[k]);
                    w = rotation::matvec(&rotation::transpose(&r), &w);
                    w[axes[k]] += self.dt(angles[k])?;
                }
                Vector::new(f, w)
            }
            Orientation::Dcm => {
                let mut cdot = *dcm;
                for e in cdot.iter_mut().flatten() {
                    *e = self.dt(*e)?;
                }
                let s = rotation::matmul(&rotation::transpose(dcm), &cdot);
                Vector::new(f, [s[2][1], s[0][2], s[1][0]])
            }
        })
    }

    /// The frames from `a` and from `b` up to their lowest common
    /// ancestor, which neither path holds.
    fn frame_paths(&self, a: FrameId, b: FrameId) -> (Vec<FrameId>, Vec<FrameId>) {
        let data = |f: FrameId| &self.frames[f.0 as usize];
        paths(a, b, |f| data(f).parent.as_ref().map(|p| p.0), |f| data(f).depth)
    }

    /// `C` with `v_a = C v_b`: through the lowest common ancestor, so
    /// neighbouring frames multiply only the matrices between them.
    pub fn dcm(&self, a: FrameId, b: FrameId) -> Mat3 {
        if a == b {
            return rotation::identity();
        }
        if let Some(m) = self.dcm_cache.borrow().get(&(a, b)) {
            return *m;
        }
        let (pa, pb) = self.frame_paths(a, b);
        let down = |path: &[FrameId]| {
            let mut m = rotation::identity();
            for f in path {
                let (_, c) = self.frames[f.0 as usize].parent.as_ref().expect("below the ancestor");
                m = rotation::matmul(c, &m);
            }
            m
        };
        let m = rotation::matmul(&rotation::transpose(&down(&pa)), &down(&pb));
        self.dcm_cache.borrow_mut().insert((a, b), m);
        m
    }

    /// The components of `v` in frame `f`.
    pub fn express(&self, v: &Vector, f: FrameId) -> Components {
        let mut out = [Expr::zero(); 3];
        for (g, c) in v.terms() {
            let c = if *g == f {
                *c
            } else {
                rotation::matvec(&self.dcm(f, *g), c)
            };
            out = super::vector::add3(&out, &c);
        }
        out
    }

    /// `a · b`.
    pub fn dot(&self, a: &Vector, b: &Vector) -> Expr {
        let mut terms = Vec::new();
        for (fa, ca) in a.terms() {
            for (fb, cb) in b.terms() {
                let cb = if fa == fb {
                    *cb
                } else {
                    rotation::matvec(&self.dcm(*fa, *fb), cb)
                };
                terms.push(super::vector::dot3(ca, &cb));
            }
        }
        terms.into_iter().sum()
    }

    /// `a × b`, with each term written in the frame of `a`'s component.
    pub fn cross(&self, a: &Vector, b: &Vector) -> Vector {
        let mut out = Vector::zero();
        for (fa, ca) in a.terms() {
            let cb = self.express(b, *fa);
            out += Vector::new(*fa, cross3(ca, &cb));
        }
        out
    }

    /// `|v|`.
    pub fn magnitude(&self, v: &Vector) -> Expr {
        self.dot(v, v).sqrt()
    }

    /// `v / |v|`.
    pub fn unit(&self, v: &Vector) -> Vector {
        v * self.magnitude(v).recip()
    }

    /// The angular velocity of frame `f` in the Newtonian frame, written
    /// in `f`. It is built recursively, `ω_f = C_f←p ω_p + ω_f/p`, so each
    /// frame's expression is one rotation of its parent's and a chain of `n`
    /// frames costs O(n), not O(n²).
    pub fn omega(&self, f: FrameId) -> Result<Vector, Error> {
        let parent = |g: FrameId| self.frames[g.0 as usize].parent.as_ref().map(|p| p.0);
        let cached = |g: FrameId| self.omega_cache.borrow().contains_key(&g);
        for g in unknown_down(f, parent, cached, |_| false) {
            let w = match parent(g) {
                None => Vector::zero(),
                Some(p) => {
                    let wp = self.omega_cache.borrow()[&p].clone();
                    Vector::new(
                        g,
                        add3(&self.express(&wp, g), &self.express(&self.relative_omega(g)?, g)),
                    )
                }
            };
            self.omega_cache.borrow_mut().insert(g, w);
        }
        Ok(self.omega_cache.borrow()[&f].clone())
    }

    /// The angular velocity of `b` in `a`.
    pub fn omega_in(&self, b: FrameId, a: FrameId) -> Result<Vector, Error> {
        Ok(&self.omega(b)? - &self.omega(a)?)
    }

    /// The angular acceleration of `b` in `a`: `d/dt|_a ω_b/a`.
    pub fn alpha_in(&self, b: FrameId, a: FrameId) -> Result<Vector, Error> {
        self.dt_vector(&self.omega_in(b, a)?, a)
    }

    /// The angular acceleration of `f` in the Newtonian frame.
    pub fn alpha(&self, f: FrameId) -> Result<Vector, Error> {
        self.dt_vector(&self.omega(f)?, self.newtonian())
    }

    /// The time derivative of `v` in frame `a`, by the transport theorem on
    /// each frame's components: `d/dt|_a v = Σ_F (c_F' + ω_{F/a} × c_F)`.
    pub fn dt_vector(&self, v: &Vector, a: FrameId) -> Result<Vector, Error> {
        self.transport(v, a, |f| self.omega_in(f, a))
    }

    /// [`System::dt_vector`] with each `ω_{F/a}` from
    /// [`System::omega_between`], so that a speed which turns no frame
    /// between `F` and `a` has a zero partial, not one that merely equals
    /// zero.
    pub(super) fn dt_between(&self, v: &Vector, a: FrameId) -> Result<Vector, Error> {
        self.transport(v, a, |f| self.omega_between(f, a))
    }

    fn transport(
        &self,
        v: &Vector,
        a: FrameId,
        omega: impl Fn(FrameId) -> Result<Vector, Error>,
    ) -> Result<Vector, Error> {
        let mut out = Vector::zero();
        for (f, c) in v.terms() {
            let mut rates = [self.dt(c[0])?, self.dt(c[1])?, self.dt(c[2])?];
            if *f != a {
                let w = self.express(&omega(*f)?, *f);
                rates = add3(&rates, &cross3(&w, c));
            }
            out += Vector::new(*f, rates);
        }
        Ok(out)
    }

    /// The Newtonian rate of a vector given by its components in `f`:
    /// `c' + ω_f × c`, in `f`.
    pub(super) fn rate_in(&self, c: &Components, f: FrameId) -> Result<Components, Error> {
        let w = self.express(&self.omega(f)?, f);
        Ok(add3(&[self.dt(c[0])?, self.dt(c[1])?, self.dt(c[2])?], &cross3(&w, c)))
    }

    /// The angular velocity of `b` in `a` as a sum of the relative angular
    /// velocities of the frames between them, each in its own frame. It
    /// equals [`System::omega_in`], but that is a difference of two
    /// absolute angular velocities, whose partials cancel only numerically.
    pub(super) fn omega_between(&self, b: FrameId, a: FrameId) -> Result<Vector, Error> {
        let (pb, pa) = self.frame_paths(b, a);
        let mut w = Vector::zero();
        for g in pb {
            w += self.relative_omega(g)?;
        }
        for g in pa {
            w += -self.relative_omega(g)?;
        }
        Ok(w)
    }

    /// A frame's parent, `None` for the Newtonian frame.
    pub(super) fn frame_parent(&self, f: FrameId) -> Option<FrameId> {
        self.frames[f.0 as usize].parent.as_ref().map(|p| p.0)
    }

    /// The number of frames between `f` and the Newtonian frame.
    pub(super) fn frame_depth(&self, f: FrameId) -> u32 {
        self.frames[f.0 as usize].depth
    }

    /// A point's parent and its position from it, unless the point's
    /// velocity is set explicitly (then its position need not be tracked).
    pub(super) fn tracked_parent(&self, p: PointId) -> Option<(PointId, &Vector)> {
        let data = &self.points[p.0 as usize];
        match (&data.velocity, &data.parent) {
            (None, Some((q, r))) => Some((*q, r)),
            _ => None,
        }
    }

    /// True if the velocities of `a` relative to `b` follow from their
    /// positions: no point between them has its velocity set explicitly.
    pub(super) fn tracked_between(&self, a: PointId, b: PointId) -> bool {
        let data = |q: PointId| &self.points[q.0 as usize];
        let (pa, pb) = paths(a, b, |q| data(q).parent.as_ref().map(|x| x.0), |q| data(q).depth);
        pa.iter().chain(&pb).all(|&q| self.tracked_parent(q).is_some())
    }

    /// A point at `position` from `from`.
    pub fn point(&mut self, name: &str, from: PointId, position: Vector) -> PointId {
        let depth = self.points[from.0 as usize].depth + 1;
        self.points.push(PointData {
            name: name.to_owned(),
            depth,
            parent: Some((from, position)),
            velocity: None,
        });
        PointId(self.points.len() as u32 - 1)
    }

    /// Sets a point's Newtonian velocity explicitly (a simpler form of the
    /// derived one, or a point whose position is not tracked).
    pub fn set_velocity(&mut self, p: PointId, v: Vector) {
        self.points[p.0 as usize].velocity = Some(v);
        self.velocity_cache.get_mut().clear();
    }

    /// The position of `p` from `from`.
    pub fn position(&self, p: PointId, from: PointId) -> Vector {
        let data = |q: PointId| &self.points[q.0 as usize];
        let (pa, pb) = paths(p, from, |q| data(q).parent.as_ref().map(|x| x.0), |q| data(q).depth);
        let up = |path: &[PointId]| -> Vector {
            path.iter()
                .map(|q| {
                    self.points[q.0 as usize]
                        .parent
                        .as_ref()
                        .expect("below the ancestor")
                        .1
                        .clone()
                })
                .sum()
        };
        &up(&pa) - &up(&pb)
    }

    /// The velocity of `p` in the Newtonian frame: the explicit one if set,
    /// else the parent's velocity plus the derivative of the position from it
    /// (for a position fixed in a body that derivative is `ω × r`, the
    /// two-point theorem). Written in the frame of the position's last term,
    /// and built recursively from the parent's, so that a chain's velocities
    /// share structure instead of re-expressing every link.
    pub fn velocity(&self, p: PointId) -> Result<Vector, Error> {
        let parent = |q: PointId| self.points[q.0 as usize].parent.as_ref().map(|x| x.0);
        let cached = |q: PointId| self.velocity_cache.borrow().contains_key(&q);
        let set = |q: PointId| self.points[q.0 as usize].velocity.is_some();
        for g in unknown_down(p, parent, cached, set) {
            let data = &self.points[g.0 as usize];
            let v = match (&data.velocity, &data.parent) {
                (Some(v), _) => v.clone(),
                (None, Some((q, r))) => {
                    let vq = self.velocity_cache.borrow()[q].clone();
                    let rate = self.dt_vector(r, self.newtonian())?;
                    let last = |v: &Vector| v.terms().last().map(|t| t.0);
                    match last(r).or_else(|| last(&vq)) {
                        Some(f) => Vector::new(f, add3(&self.express(&vq, f), &self.express(&rate, f))),
                        None => Vector::zero(),
                    }
                }
                (None, None) => Vector::zero(),
            };
            self.velocity_cache.borrow_mut().insert(g, v);
        }
        Ok(self.velocity_cache.borrow()[&p].clone())
    }

    /// The velocity of `p` in frame `a`, where `o` is any point fixed in
    /// `a`: `d/dt|_a r_op`.
    pub fn velocity_in(&self, p: PointId, a: FrameId, o: PointId) -> Result<Vector, Error> {
        self.dt_vector(&self.position(p, o), a)
    }

    /// The acceleration of `p` in frame `a`, `o` fixed in `a`.
    pub fn acceleration_in(&self, p: PointId, a: FrameId, o: PointId) -> Result<Vector, Error> {
        self.dt_vector(&self.velocity_in(p, a, o)?, a)
    }

    /// The acceleration of `p` in the Newtonian frame.
    pub fn acceleration(&self, p: PointId) -> Result<Vector, Error> {
        self.dt_vector(&self.velocity(p)?, self.newtonian())
    }

    /// AUTOLEV's `V2PTS`: the velocity of `p` from that of `o`, both fixed
    /// in frame `b`: `v_o + ω_b × r_op`.
    pub fn v2pts(&self, b: FrameId, o: PointId, p: PointId) -> Result<Vector, Error> {
        Ok(&self.velocity(o)? + &self.cross(&self.omega(b)?, &self.position(p, o)))
    }

    /// AUTOLEV's `A2PTS`: `a_o + α_b × r + ω_b × (ω_b × r)` for `o`, `p`
    /// fixed in `b`.
    pub fn a2pts(&self, b: FrameId, o: PointId, p: PointId) -> Result<Vector, Error> {
        let r = self.position(p, o);
        let w = self.omega(b)?;
        Ok(&(&self.acceleration(o)? + &self.cross(&self.alpha(b)?, &r)) + &self.cross(&w, &self.cross(&w, &r)))
    }
}

/// The nodes from `a` and from `b` up a tree to their lowest common
/// ancestor (which neither path holds): the deeper climbs first, then both,
/// so the cost is the distance between them, not their depths.
fn paths<T: Copy + PartialEq>(
    mut a: T,
    mut b: T,
    parent: impl Fn(T) -> Option<T>,
    depth: impl Fn(T) -> u32,
) -> (Vec<T>, Vec<T>) {
    let (mut pa, mut pb) = (Vec::new(), Vec::new());
    let up = |x: T| parent(x).expect("only the root has no parent, and it is the shallowest");
    while depth(a) > depth(b) {
        pa.push(a);
        a = up(a);
    }
    while depth(b) > depth(a) {
        pb.push(b);
        b = up(b);
    }
    while a != b {
        pa.push(a);
        pb.push(b);
        (a, b) = (up(a), up(b));
    }
    (pa, pb)
}

/// `start` and its ancestors that are not yet `done`, root-most first, so
/// that each can be computed from its parent in a loop: the climb stops at
/// a done node, or after a node that `stands_alone` (needs no parent).
fn unknown_down<T: Copy>(
    start: T,
    parent: impl Fn(T) -> Option<T>,
    done: impl Fn(T) -> bool,
    stands_alone: impl Fn(T) -> bool,
) -> Vec<T> {
    let mut path = Vec::new();
    let mut next = Some(start);
    while let Some(x) = next
        && !done(x)
    {
        path.push(x);
        next = if stands_alone(x) { None } else { parent(x) };
    }
    path.reverse();
    path
}
