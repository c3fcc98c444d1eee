//! The rigid bodies' share of the mass matrix and the forcing, by composite
//! rigid bodies: O(n²) operations for a chain of n joints where the sums
//! over partial velocities take O(n³).
//!
//! Every body `k` gets a parent body `j` (the body of the nearest frame
//! above its own, or none) and a reference point `O_k`, and its spatial
//! partial velocities (angular, and linear at `O_k`) are split as
//! `T_k = X_kj T_j + S_k`: `X_kj` carries a rigid motion of `j` at `O_j` to
//! `O_k`, and `S_k` is made of the partials of `k`'s motion relative to `j`.
//! Then, with `Φᶜ_b` the inertia of `b` and the bodies below it about `O_b`,
//!
//! ```text
//! M = Σ_b S_bᵀ Φᶜ_b S_b + Σ_b Σ_{a above b} (S_aᵀ X_baᵀ Φᶜ_b S_b + its transpose)
//! f = Σ_b S_bᵀ Wᶜ_b,    Wᶜ_b = W_b + Σ_{c below b, next} X_cbᵀ Wᶜ_c
//! ```
//!
//! where `W_b` is body `b`'s gravity less its velocity-dependent inertia
//! force. This holds for any choice of parents and points; a good choice
//! (the hinge) makes `S_k` zero for every speed but its joint's. `S_k` is
//! formed from relative angular velocities and relative rates of positions
//! ([`System::omega_between`], [`System::dt_between`]), so those zeros are
//! exact, not zeros that only rounding would show. The accelerations in
//! `W_b` are built outward the same way, from the parent's. Each body's
//! quantities are written in its own frame, so that a step between bodies
//! is one relative rotation. (All in the Newtonian frame, which saves the
//! rotations but not the flattened sums they would have kept apart, took
//! 1.3 to 1.7 times the operations on the chains and the bicycle.)

use super::body::RigidBody;
use super::rotation::{Mat3, matmul, matvec, transpose};
use super::system::{FrameId, PointId, System};
use super::vector::{Components, Vector, add3, cross3, dot3, scale3};
use crate::Error;
use crate::diff::diff;
use crate::expr::{Expr, Symbol};
use crate::subs::Substitution;

/// A twist (angular velocity, velocity of the reference point) or a
/// wrench (moment about the reference point, force), in one frame.
#[derive(Clone, Copy)]
struct Spatial {
    angular: Components,
    linear: Components,
}

impl Spatial {
    fn is_zero(&self) -> bool {
        self.angular.iter().chain(&self.linear).all(|e| e.is_zero())
    }

    /// The power of this twist with a wrench, or of this wrench with a twist.
    fn dot(&self, other: &Spatial) -> Expr {
        dot3(&self.angular, &other.angular) + dot3(&self.linear, &other.linear)
    }
}

/// A rigid inertia about a reference point: mass, first moment `h = m c`
/// (`c` the mass centre from the point) and the inertia matrix.
#[derive(Clone, Copy)]
struct Inertia {
    mass: Expr,
    first: Components,
    matrix: Mat3,
}

impl Inertia {
    /// Momentum and angular momentum about the point for a twist:
    /// `(I ω + h × v, m v + ω × h)`.
    fn times(&self, t: &Spatial) -> Spatial {
        Spatial {
            angular: add3(&matvec(&self.matrix, &t.angular), &cross3(&self.first, &t.linear)),
            linear: add3(&scale3(&t.linear, self.mass), &cross3(&t.angular, &self.first)),
        }
    }

    /// The same inertia about the point `d` behind its reference point
    /// (`x' = x + d` for every mass): `h' = h + m d` and
    /// `I' = I + 2 (h·d) 1 − d hᵀ − h dᵀ + m (|d|² 1 − d dᵀ)`.
    fn shifted(&self, d: &Components) -> Inertia {
        let (m, h) = (self.mass, self.first);
        let diagonal = 2 * dot3(&h, d) + m * dot3(d, d);
        let matrix = [0, 1, 2].map(|i| {
            [0, 1, 2].map(|l| {
                let e = self.matrix[i][l] - d[i] * h[l] - h[i] * d[l] - m * d[i] * d[l];
                if i == l { e + diagonal } else { e }
            })
        });
        Inertia {
            mass: m,
            first: add3(&h, &scale3(d, m)),
            matrix,
        }
    }

    fn rotated(&self, c: &Mat3) -> Inertia {
        Inertia {
            mass: self.mass,
            first: matvec(c, &self.first),
            matrix: matmul(&matmul(c, &self.matrix), &transpose(c)),
        }
    }

