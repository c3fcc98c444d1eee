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
//!
//! A radius fitted to a mesh is unsupported past the data's edges, where a
//! polynomial's extrapolation can fall steeply (the fitted medial
//! trochlea's drops by 19 mm within 20° above its data) and leave a hollow
//! that traps whatever rides there. A surface's [`Span`] marks those edges,
//! as lines `φ = φ_e + b w` since a facet's edge slants across it, and past
//! them the radius levels off: in the sheared angle `ψ = φ - b w`, along
//! which the edge is straight, `R = R_e + R_ψ,e τ (1 - e^{-|ψ - ψ_e|/τ})`
//! (sign-adjusted) with `τ` = [`LEVELLING_ANGLE`]. The surface and its
//! normal stay continuous at the edge and the radius changes by at most
//! `|R_ψ| τ` beyond it.

use nalgebra::Vector3;

use super::gap::{Jet3, polar_gap};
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

    /// Every partial `∂^(a+m) R / ∂φ^a ∂w^m` with `a + m ≤ 3` at `(φ, w)`, as `table[a][m]`.
    fn partials3(&self, phi: f64, w: f64) -> [[f64; 4]; 4] {
        match self {
            Radius::Poly(p) => p.partials::<4>(phi, w),
            Radius::Grid(g) => {
                std::array::from_fn(|a| std::array::from_fn(|m| if a + m <= 3 { g.eval(phi, w, a, m) } else { 0.0 }))
            }
        }
    }

    fn eval(&self, phi: f64, w: f64, nphi: usize, nw: usize) -> f64 {
        match self {
            Radius::Poly(p) => p.eval(phi, w, nphi, nw),
            Radius::Grid(g) => g.eval(phi, w, nphi, nw),
        }
    }
}

/// The angle over which the radius's slope in `ψ` fades to zero past an
/// edge of a surface's span, rad (5°): short enough that the radius changes
/// little beyond the data (under 2 mm at the fitted trochleae's slopes of
/// at most 20 mm/rad), long enough that the normal turns gradually, over
/// a few millimetres of travel, rather than at a crease.
pub const LEVELLING_ANGLE: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// An edge of a span: the line `φ = phi + slope w` in `(φ, w)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// The edge's angle at `w = 0`, rad.
    pub phi: f64,
    /// How the edge's angle changes across the surface, rad/m.
    pub slope: f64,
}

impl Edge {
    /// The edge's angle at `w`.
    pub fn at(&self, w: f64) -> f64 {
        self.phi + self.slope * w
    }
}

/// Where a polar surface's radius holds: between two edges in `φ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// The edge below which the radius levels off (towards negative `φ`).
    pub lower: Edge,
    /// The edge above which it levels off.
    pub upper: Edge,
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
    /// Where `radius` holds, such as a fit's data; past its edges the radius
    /// levels off (see the module documentation). `None` takes `radius` everywhere.
    pub span: Option<Span>,
}

impl PolarSurface {
    /// `∂^(i+j) R / ∂φ^i ∂w^j` at `(φ, w)`, levelled off past the span.
    pub fn radius_partial(&self, phi: f64, w: f64, i: usize, j: usize) -> f64 {
        match self.beyond_span(phi, w) {
            None => self.radius.eval(phi, w, i, j),
            Some(b) => {
                let phi_e = b.edge.at(w);
                partial_beyond(&b, i, j, &|a, m| self.radius.eval(phi_e, w, a, m))
            }
        }
    }

    /// The radius and its first and second partials at `(φ, w)`, levelled off past the span.
    pub(crate) fn radius_jet(&self, phi: f64, w: f64) -> Jet2 {
        let Some(b) = self.beyond_span(phi, w) else {
            return self.radius.jet(phi, w);
        };
        // A second partial past the edge takes the radius's partials on the
        // edge to third order: found once, not once per term.
        let edge = self.radius.partials3(b.edge.at(w), w);
        let r = |i, j| partial_beyond(&b, i, j, &|a, m| edge[a][m]);
        Jet2 {
            v: r(0, 0),
            u: r(1, 0),
            w: r(0, 1),
            uu: r(2, 0),
            uw: r(1, 1),
            ww: r(0, 2),
        }
    }

