//! An independent numeric reference for the planar chain of
//! [`super::nlink`]: recursive Newton-Euler inverse dynamics, the mass matrix
//! and bias from it, forward dynamics by LU, and Featherstone's articulated
//! body algorithm. Only `f64` and nalgebra, nothing from the engine.
//!
//! Conventions: link `i` has absolute angle `θi = q1 + ... + qi` from the
//! downward vertical, unit axis `di = (sin θi, -cos θi)` from its proximal
//! joint, mass centre at `l/2 · di`, central inertia `m l²/12`. Gravity is
//! `(0, -g)`. Equations are `M(q) u' + bias(q, u) = tau`, so the engine's
//! forcing is `-bias`.

#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// The physical parameters of the chain.
#[derive(Clone, Copy, Debug)]
pub struct Params {
    /// Link mass.
    pub m: f64,
    /// Link length.
    pub l: f64,
    /// Gravitational acceleration (acting along `-y`).
    pub g: f64,
}

impl Params {
    /// The central moment of inertia of one link about z.
    pub fn inertia(&self) -> f64 {
        self.m * self.l * self.l / 12.0
    }
}

type V2 = [f64; 2];

fn add(a: V2, b: V2) -> V2 {
    [a[0] + b[0], a[1] + b[1]]
}

fn scale(s: f64, a: V2) -> V2 {
    [s * a[0], s * a[1]]
}

/// `ẑ × a`.
fn perp(a: V2) -> V2 {
    [-a[1], a[0]]
}

/// The z component of `a × b`.
fn cross(a: V2, b: V2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Per-link kinematics: absolute angle, rate and axis, joint and centre
/// positions and velocities.
pub struct Kinematics {
    /// `θi`.
    pub theta: Vec<f64>,
    /// `ωi = u1 + ... + ui`.
    pub omega: Vec<f64>,
    /// `di`.
    pub axis: Vec<V2>,
    /// The proximal joint of each link.
    pub joint: Vec<V2>,
    /// The mass centre of each link.
    pub centre: Vec<V2>,
    /// The velocity of each mass centre.
    pub centre_velocity: Vec<V2>,
}

/// Positions and velocities from the base out.
pub fn kinematics(p: &Params, q: &[f64], u: &[f64]) -> Kinematics {
    let n = q.len();
    let mut k = Kinematics {
        theta: Vec::with_capacity(n),
        omega: Vec::with_capacity(n),
        axis: Vec::with_capacity(n),
        joint: Vec::with_capacity(n),
        centre: Vec::with_capacity(n),
        centre_velocity: Vec::with_capacity(n),
    };
    let (mut theta, mut omega) = (0.0, 0.0);
    let (mut pos, mut vel) = ([0.0; 2], [0.0; 2]);
    for i in 0..n {
        theta += q[i];
        omega += u[i];
        let d = [theta.sin(), -theta.cos()];
        let vd = scale(omega, perp(d));
        k.theta.push(theta);
        k.omega.push(omega);
        k.axis.push(d);
        k.joint.push(pos);
        k.centre.push(add(pos, scale(p.l / 2.0, d)));
        k.centre_velocity.push(add(vel, scale(p.l / 2.0, vd)));
        pos = add(pos, scale(p.l, d));
        vel = add(vel, scale(p.l, vd));
    }
    k
}

/// Kinetic and potential energy (potential zero at `y = 0`).
pub fn energy(p: &Params, q: &[f64], u: &[f64]) -> (f64, f64) {
    let k = kinematics(p, q, u);
    let mut t = 0.0;
    let mut v = 0.0;
    for i in 0..q.len() {
        let vc = k.centre_velocity[i];
        t += 0.5 * p.m * (vc[0] * vc[0] + vc[1] * vc[1]) + 0.5 * p.inertia() * k.omega[i] * k.omega[i];
        v += p.m * p.g * k.centre[i][1];
    }
    (t, v)
}

/// The power of gravity, `Σ m (0, -g) · v_Gi`.
pub fn gravity_power(p: &Params, q: &[f64], u: &[f64]) -> f64 {
    let k = kinematics(p, q, u);
    k.centre_velocity.iter().map(|v| -p.m * p.g * v[1]).sum()
}

/// Inverse dynamics by recursive Newton-Euler: the joint torques `tau` that
/// give accelerations `udot` at `(q, u)`. `tau_i` is the torque link `i-1`
/// (or N) exerts on link `i` about z.
pub fn inverse_dynamics(p: &Params, q: &[f64], u: &[f64], udot: &[f64]) -> Vec<f64> {
    let n = q.len();
    let k = kinematics(p, q, u);
    // Forward: accelerations. Gravity enters as an upward base acceleration.
    let mut joint_acc: V2 = [0.0, p.g];
    let mut alpha = 0.0;
    let mut alphas = Vec::with_capacity(n);
    let mut centre_acc = Vec::with_capacity(n);
    for (i, &ud) in udot.iter().enumerate() {
        alpha += ud;
        let d = k.axis[i];
        let w = k.omega[i];
        // a_r = α ẑ × d - ω² d, per unit length along the link.
        let rel = add(scale(alpha, perp(d)), scale(-w * w, d));
        alphas.push(alpha);
        centre_acc.push(add(joint_acc, scale(p.l / 2.0, rel)));
        joint_acc = add(joint_acc, scale(p.l, rel));
    }
    // Backward: joint forces and torques from the tip in.
    let mut tau = vec![0.0; n];
    let (mut f_next, mut n_next): (V2, f64) = ([0.0; 2], 0.0);
    for i in (0..n).rev() {
        let d = k.axis[i];
        // Newton: f_i - f_{i+1} = m a'_Gi.
        let f = add(scale(p.m, centre_acc[i]), f_next);
        // Euler about G: n_i - n_{i+1} + (P_i - G) × f_i - (P_{i+1} - G) × f_{i+1} = I α,
        // with P_i - G = -l/2 d and P_{i+1} - G = l/2 d.
        let torque =
            p.inertia() * alphas[i] + n_next + cross(scale(p.l / 2.0, d), f) + cross(scale(p.l / 2.0, d), f_next);
        tau[i] = torque;
        f_next = f;
        n_next = torque;
    }
    tau
}

/// The bias `tau(q, u, 0)` (Coriolis, centrifugal and gravity).
pub fn bias(p: &Params, q: &[f64], u: &[f64]) -> DVector<f64> {
    DVector::from_vec(inverse_dynamics(p, q, u, &vec![0.0; q.len()]))
}

/// The mass matrix by columns: `tau(q, 0, e_j) - tau(q, 0, 0)` with gravity
/// off.
pub fn mass_matrix(p: &Params, q: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    let p0 = Params { g: 0.0, ..*p };
    let zero = vec![0.0; n];
    let b0 = inverse_dynamics(&p0, q, &zero, &zero);
    let mut m = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let col = inverse_dynamics(&p0, q, &zero, &e);
        for i in 0..n {
            m[(i, j)] = col[i] - b0[i];
        }
    }
    m
}