    fn plus(&self, o: &Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            first: add3(&self.first, &o.first),
            matrix: [0, 1, 2].map(|i| [0, 1, 2].map(|l| self.matrix[i][l] + o.matrix[i][l])),
        }
    }
}

/// How a body's frame and reference point sit on its parent's.
struct Joint {
    parent: usize,
    /// `C` with `x_k = C x_j` (components in the body's frame from the
    /// parent's); `None` where the frames are one.
    rotation: Option<Mat3>,
    /// `O_j → O_k`, in the parent's frame.
    offset: Components,
}

/// `C x`, or `x` where `C` is the identity.
fn turn(c: Option<&Mat3>, x: &Components) -> Components {
    c.map_or(*x, |c| matvec(c, x))
}

/// `Cᵀ x`.
fn turn_back(c: Option<&Mat3>, x: &Components) -> Components {
    c.map_or(*x, |c| matvec(&transpose(c), x))
}

/// One body of the tree, parents before children; vectors in its frame.
struct Link {
    frame: FrameId,
    origin: PointId,
    joint: Option<Joint>,
    /// `S_k`, one per speed, `None` where zero.
    partials: Vec<Option<Spatial>>,
    inertia: Inertia,
    /// Gravity less the velocity-dependent inertia force, about `O_k`.
    bias: Spatial,
    omega: Components,
    /// The angular acceleration and the acceleration of `O_k` less
    /// gravity, at `u' = 0`.
    alpha: Components,
    accel: Components,
}

impl Link {
    /// A wrench on this body carried to its parent's point and frame.
    fn wrench_to_parent(&self, w: &Spatial) -> Option<Spatial> {
        let j = self.joint.as_ref()?;
        let force = turn_back(j.rotation.as_ref(), &w.linear);
        Some(Spatial {
            angular: add3(&turn_back(j.rotation.as_ref(), &w.angular), &cross3(&j.offset, &force)),
            linear: force,
        })
    }
}

/// The bodies' contributions: the mass matrix (full, symmetric) and the
/// forcing, gravity included.
pub(super) struct Contribution {
    pub mass: Vec<Vec<Expr>>,
    pub forcing: Vec<Expr>,
}

/// Forms the bodies' mass matrix and forcing. `no_udot` sets every `u'`
/// to zero.
pub(super) fn bodies(
    sys: &System,
    speeds: &[Symbol],
    bodies: &[RigidBody],
    gravity: Option<&Vector>,
    no_udot: &mut Substitution,
) -> Result<Contribution, Error> {
    let links = tree(sys, speeds, bodies, gravity, no_udot)?;
    let n = speeds.len();
    // Composite inertias and bias wrenches, from the leaves in.
    let mut composite: Vec<Inertia> = links.iter().map(|l| l.inertia).collect();
    let mut wrench: Vec<Spatial> = links.iter().map(|l| l.bias).collect();
    for (k, link) in links.iter().enumerate().rev() {
        let Some(j) = &link.joint else { continue };
        let turned = match &j.rotation {
            Some(c) => composite[k].rotated(&transpose(c)),
            None => composite[k],
        };
        composite[j.parent] = composite[j.parent].plus(&turned.shifted(&j.offset));
        let w = link.wrench_to_parent(&wrench[k]).expect("a joint");
        wrench[j.parent] = Spatial {
            angular: add3(&wrench[j.parent].angular, &w.angular),
            linear: add3(&wrench[j.parent].linear, &w.linear),
        };
    }
    let mut terms = vec![vec![Vec::new(); n]; n];
    let mut forcing = vec![Vec::new(); n];
    for (b, link) in links.iter().enumerate() {
        for (r, sr) in link.partials.iter().enumerate() {
            if let Some(sr) = sr {
                forcing[r].push(sr.dot(&wrench[b]));
            }
        }
        for (s, ss) in link.partials.iter().enumerate() {
            let Some(ss) = ss else { continue };
            // The momentum of b's subtree moving with S_b,s, carried down
            // to each body above b.
            let mut w = composite[b].times(ss);
            let mut a = b;
            loop {
                for (r, sr) in links[a].partials.iter().enumerate() {
                    let Some(sr) = sr else { continue };
                    let v = sr.dot(&w);
                    if a == b {
                        // S_bᵀ Φᶜ S_b is symmetric: its upper triangle suffices.
                        if r <= s {
                            terms[r][s].push(v);
                        }
                    } else {
                        // The term and its transpose, into the upper triangle.
                        terms[r.min(s)][r.max(s)].push(if r == s { 2 * v } else { v });
                    }
                }
                match (links[a].wrench_to_parent(&w), &links[a].joint) {
                    (Some(down), Some(j)) => (w, a) = (down, j.parent),
                    _ => break,
                }
            }
        }
    }
    let upper: Vec<Vec<Expr>> = terms
        .into_iter()
        .map(|row| row.into_iter().map(|t| t.into_iter().sum()).collect())
        .collect();
    let mass = (0..n)
        .map(|r| (0..n).map(|s| upper[r.min(s)][r.max(s)]).collect())
        .collect();
    Ok(Contribution {
        mass,
        forcing: forcing.into_iter().map(|t| t.into_iter().sum()).collect(),
    })
}