    /// Where `(φ, w)` lies past the span, if it does.
    fn beyond_span(&self, phi: f64, w: f64) -> Option<Beyond> {
        let span = self.span?;
        let (edge, side) = if phi > span.upper.at(w) {
            (span.upper, 1.0)
        } else if phi < span.lower.at(w) {
            (span.lower, -1.0)
        } else {
            return None;
        };
        let fade = (-(phi - edge.at(w)).abs() / LEVELLING_ANGLE).exp();
        Some(Beyond {
            edge,
            side,
            fade,
            rise: side * LEVELLING_ANGLE * (1.0 - fade),
        })
    }

    /// `(φ, w, r)` of a body-frame point.
    pub fn coordinates(&self, p: &Vector3<f64>) -> Vector3<f64> {
        polar_coordinates(&self.frame, p)
    }

    /// The body-frame surface point at `(φ, w)`.
    pub fn point(&self, phi: f64, w: f64) -> Vector3<f64> {
        let r = self.radius_partial(phi, w, 0, 0);
        self.frame.point_to_body(&Vector3::new(r * phi.cos(), w, r * phi.sin()))
    }
}

impl Surface for PolarSurface {
    fn frame(&self) -> &SurfaceFrame {
        &self.frame
    }

    fn gap(&self, p: &Vector3<f64>) -> Option<Jet3> {
        Some(polar_gap(&self.frame, p, |phi, w| self.radius_jet(phi, w)))
    }

    /// The outward normal at `(φ, w)`, along `∂s/∂φ × ∂s/∂w = R e_r - R_φ e_φ - R R_w e_w`.
    fn normal(&self, partials: &[u8], phi: f64, w: f64) -> [f64; 3] {
        normal_call(&self.frame, partials, || {
            let r = |i, j| self.radius_partial(phi, w, i, j);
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
        super::height::height_call(partials, phi, w, |p, w, i, j| self.radius_partial(p, w, i, j))
    }

    fn has_height(&self) -> bool {
        true
    }
}

/// A point past an edge of a span: the edge, which one (+1 the upper, -1
/// the lower), the slope's remaining fraction `e^{-|ψ - ψ_e|/τ}` and the
/// levelled offset `∫ fraction dψ` from the edge.
struct Beyond {
    edge: Edge,
    side: f64,
    fade: f64,
    rise: f64,
}

/// `∂^(i+j) R / ∂φ^i ∂w^j` past edge `b`, from `edge(a, m)`, the radius's
/// `∂^(a+m) R / ∂φ^a ∂w^m` on the edge at the same `w`.
fn partial_beyond(b: &Beyond, i: usize, j: usize, edge: &impl Fn(usize, usize) -> f64) -> f64 {
    // ∂_w at fixed φ is ∂_w - b ∂_ψ at fixed ψ.
    (0..=j)
        .map(|k| binomial(j, k) * (-b.edge.slope).powi(k as i32) * levelled(b, i + k, j - k, edge))
        .sum()
}

/// `∂^(a+c) / ∂ψ^a ∂w^c` of the levelled radius in `(ψ, w)`, past edge `b`.
fn levelled(b: &Beyond, a: usize, c: usize, edge: &impl Fn(usize, usize) -> f64) -> f64 {
    let slope = sheared(b.edge, 1, c, edge);
    match a {
        0 => sheared(b.edge, 0, c, edge) + slope * b.rise,
        _ => slope * b.fade * (-b.side / LEVELLING_ANGLE).powi(a as i32 - 1),
    }
}

/// `∂^(a+c) / ∂ψ^a ∂w^c` of `R(ψ + b w, w)` on the edge `ψ = ψ_e`, where
/// `∂_w` at fixed `ψ` is `∂_w + b ∂_φ`.
fn sheared(edge_line: Edge, a: usize, c: usize, edge: &impl Fn(usize, usize) -> f64) -> f64 {
    (0..=c)
        .map(|m| binomial(c, m) * edge_line.slope.powi(m as i32) * edge(a + m, c - m))
        .sum()
}

/// `n` choose `k`, for the few orders a surface's partials reach.
fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}
