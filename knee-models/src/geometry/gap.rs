//! The contact gap: one scalar function of a body-frame point that is zero on
//! a surface and positive outside it, whatever the surface's representation,
//! so that a model's contact constraint is `gap(x, y, z) = 0` and the normal
//! force is the multiplier times `|∇gap|`.
//!
//! For a height field the gap is the height of the point above the surface,
//! `(p - ref)·e_n - h(u, w)`; for a polar surface it is the distance from the
//! axis less the radius, `r - R(φ, w)`. Both have `|∇gap| = 1` where the
//! surface is flat in its own coordinates.

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector2, Vector3};

use super::polar::PolarSurface;
use super::poly::Jet2;
use super::{Order, SurfaceFrame};

/// A scalar field of a body-frame point with its gradient and Hessian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet3 {
    /// The value.
    pub v: f64,
    /// The gradient, body-frame components.
    pub d: Vector3<f64>,
    /// The Hessian, body-frame components.
    pub dd: Matrix3<f64>,
}

impl Jet3 {
    /// The value or partial that `partials` asks for (argument indices 0-2 are
    /// the body-frame x, y, z), NaN for an order above two or a bad index.
    pub fn select(&self, partials: &[u8]) -> f64 {
        match Order::parse(partials, 3) {
            Some(Order::Value) => self.v,
            Some(Order::First(a)) => self.d[a],
            Some(Order::Second(a, b)) => self.dd[(a, b)],
            None => f64::NAN,
        }
    }

    /// The same field with the derivatives taken in local `(u, w, n)` axes turned into
    /// body-frame ones.
    fn to_body(self, frame: &SurfaceFrame) -> Jet3 {
        // Rows of `m` are e_u, e_w, e_n in body components: local = m (p - ref).
        let m = Matrix3::from_rows(&[
            frame.u.vector().transpose(),
            frame.w.vector().transpose(),
            frame.n.vector().transpose(),
        ]);
        Jet3 {
            v: self.v,
            d: m.transpose() * self.d,
            dd: m.transpose() * self.dd * m,
        }
    }
}

/// The gap of a height field at body-frame point `p`; `h` gives the height and
/// its partials at the point's `(u, w)`.
pub(crate) fn height_gap(frame: &SurfaceFrame, p: &Vector3<f64>, h: impl Fn(f64, f64) -> Jet2) -> Jet3 {
    let l = frame.to_local(p);
    let h = h(l.x, l.y);
    Jet3 {
        v: l.z - h.v,
        d: Vector3::new(-h.u, -h.w, 1.0),
        dd: -Matrix3::new(h.uu, h.uw, 0.0, h.uw, h.ww, 0.0, 0.0, 0.0, 0.0),
    }
    .to_body(frame)
}

/// The gap `r - R(φ, w)` of a polar surface at body-frame point `p`, by the
/// chain rule through `r(u, n)` and `φ(u, n)`.
pub(crate) fn polar_gap(s: &PolarSurface, p: &Vector3<f64>) -> Jet3 {
    let l = s.frame.to_local(p);
    let (x, w, y) = (l.x, l.y, l.z);
    let r2 = x * x + y * y;
    let r = r2.sqrt();
    let big_r = s.radius.jet(y.atan2(x), w);
    // Local order (u, w, n) = (x, w, y); r and φ depend on x and y only.
    let r_d = Vector3::new(x / r, 0.0, y / r);
    let p_d = Vector3::new(-y / r2, 0.0, x / r2);
    let r3 = r2 * r;
    let r4 = r2 * r2;
    let r_dd = Matrix3::new(
        y * y / r3,
        0.0,
        -x * y / r3,
        0.0,
        0.0,
        0.0,
        -x * y / r3,
        0.0,
        x * x / r3,
    );
    let p_dd = Matrix3::new(
        2.0 * x * y / r4,
        0.0,
        (y * y - x * x) / r4,
        0.0,
        0.0,
        0.0,
        (y * y - x * x) / r4,
        0.0,
        -2.0 * x * y / r4,
    );
    let w_d = Vector3::y();
    let cross = p_d * w_d.transpose() + w_d * p_d.transpose();
    Jet3 {
        v: r - big_r.v,
        d: r_d - p_d * big_r.u - w_d * big_r.w,
        dd: r_dd
            - p_dd * big_r.u
            - p_d * p_d.transpose() * big_r.uu
            - cross * big_r.uw
            - w_d * w_d.transpose() * big_r.ww,
    }
    .to_body(&s.frame)
}