/// The links, parents first: each body's parent is the first body of the
/// nearest frame above its own (or of its own frame, declared earlier).
fn tree(
    sys: &System,
    speeds: &[Symbol],
    bodies: &[RigidBody],
    gravity: Option<&Vector>,
    no_udot: &mut Substitution,
) -> Result<Vec<Link>, Error> {
    let mut order: Vec<usize> = (0..bodies.len()).collect();
    order.sort_by_key(|&k| sys.frame_depth(bodies[k].frame));
    let mut links: Vec<Link> = Vec::with_capacity(bodies.len());
    for &k in &order {
        let body = &bodies[k];
        let parent = parent_link(sys, &links, body.frame).filter(|&j| {
            let origin = reference_point(sys, body.frame, body.mass_center);
            let (oj, gj) = (links[j].origin, bodies[order[j]].mass_center);
            sys.tracked_between(oj, gj)
                && sys.tracked_between(origin, oj)
                && sys.tracked_between(body.mass_center, origin)
        });
        let link = match parent {
            Some(j) => child(sys, speeds, body, j, &links[j], bodies[order[j]].mass_center, no_udot)?,
            None => root(sys, speeds, body, gravity, no_udot)?,
        };
        links.push(link);
    }
    Ok(links)
}

/// The partials of a twist, `None` where zero.
fn partials_of(speeds: &[Symbol], w: &Components, v: &Components) -> Vec<Option<Spatial>> {
    speeds
        .iter()
        .map(|&u| {
            let s = Spatial {
                angular: w.map(|e| diff(e, u)),
                linear: v.map(|e| diff(e, u)),
            };
            (!s.is_zero()).then_some(s)
        })
        .collect()
}

/// A body with no parent: `S_k` is its whole motion, at `O_k`.
fn root(
    sys: &System,
    speeds: &[Symbol],
    body: &RigidBody,
    gravity: Option<&Vector>,
    no_udot: &mut Substitution,
) -> Result<Link, Error> {
    let f = body.frame;
    let origin = reference_point(sys, f, body.mass_center);
    let omega = sys.express(&sys.omega(f)?, f);
    let c = sys.express(&sys.position(body.mass_center, origin), f);
    let v_center = sys.express(&sys.velocity(body.mass_center)?, f);
    let v = add3(&v_center, &cross3(&c, &omega));
    let partials = partials_of(speeds, &omega, &v);
    let alpha = sys.rate_in(&omega, f)?.map(|e| no_udot.apply(e));
    let mut accel_center = sys.rate_in(&v_center, f)?.map(|e| no_udot.apply(e));
    if let Some(g) = gravity {
        accel_center = add3(&accel_center, &sys.express(g, f).map(|e| -e));
    }
    // O_k and G_k are both fixed in the body.
    let accel = add3(
        &accel_center,
        &add3(&cross3(&alpha, &c), &cross3(&omega, &cross3(&omega, &c))).map(|e| -e),
    );
    Ok(finish(sys, body, origin, None, partials, omega, alpha, accel, &c))
}

