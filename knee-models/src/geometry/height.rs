//! Height fields: a surface `h(u, w)` above the `(u, w)` plane, whose gradient
//! gives the normal and whose value gives a position-level contact constraint.

use nalgebra::Vector3;

use super::gap::{Foot, Jet3, height_gap, sphere_height_gap};
use super::poly::{Jet2, Poly2};
use super::{Order, Surface, SurfaceFrame, VecJet, normal_call, normalize};

/// The unit normal of a height field from its partials `h[(i, j)] = ∂^(i+j)h/∂u^i∂w^j`
/// up to third order: `n = (-h_u, -h_w, 1)/|...|` in local axes.
fn height_normal(h: impl Fn(usize, usize) -> f64) -> VecJet {
    let grad = |i: usize, j: usize| Vector3::new(-h(i + 1, j), -h(i, j + 1), 0.0);
    let unit = [(1, 0), (0, 1)];
    let mut v = VecJet {
        v: grad(0, 0) + Vector3::z(),
        d: [Vector3::zeros(); 2],
        dd: [[Vector3::zeros(); 2]; 2],
    };
    for a in 0..2 {
        v.d[a] = grad(unit[a].0, unit[a].1);
        for b in 0..2 {
            v.dd[a][b] = grad(unit[a].0 + unit[b].0, unit[a].1 + unit[b].1);
        }
    }
    normalize(&v)
}

/// The height call shared by the height fields.
pub(crate) fn height_call(partials: &[u8], u: f64, w: f64, h: impl Fn(f64, f64, usize, usize) -> f64) -> f64 {
    match Order::parse(partials, 2) {
        Some(Order::Value) => h(u, w, 0, 0),
        Some(Order::First(0)) => h(u, w, 1, 0),
        Some(Order::First(_)) => h(u, w, 0, 1),
        Some(Order::Second(0, 0)) => h(u, w, 2, 0),
        Some(Order::Second(1, 1)) => h(u, w, 0, 2),
        Some(Order::Second(_, _)) => h(u, w, 1, 1),
        None => f64::NAN,
    }
}

/// A polynomial height field `h(u, w)` of degree 1-5.
#[derive(Debug, Clone, PartialEq)]
pub struct PolyHeight {
    /// The axes and reference point.
    pub frame: SurfaceFrame,
    /// The height above the reference point along `e_n` (m), in local `(u, w)` (m).
    pub height: Poly2,
}

impl Surface for PolyHeight {
    fn frame(&self) -> &SurfaceFrame {
        &self.frame
    }

    fn gap(&self, p: &Vector3<f64>) -> Option<Jet3> {
        Some(height_gap(&self.frame, p, |u, w| self.height.jet(u, w)))
    }

    fn sphere_gap_near(&self, p: &Vector3<f64>, r: f64, hint: Option<&Foot>) -> Option<(Jet3, Foot)> {
        sphere_height_gap(&self.frame, p, r, |u, w| self.height.jet(u, w), hint)
    }

    fn normal(&self, partials: &[u8], u: f64, w: f64) -> [f64; 3] {
        normal_call(&self.frame, partials, || {
            height_normal(|i, j| self.height.eval(u, w, i, j))
        })
    }

    fn height(&self, partials: &[u8], u: f64, w: f64) -> f64 {
        height_call(partials, u, w, |u, w, i, j| self.height.eval(u, w, i, j))
    }

    fn has_height(&self) -> bool {
        true
    }
}

/// A height field interpolating a grid of heights by a tensor product of natural
/// cubic splines, so `h` is C² and the normal C¹ (its second derivatives jump at
/// the knot lines, where the spline's third derivative does). Beyond the grid the
/// end pieces continue linearly, as a natural spline's do.
#[derive(Debug, Clone, PartialEq)]
pub struct BicubicHeight {
    /// The axes and reference point.
    pub frame: SurfaceFrame,
    us: Vec<f64>,
    ws: Vec<f64>,
    /// One spline along `u` per grid line `w = ws[j]`.
    rows: Vec<super::path::Spline1>,
    /// The natural-spline operator on `ws` (see `Spline1::operator`).
    w_operator: Vec<Vec<f64>>,
}

