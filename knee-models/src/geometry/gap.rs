//! The contact gap: one scalar function of a body-frame point that is zero on
//! a surface and positive outside it, whatever the surface's representation,
//! so that a model's contact constraint is `gap(x, y, z) = 0` and the normal
//! force is the multiplier times `|∇gap|`.
//!
//! For a height field the gap is the height of the point above the surface,
//! `(p - ref)·e_n - h(u, w)`; for a polar surface it is the distance from the
//! axis less the radius, `r - R(φ, w)`. Both have `|∇gap| = 1` where the
//! surface is flat in its own coordinates.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use super::SurfaceFrame;
use super::poly::Jet2;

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
/// chain rule through `r(u, n)` and `φ(u, n)`; `radius` gives `R` and its
/// partials at `(φ, w)`.
pub(crate) fn polar_gap(frame: &SurfaceFrame, p: &Vector3<f64>, radius: impl Fn(f64, f64) -> Jet2) -> Jet3 {
    let l = frame.to_local(p);
    let (x, w, y) = (l.x, l.y, l.z);
    let r2 = x * x + y * y;
    let r = r2.sqrt();
    let big_r = radius(y.atan2(x), w);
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
    .to_body(frame)
}

/// The gap of a sphere of radius `r` centred at body-frame point `p` against
/// a height field: the height of `p` above the surface's offset by `r` (the
/// surface every point of which is `r` from it along its normal), so zero
/// where the sphere touches the surface. `h` gives the height and its
/// partials at local `(u, w)`.
///
/// The offset surface over `p` is found from its foot `(u, w)`, the surface
/// point whose normal passes under `p`: `(u, w) + r n_uw(u, w) = (p_u, p_w)`,
/// by damped Newton. The offset surface's slope is the surface's slope at
/// the foot, so the gap's gradient is `(-h_u, -h_w, 1)` there, along the
/// foot's normal, and its Hessian `-∇²h K⁻¹` with `K` the Jacobian of that
/// equation: no third derivatives. Unlike the distance from `p`, the height
/// is defined however far `p` is from the surface (an assembly's first
/// Newton steps take it far); it fails only where the offset surface folds,
/// where the surface is concave with a radius below `r` and the sphere would
/// bridge the hollow. `None` there.
///
/// `hint`, the foot of a nearby earlier call, starts the search where that
/// foot moves to first order: the equations evaluate the gap at points a
/// Newton or difference step apart, and from there one iteration or two
/// reach the foot, where a cold start takes five. A hinted search that
/// fails is tried again cold.
pub(crate) fn sphere_height_gap(
    frame: &SurfaceFrame,
    p: &Vector3<f64>,
    r: f64,
    h: impl Fn(f64, f64) -> Jet2,
    hint: Option<&Foot>,
) -> Option<(Jet3, Foot)> {
    let q = frame.to_local(p);
    let target = Vector2::new(q.x, q.y);
    // Only from nearby: the first-order move is good for a Newton or a
    // difference step, and from millimetres away, where `K⁻¹` can be large
    // near a fold, it may start the search in another foot's basin.
    let hinted = hint
        .map(|foot| (foot.at, foot.k_inv * (target - foot.target)))
        .filter(|(_, moved)| moved.norm() <= MAX_HINT_MOVE)
        .and_then(|(at, moved)| foot_search(frame, &q, r, &h, at + moved));
    // Cold: back along the normal of the point straight below, by the
    // radius, off the foot only as far as the normal turns over that span.
    hinted.or_else(|| foot_search(frame, &q, r, &h, 2.0 * target - OffsetFoot::new(q.x, q.y, r, &h).over))
}

