//! The seed's normal: two sequential angles, each a polynomial over the surface.

use nalgebra::Vector3;

use super::gap::Jet3;
use super::poly::{Jet2, Poly2};
use super::{Surface, SurfaceFrame, VecJet, normal_call};

/// A surface given by its normal alone, as in the seed (eqs 1.5, 1.6): the normal
/// is `e_n` turned by `α` about `e_u` and then by `β` about the turned `e_w`,
///
/// `n = sin β e_u - sin α cos β e_w + cos α cos β e_n`,
///
/// with `α(u, w)` and `β(u, w)` polynomials of the point's local coordinates
/// (relative to the reference point). With `(e_u, e_w, e_n)` right-handed both
/// turns are right-handed; with a left-handed triple the formula still holds,
/// the angles just change sign. There is no height: a model with this surface
/// constrains the contact velocity along the normal (the seed's form).
#[derive(Debug, Clone, PartialEq)]
pub struct NormalAngles {
    /// The axes and reference point.
    pub frame: SurfaceFrame,
    /// The first angle (rad), about `e_u`.
    pub alpha: Poly2,
    /// The second angle (rad), about the turned `e_w`.
    pub beta: Poly2,
}

/// The angles of a unit normal given in local components: the inverse of the formula
/// in [`NormalAngles`]. Defined for normals with a positive `e_n` component.
pub fn angles_of(n: &Vector3<f64>) -> (f64, f64) {
    let beta = n.x.clamp(-1.0, 1.0).asin();
    let alpha = (-n.y).atan2(n.z);
    (alpha, beta)
}

/// The local normal of the angles, with its partials through the chain rule.
pub(crate) fn normal_jet(al: &Jet2, be: &Jet2) -> VecJet {
    let (sa, ca) = al.v.sin_cos();
    let (sb, cb) = be.v.sin_cos();
    let n = Vector3::new(sb, -sa * cb, ca * cb);
    let n_a = Vector3::new(0.0, -ca * cb, -sa * cb);
    let n_b = Vector3::new(cb, sa * sb, -ca * sb);
    let n_aa = Vector3::new(0.0, sa * cb, -ca * cb);
    let n_ab = Vector3::new(0.0, ca * sb, sa * sb);
    let n_bb = -n;
    let mut jet = VecJet {
        v: n,
        d: [Vector3::zeros(); 2],
        dd: [[Vector3::zeros(); 2]; 2],
    };
    for i in 0..2 {
        jet.d[i] = n_a * al.d(i) + n_b * be.d(i);
        for j in 0..2 {
            jet.dd[i][j] = n_aa * (al.d(i) * al.d(j))
                + n_ab * (al.d(i) * be.d(j) + al.d(j) * be.d(i))
                + n_bb * (be.d(i) * be.d(j))
                + n_a * al.dd(i, j)
                + n_b * be.dd(i, j);
        }
    }
    jet
}

impl NormalAngles {
    /// `(α, β)` at `(u, w)`.
    pub fn angles(&self, u: f64, w: f64) -> (f64, f64) {
        (self.alpha.eval(u, w, 0, 0), self.beta.eval(u, w, 0, 0))
    }
}

impl Surface for NormalAngles {
    fn frame(&self) -> &SurfaceFrame {
        &self.frame
    }

    /// None: the angles give a normal, not a position.
    fn gap(&self, _: &Vector3<f64>) -> Option<Jet3> {
        None
    }

    fn normal(&self, partials: &[u8], u: f64, w: f64) -> [f64; 3] {
        normal_call(&self.frame, partials, || {
            normal_jet(&self.alpha.jet(u, w), &self.beta.jet(u, w))
        })
    }

    fn height(&self, _partials: &[u8], _u: f64, _w: f64) -> f64 {
        f64::NAN
    }

    fn has_height(&self) -> bool {
        false
    }
}