/// The gap of a sphere of radius `r` centred at body-frame point `p` against
/// a height field: the signed distance from `p` to the surface less `r`, so
/// zero where the sphere touches it. `h` gives the height and its partials
/// at local `(u, w)`. The foot point (the closest surface point) is found by
/// Newton's method from straight below `p`; `None` if that fails, which on a
/// smooth plateau means `p` is farther away than the surface's curvature
/// radius.
///
/// The gradient is the unit normal at the foot, so a contact's multiplier is
/// its normal force, and that force's line passes through both the foot and
/// the centre: it has the same moment applied at either.
pub(crate) fn sphere_height_gap(
    frame: &SurfaceFrame,
    p: &Vector3<f64>,
    r: f64,
    h: impl Fn(f64, f64) -> Jet2,
) -> Option<Jet3> {
    let q = frame.to_local(p);
    // Start from the point below q along the normal there, not straight
    // below: on a sloped plateau that is within a slope's curvature of the
    // foot.
    let below = h(q.x, q.y);
    let m = Vector3::new(-below.u, -below.w, 1.0);
    let start = q - m * ((q.z - below.v) / m.norm_squared());
    let (mut u, mut w) = (start.x, start.y);
    for _ in 0..100 {
        let at = FootTerms::new(&q, u, w, &h);
        let step = at.jacobian.try_inverse()? * at.gradient;
        // Damped: a centre far off a fitted patch (an assembly's first
        // Newton steps put it there) would otherwise send the search into
        // the polynomial's wild extrapolation.
        let step = step * (MAX_FOOT_STEP / step.norm()).min(1.0);
        u -= step.x;
        w -= step.y;
        // Newton converges quadratically: once a step is below a picometre
        // the foot is exact to rounding.
        if step.norm() < 1e-12 {
            let at = FootTerms::new(&q, u, w, &h);
            let m = Vector3::new(-at.h.u, -at.h.w, 1.0);
            let n = m / m.norm();
            let dn = |dm: Vector3<f64>| (dm - n * n.dot(&dm)) / m.norm();
            let shape = Matrix3x2::from_columns(&[
                dn(Vector3::new(-at.h.uu, -at.h.uw, 0.0)),
                dn(Vector3::new(-at.h.uw, -at.h.ww, 0.0)),
            ]);
            return Some(
                Jet3 {
                    v: at.offset.dot(&n) - r,
                    d: n,
                    // ∂n/∂p, through the foot's dependence on p: the
                    // distance's Hessian.
                    dd: shape * at.jacobian.try_inverse()? * at.tangents,
                }
                .to_body(frame),
            );
        }
    }
    None
}

/// The longest step of the foot-point search, m.
const MAX_FOOT_STEP: f64 = 0.002;

/// What the foot-point search needs at a trial foot `(u, w)` of local point
/// `q`, from `D = ½|q - X(u, w)|²` with `X = (u, w, h(u, w))`.
struct FootTerms {
    h: Jet2,
    /// `q - X`.
    offset: Vector3<f64>,
    /// `∂D/∂(u, w)`: zero at the foot.
    gradient: Vector2<f64>,
    /// `∂²D/∂(u, w)²`.
    jacobian: Matrix2<f64>,
    /// Rows `∂X/∂u`, `∂X/∂w`; the foot moves with `q` as `jacobian⁻¹ tangents`.
    tangents: Matrix2x3<f64>,
}

impl FootTerms {
    fn new(q: &Vector3<f64>, u: f64, w: f64, h: &impl Fn(f64, f64) -> Jet2) -> FootTerms {
        let h = h(u, w);
        let offset = q - Vector3::new(u, w, h.v);
        let xu = Vector3::new(1.0, 0.0, h.u);
        let xw = Vector3::new(0.0, 1.0, h.w);
        let c = offset.z;
        let cross = h.u * h.w - c * h.uw;
        FootTerms {
            gradient: Vector2::new(-offset.dot(&xu), -offset.dot(&xw)),
            jacobian: Matrix2::new(1.0 + h.u * h.u - c * h.uu, cross, cross, 1.0 + h.w * h.w - c * h.ww),
            tangents: Matrix2x3::from_rows(&[xu.transpose(), xw.transpose()]),
            h,
            offset,
        }
    }
}
