//! Polar surfaces: a radius `r = R(φ, w)` about an axis, for surfaces that
//! wrap round a body, such as the trochlea and the distal condyles the
//! patella rides on from extension to deep flexion. A height field over a
//! plane turns steep there and cannot follow the surface past its edge; the
//! radius about the flexion axis stays nearly constant all the way round.
//!
//! The axis passes through the frame's reference point along `e_w`; the
//! angle is measured in the `(e_u, e_n)` plane from `e_u` towards `e_n`,
//! `φ = atan2((p - ref)·e_n, (p - ref)·e_u)`, and the radius is the distance
//! from the axis, `r = |(p - ref) - ((p - ref)·e_w) e_w|`. With `u = x`,
//! `w = z`, `normal = y` on the femur, `φ = 0` is anterior, `φ = 90°`
//! superior and `φ = -90°` distal.

use nalgebra::Vector3;

use super::poly::{Jet2, Poly2};
use super::{BicubicHeight, Surface, SurfaceFrame, VecJet, normal_call, normalize};

/// `(φ, w, r)` of body-frame point `p` in polar coordinates about `frame`'s axis (see the
/// module documentation), for a surface of this kind and for fitting one to a mesh.
pub fn polar_coordinates(frame: &SurfaceFrame, p: &Vector3<f64>) -> Vector3<f64> {
    let l = frame.to_local(p);
    Vector3::new(l.z.atan2(l.x), l.y, l.x.hypot(l.z))
}

/// The radius as a function of `(φ, w)` (rad, m → m).
#[derive(Debug, Clone, PartialEq)]
pub enum Radius {
    /// A polynomial of degree 0-5.
    Poly(Poly2),
    /// A bicubic spline through a grid (its frame is unused).
    Grid(BicubicHeight),
}

impl Radius {
    /// The radius and its first and second partials at `(φ, w)`.
    pub(crate) fn jet(&self, phi: f64, w: f64) -> Jet2 {
        match self {
            Radius::Poly(p) => p.jet(phi, w),
            Radius::Grid(g) => g.jet(phi, w),
        }
    }

    fn eval(&self, phi: f64, w: f64, nphi: usize, nw: usize) -> f64 {
        match self {
            Radius::Poly(p) => p.eval(phi, w, nphi, nw),
            Radius::Grid(g) => g.eval(phi, w, nphi, nw),
        }
    }
}

/// A surface `r = R(φ, w)` in polar coordinates about the frame's `e_w` axis.
/// As a [`Surface`] its two coordinates are `(φ, w)` and its height is the radius.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarSurface {
    /// The axis (through the reference point along `e_w`) and the angle's zero (`e_u`) and
    /// quarter turn (`e_n`).
    pub frame: SurfaceFrame,
    /// The radius.
    pub radius: Radius,
}

impl PolarSurface {
    /// `(φ, w, r)` of a body-frame point.
    pub fn coordinates(&self, p: &Vector3<f64>) -> Vector3<f64> {
        polar_coordinates(&self.frame, p)
    }

    /// The body-frame surface point at `(φ, w)`.
    pub fn point(&self, phi: f64, w: f64) -> Vector3<f64> {
        let r = self.radius.eval(phi, w, 0, 0);
        self.frame.point_to_body(&Vector3::new(r * phi.cos(), w, r * phi.sin()))
    }
}

impl Surface for PolarSurface {
    fn frame(&self) -> &SurfaceFrame {
        &self.frame
    }

    /// The outward normal at `(φ, w)`, along `∂s/∂φ × ∂s/∂w = R e_r - R_φ e_φ - R R_w e_w`.
    fn normal(&self, partials: &[u8], phi: f64, w: f64) -> [f64; 3] {
        normal_call(&self.frame, partials, || {
            let r = |i, j| self.radius.eval(phi, w, i, j);
            // Local components are (e_u, e_w, e_n); e_r and e_φ turn in the (e_u, e_n) plane.
            let (s, c) = phi.sin_cos();
            let er = Vector3::new(c, 0.0, s);
            let ep = Vector3::new(-s, 0.0, c);
            let ew = Vector3::y();
            let n = er * r(0, 0) - ep * r(1, 0) - ew * (r(0, 0) * r(0, 1));
            let n_p = er * (2.0 * r(1, 0)) + ep * (r(0, 0) - r(2, 0)) - ew * (r(1, 0) * r(0, 1) + r(0, 0) * r(1, 1));
            let n_w = er * r(0, 1) - ep * r(1, 1) - ew * (r(0, 1) * r(0, 1) + r(0, 0) * r(0, 2));
            let n_pp = er * (3.0 * r(2, 0) - r(0, 0)) + ep * (3.0 * r(1, 0) - r(3, 0))
                - ew * (r(2, 0) * r(0, 1) + 2.0 * r(1, 0) * r(1, 1) + r(0, 0) * r(2, 1));
            let n_pw = er * (2.0 * r(1, 1)) + ep * (r(0, 1) - r(2, 1))
                - ew * (2.0 * r(1, 1) * r(0, 1) + r(1, 0) * r(0, 2) + r(0, 0) * r(1, 2));
            let n_ww = er * r(0, 2) - ep * r(1, 2) - ew * (3.0 * r(0, 1) * r(0, 2) + r(0, 0) * r(0, 3));
            normalize(&VecJet {
                v: n,
                d: [n_p, n_w],
                dd: [[n_pp, n_pw], [n_pw, n_ww]],
            })
        })
    }

    /// The radius at `(φ, w)`, or one of its partials.
    fn height(&self, partials: &[u8], phi: f64, w: f64) -> f64 {
        super::height::height_call(partials, phi, w, |p, w, i, j| self.radius.eval(p, w, i, j))
    }

    fn has_height(&self) -> bool {
        true
    }
}