/// Newton's search for the foot under local point `q` from `start`.
fn foot_search(
    frame: &SurfaceFrame,
    q: &Vector3<f64>,
    r: f64,
    h: &impl Fn(f64, f64) -> Jet2,
    start: Vector2<f64>,
) -> Option<(Jet3, Foot)> {
    let target = Vector2::new(q.x, q.y);
    let (mut u, mut w) = (start.x, start.y);
    for _ in 0..100 {
        let at = OffsetFoot::new(u, w, r, h);
        let k_inv = at.k.try_inverse()?;
        let miss = at.over - target;
        if miss.norm() < FOOT_TOL {
            // The offset surface folded over itself where `K` is not
            // positive (an eigenvalue at or below zero: the determinant, or
            // with both negative the trace): the sphere would bridge a
            // hollow narrower than itself, and this foot is on the
            // inside-out branch.
            if at.k.determinant() <= 0.0 || at.k.trace() <= 0.0 {
                return None;
            }
            let hess = Matrix2::new(at.h.uu, at.h.uw, at.h.uw, at.h.ww);
            let dd = -hess * k_inv;
            let jet = Jet3 {
                v: q.z - at.height,
                d: Vector3::new(-at.h.u, -at.h.w, 1.0),
                dd: Matrix3::new(dd[(0, 0)], dd[(0, 1)], 0.0, dd[(1, 0)], dd[(1, 1)], 0.0, 0.0, 0.0, 0.0),
            };
            let foot = Foot {
                at: Vector2::new(u, w),
                target,
                k_inv,
            };
            return Some((jet.to_body(frame), foot));
        }
        let step = k_inv * miss;
        // Damped: off a fitted patch the polynomial's extrapolation is wild.
        let step = step * (MAX_FOOT_STEP / step.norm()).min(1.0);
        u -= step.x;
        w -= step.y;
    }
    None
}

/// Where a sphere's centre found its foot on a height field, for the next
/// search nearby (see [`Surface::sphere_gap_near`](super::Surface::sphere_gap_near)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foot {
    /// The foot, local `(u, w)`.
    at: Vector2<f64>,
    /// The centre's local `(u, w)`.
    target: Vector2<f64>,
    /// How the foot moves with the centre there: the inverse of the offset
    /// map's Jacobian `K`.
    k_inv: Matrix2<f64>,
}

impl Foot {
    /// How the offset surface's ground area under the sphere compares with
    /// the surface's under its foot, `det K`: 1 over a plane, above 1 over a
    /// dome, falling to 0 where the surface is as concave as the sphere and
    /// the offset surface folds (the sphere would touch a trough along two
    /// lines, which one contact point cannot describe).
    pub fn offset_area_ratio(&self) -> f64 {
        1.0 / self.k_inv.determinant()
    }
}

/// How far, m, the offset surface over the foot found may miss the centre:
/// about a thousand times the rounding of a coordinate of a few centimetres,
/// and a hundredth of the contacts' projection tolerance. Newton's quadratic
/// convergence takes a miss of a micrometre below it in two iterations
/// (1e-6, about 5e-12, then rounding).
const FOOT_TOL: f64 = 1e-14;

/// The farthest, m, a hint moves the foot before the search starts there.
const MAX_HINT_MOVE: f64 = 5e-4;

/// The longest step of the foot search, m.
const MAX_FOOT_STEP: f64 = 0.002;

/// The offset surface's point from a trial foot `(u, w)` on the surface.
struct OffsetFoot {
    h: Jet2,
    /// Where the point is over the surface's plane, `(u, w) + r n_uw`.
    over: Vector2<f64>,
    /// Its height, `h + r n_n`.
    height: f64,
    /// `∂ over / ∂(u, w)`.
    k: Matrix2<f64>,
}

impl OffsetFoot {
    fn new(u: f64, w: f64, r: f64, h: &impl Fn(f64, f64) -> Jet2) -> OffsetFoot {
        let h = h(u, w);
        let m = Vector3::new(-h.u, -h.w, 1.0);
        let len = m.norm();
        let n = m / len;
        // ∂n/∂u and ∂n/∂w: the normalised gradient's derivatives.
        let dn = |dm: Vector3<f64>| (dm - n * n.dot(&dm)) / len;
        let (nu, nw) = (dn(Vector3::new(-h.uu, -h.uw, 0.0)), dn(Vector3::new(-h.uw, -h.ww, 0.0)));
        OffsetFoot {
            over: Vector2::new(u + r * n.x, w + r * n.y),
            height: h.v + r * n.z,
            k: Matrix2::new(1.0 + r * nu.x, r * nw.x, r * nu.y, 1.0 + r * nw.y),
            h,
        }
    }
}