/// Forward dynamics with no joint torques: `udot = M⁻¹ (-bias)` by LU.
pub fn forward_dynamics(p: &Params, q: &[f64], u: &[f64]) -> DVector<f64> {
    mass_matrix(p, q)
        .lu()
        .solve(&(-bias(p, q, u)))
        .expect("the chain's mass matrix is nonsingular")
}

/// `crm(v)`: the planar spatial motion cross product `v ×` for `v = (ω, vx, vy)`.
fn crm(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, 0.0, v[2], 0.0, -v[0], -v[1], v[0], 0.0)
}

/// `crf(v) = -crm(v)ᵀ`: the force cross product `v ×*`.
fn crf(v: &Vector3<f64>) -> Matrix3<f64> {
    -crm(v).transpose()
}

/// Forward dynamics in O(n) by the articulated-body algorithm, with planar
/// spatial vectors `(ω, vx, vy)` / `(n, fx, fy)` all in N's axes and about
/// the origin (so no coordinate transforms between links are needed).
pub fn articulated_body(p: &Params, q: &[f64], u: &[f64]) -> DVector<f64> {
    let n = q.len();
    let k = kinematics(p, q, u);
    let mut s = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    let mut c = Vec::with_capacity(n);
    let mut ia = Vec::with_capacity(n);
    let mut pa = Vec::with_capacity(n);
    let mut v_prev = Vector3::zeros();
    for (i, &ui) in u.iter().enumerate() {
        // A unit rotation about the joint at r gives the origin-point velocity ẑ × (-r).
        let r = k.joint[i];
        let si = Vector3::new(1.0, r[1], -r[0]);
        let vi = v_prev + si * ui;
        // Spatial inertia about the origin of a body with centre cc.
        let cc = k.centre[i];
        let (m, ic) = (p.m, p.inertia());
        let inertia = Matrix3::new(
            ic + m * (cc[0] * cc[0] + cc[1] * cc[1]),
            -m * cc[1],
            m * cc[0],
            -m * cc[1],
            m,
            0.0,
            m * cc[0],
            0.0,
            m,
        );
        c.push(crm(&vi) * si * ui);
        pa.push(crf(&vi) * inertia * vi);
        ia.push(inertia);
        s.push(si);
        v.push(vi);
        v_prev = vi;
    }
    let mut big_u = vec![Vector3::zeros(); n];
    let mut d = vec![0.0; n];
    let mut small_u = vec![0.0; n];
    for i in (0..n).rev() {
        big_u[i] = ia[i] * s[i];
        d[i] = s[i].dot(&big_u[i]);
        small_u[i] = -s[i].dot(&pa[i]);
        if i > 0 {
            let i_a = ia[i] - big_u[i] * big_u[i].transpose() / d[i];
            let p_a = pa[i] + i_a * c[i] + big_u[i] * (small_u[i] / d[i]);
            ia[i - 1] += i_a;
            pa[i - 1] += p_a;
        }
    }
    // Gravity: the base accelerates upward at g.
    let mut a_prev = Vector3::new(0.0, 0.0, p.g);
    let mut udot = DVector::zeros(n);
    for i in 0..n {
        let a = a_prev + c[i];
        udot[i] = (small_u[i] - big_u[i].dot(&a)) / d[i];
        a_prev = a + s[i] * udot[i];
    }
    udot
}