impl BicubicHeight {
    /// Interpolates `heights[j][i]` at `(us[i], ws[j])` (local coordinates, m; both
    /// strictly increasing, at least two of each). `None` if the shapes disagree.
    pub fn new(frame: SurfaceFrame, us: Vec<f64>, ws: Vec<f64>, heights: &[Vec<f64>]) -> Option<Self> {
        if heights.len() != ws.len() || ws.len() < 2 || !super::path::increasing(&ws) {
            return None;
        }
        let rows = heights
            .iter()
            .map(|row| super::path::Spline1::new(us.clone(), row.clone()))
            .collect::<Option<Vec<_>>>()?;
        let w_operator = super::path::Spline1::operator(&ws)?;
        Some(Self {
            frame,
            us,
            ws,
            rows,
            w_operator,
        })
    }

    /// The height and its first and second partials at `(u, w)`, from
    /// three splines along `w`, one per derivative in `u`.
    pub(crate) fn jet(&self, u: f64, w: f64) -> Jet2 {
        let (d0, d1, d2) = (self.along_w(u, 0), self.along_w(u, 1), self.along_w(u, 2));
        let at = |knots: &Knots, nw| knots.eval(&self.ws, w, nw);
        Jet2 {
            v: at(&d0, 0),
            u: at(&d1, 0),
            w: at(&d0, 1),
            uu: at(&d2, 0),
            uw: at(&d1, 1),
            ww: at(&d0, 2),
        }
    }

    /// The grid's `u` and `w` knots.
    pub fn knots(&self) -> (&[f64], &[f64]) {
        (&self.us, &self.ws)
    }

    pub(crate) fn eval(&self, u: f64, w: f64, nu: usize, nw: usize) -> f64 {
        self.along_w(u, nu).eval(&self.ws, w, nw)
    }

    /// The natural spline along `w` through the `u`-splines' `nu`-th
    /// derivatives at `u`: each `u`-spline is evaluated once, and the knot
    /// curvatures come from the shared operator, so nothing is solved.
    fn along_w(&self, u: f64, nu: usize) -> Knots {
        let values: Vec<f64> = self.rows.iter().map(|row| row.eval(u, nu)).collect();
        let curvatures = self
            .w_operator
            .iter()
            .map(|weights| weights.iter().zip(&values).map(|(l, c)| l * c).sum())
            .collect();
        Knots { values, curvatures }
    }
}

/// A natural spline's values and second derivatives at its knots.
struct Knots {
    values: Vec<f64>,
    curvatures: Vec<f64>,
}

impl Knots {
    /// The `n`-th derivative at `x` of the spline on knots `xs`.
    fn eval(&self, xs: &[f64], x: f64, n: usize) -> f64 {
        super::path::eval_natural(xs, |j| self.values[j], |j| self.curvatures[j], x, n)
    }
}

impl Surface for BicubicHeight {
    fn frame(&self) -> &SurfaceFrame {
        &self.frame
    }

    fn gap(&self, p: &Vector3<f64>) -> Option<Jet3> {
        Some(height_gap(&self.frame, p, |u, w| self.jet(u, w)))
    }

    fn sphere_gap_near(&self, p: &Vector3<f64>, r: f64, hint: Option<&Foot>) -> Option<(Jet3, Foot)> {
        sphere_height_gap(&self.frame, p, r, |u, w| self.jet(u, w), hint)
    }

    fn normal(&self, partials: &[u8], u: f64, w: f64) -> [f64; 3] {
        normal_call(&self.frame, partials, || height_normal(|i, j| self.eval(u, w, i, j)))
    }

    fn height(&self, partials: &[u8], u: f64, w: f64) -> f64 {
        height_call(partials, u, w, |u, w, i, j| self.eval(u, w, i, j))
    }

    fn has_height(&self) -> bool {
        true
    }
}