/// A body moving relative to the body of link `j`.
#[allow(clippy::too_many_arguments)]
fn child(
    sys: &System,
    speeds: &[Symbol],
    body: &RigidBody,
    j: usize,
    parent: &Link,
    parent_center: PointId,
    no_udot: &mut Substitution,
) -> Result<Link, Error> {
    let (f, pf) = (body.frame, parent.frame);
    let origin = reference_point(sys, f, body.mass_center);
    let rotation = (f != pf).then(|| sys.dcm(f, pf));
    // S_k: ω_{k/j}, and ^j(d/dt) r_{Gj Oj} + ^j(d/dt) r_{Oj Ok} + ^k(d/dt)
    // r_{Ok Gk}, which is v_Ok − (v_Oj + ω_j × r_{Oj Ok}).
    let relative = sys.omega_between(f, pf)?;
    let w = sys.express(&relative, f);
    let r_joint = sys.position(origin, parent.origin);
    let r_joint_rate = sys.dt_between(&r_joint, pf)?;
    let v = &(&sys.dt_between(&sys.position(parent.origin, parent_center), pf)? + &r_joint_rate)
        + &sys.dt_between(&sys.position(body.mass_center, origin), f)?;
    let partials = partials_of(speeds, &w, &sys.express(&v, f));
    let offset = sys.express(&r_joint, pf);
    let rc = rotation.as_ref();
    // Outward: ω_k = ω_j + ω_{k/j}, α_k = α_j + ^j(d/dt) ω_{k/j} + ω_j ×
    // ω_{k/j}, and a_Ok = a_Oj + α_j × r + ω_j × (ω_j × r) + 2 ω_j ×
    // ^j(d/dt) r + ^j(d²/dt²) r for r = r_{Oj Ok}, O_j fixed in j.
    let omega_j = turn(rc, &parent.omega);
    let omega = add3(&omega_j, &w);
    let w_rate = sys
        .express(&sys.dt_between(&relative, pf)?, f)
        .map(|e| no_udot.apply(e));
    let alpha = add3(&add3(&turn(rc, &parent.alpha), &w_rate), &cross3(&omega_j, &w));
    let rate = sys.express(&r_joint_rate, pf);
    let rate2 = sys
        .express(&sys.dt_between(&r_joint_rate, pf)?, pf)
        .map(|e| no_udot.apply(e));
    let (wj, d) = (parent.omega, offset);
    let accel = turn(
        rc,
        &[
            parent.accel,
            cross3(&parent.alpha, &d),
            cross3(&wj, &cross3(&wj, &d)),
            scale3(&cross3(&wj, &rate), Expr::int(2)),
            rate2,
        ]
        .iter()
        .fold([Expr::zero(); 3], |s, x| add3(&s, x)),
    );
    let c = sys.express(&sys.position(body.mass_center, origin), f);
    let joint = Joint {
        parent: j,
        rotation,
        offset,
    };
    Ok(finish(
        sys,
        body,
        origin,
        Some(joint),
        partials,
        omega,
        alpha,
        accel,
        &c,
    ))
}

/// The link's inertia and bias wrench about `O_k`, from its kinematics
/// (`c` is the mass centre from `O_k`, all in the body's frame).
#[allow(clippy::too_many_arguments)]
fn finish(
    sys: &System,
    body: &RigidBody,
    origin: PointId,
    joint: Option<Joint>,
    partials: Vec<Option<Spatial>>,
    omega: Components,
    alpha: Components,
    accel: Components,
    c: &Components,
) -> Link {
    let central = in_frame(sys, body, body.frame);
    let inertia = Inertia {
        mass: body.mass,
        first: [Expr::zero(); 3],
        matrix: central,
    }
    .shifted(c);
    let accel_center = add3(&add3(&accel, &cross3(&alpha, c)), &cross3(&omega, &cross3(&omega, c)));
    let force = scale3(&accel_center, -body.mass);
    let torque = add3(&matvec(&central, &alpha), &cross3(&omega, &matvec(&central, &omega)));
    let bias = Spatial {
        angular: add3(&cross3(c, &force), &torque.map(|e| -e)),
        linear: force,
    };
    Link {
        frame: body.frame,
        origin,
        joint,
        partials,
        inertia,
        bias,
        omega,
        alpha,
        accel,
    }
}

/// The first link, in order, of the nearest frame at or above `f` that
/// has one.
fn parent_link(sys: &System, links: &[Link], f: FrameId) -> Option<usize> {
    let mut frame = Some(f);
    while let Some(g) = frame {
        if let Some(j) = links.iter().position(|l| l.frame == g) {
            return Some(j);
        }
        frame = sys.frame_parent(g);
    }
    None
}

/// The body's reference point: from the mass centre up the points whose
/// positions are fixed in the body's frame, to the first that is not (the
/// hinge), where the motion relative to the parent has only the joint's
/// own speeds.
fn reference_point(sys: &System, f: FrameId, mass_center: PointId) -> PointId {
    let fixed = |r: &Vector| {
        r.terms()
            .iter()
            .all(|(g, c)| *g == f && c.iter().all(|&e| sys.dt(e).is_ok_and(|d| d.is_zero())))
    };
    let mut o = mass_center;
    while let Some((p, r)) = sys.tracked_parent(o)
        && fixed(r)
    {
        o = p;
    }
    o
}

/// The body's central inertia matrix in frame `f`.
fn in_frame(sys: &System, body: &RigidBody, f: FrameId) -> Mat3 {
    let d = &body.inertia;
    if d.frame == f {
        return d.matrix;
    }
    let c = sys.dcm(f, d.frame);
    matmul(&matmul(&c, &d.matrix), &transpose(&c))
}
