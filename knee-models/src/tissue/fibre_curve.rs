//! Millard 2012's passive fibre force–length curve, as OpenSim's
//! `FiberForceLengthCurve` builds it when only the two strains are given:
//! two C-shaped quintic Bézier corners, from zero force and slope at
//! normalised length 1 + ε0 through a low-force knee to one normalised
//! force at 1 + ε1, linear beyond.
//!
//! Derived from OpenSim (Apache-2.0): the construction of
//! `SmoothSegmentedFunctionFactory::createFiberForceLengthCurve` and
//! `SegmentedQuinticBezierToolkit::calcQuinticBezierCornerControlPoints`,
//! with the defaults `FiberForceLengthCurve::ensureCurveUpToDate` takes
//! (stiffness at one normalised force 2 / (ε1 − ε0), at low force 0.2,
//! curviness 0.75).

/// OpenSim's normalised stiffness at low force when it is not given.
pub const STIFFNESS_AT_LOW_FORCE: f64 = 0.2;
/// OpenSim's curviness when it is not given.
pub const CURVINESS: f64 = 0.75;

/// The control points of one corner: x then y.
type Corner = ([f64; 6], [f64; 6]);

/// The curve f(λ), λ the fibre length over its optimal length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FibreForceLength {
    /// 1 + ε0: f is zero below.
    pub x0: f64,
    /// 1 + ε1: f is one there and linear beyond.
    pub x1: f64,
    /// The slope at x1, 2 / (ε1 − ε0).
    pub stiffness: f64,
    corners: [Corner; 2],
}

/// Why a curve cannot be built (OpenSim refuses the same).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CurveError {
    /// ε1 must exceed ε0.
    #[error("strain_at_one_norm_force must exceed strain_at_zero_force")]
    Order,
    /// The low-force stiffness 0.2 must be below 1 / (ε1 − ε0).
    #[error("strain_at_one_norm_force - strain_at_zero_force must be below 1 / 0.2 = 5")]
    TooCompliant,
}

/// The corner from (x0, y0) with slope k0 to (x1, y1) with slope k1, its
/// second derivative zero at both ends (OpenSim's construction).
fn corner(x0: f64, y0: f64, k0: f64, x1: f64, y1: f64, k1: f64, c: f64) -> Corner {
    let xc = if (k0 - k1).abs() > f64::EPSILON.sqrt() {
        (y1 - y0 - x1 * k1 + x0 * k0) / (k0 - k1)
    } else {
        (x0 + x1) / 2.0
    };
    let yc = (xc - x1) * k1 + y1;
    let (mut x, mut y) = ([0.0; 6], [0.0; 6]);
    (x[0], y[0], x[5], y[5]) = (x0, y0, x1, y1);
    (x[1], y[1]) = (x0 + c * (xc - x0), y0 + c * (yc - y0));
    (x[4], y[4]) = (x1 + c * (xc - x1), y1 + c * (yc - y1));
    // The inner points give zero second derivative at the ends: with
    // y'' = 0 the y-offsets follow the x-offsets times the end slope.
    x[2] = x[1] + 0.5 * (xc - x[1]);
    y[2] = (x[2] - 2.0 * x[1] + x[0]) * k0 + 2.0 * y[1] - y[0];
    x[3] = x[4] + 0.5 * (xc - x[4]);
    y[3] = (x[3] - 2.0 * x[4] + x[5]) * k1 + 2.0 * y[4] - y[5];
    (x, y)
}

/// A quintic Bézier's value and du-derivative at u.
fn bezier(p: &[f64; 6], u: f64) -> (f64, f64) {
    let v = 1.0 - u;
    let value = p[0] * v.powi(5)
        + 5.0 * p[1] * u * v.powi(4)
        + 10.0 * p[2] * u * u * v.powi(3)
        + 10.0 * p[3] * u.powi(3) * v * v
        + 5.0 * p[4] * u.powi(4) * v
        + p[5] * u.powi(5);
    let d = 5.0
        * ((p[1] - p[0]) * v.powi(4)
            + 4.0 * (p[2] - p[1]) * u * v.powi(3)
            + 6.0 * (p[3] - p[2]) * u * u * v * v
            + 4.0 * (p[4] - p[3]) * u.powi(3) * v
            + (p[5] - p[4]) * u.powi(4));
    (value, d)
}

impl FibreForceLength {
    /// The curve of strains ε0 (zero force) and ε1 (one normalised force).
    pub fn new(strain_at_zero_force: f64, strain_at_one_norm_force: f64) -> Result<Self, CurveError> {
        let (e0, e1) = (strain_at_zero_force, strain_at_one_norm_force);
        if e0.is_nan() || e1.is_nan() || e1 <= e0 {
            return Err(CurveError::Order);
        }
        if STIFFNESS_AT_LOW_FORCE * (e1 - e0) >= 1.0 {
            return Err(CurveError::TooCompliant);
        }
        let (x0, x1) = (1.0 + e0, 1.0 + e1);
        let k1 = 2.0 / (e1 - e0);
        let k_low = STIFFNESS_AT_LOW_FORCE;
        let c = 0.1 + 0.8 * CURVINESS;
        let dx = (0.1 / k1).min(0.1 * (x1 - x0));
        let x_low = x0 + dx;
        // The low-force line meets the axis halfway to x_low.
        let y_low = k_low * (x_low - (x0 + 0.5 * dx));
        Ok(FibreForceLength {
            x0,
            x1,
            stiffness: k1,
            corners: [
                corner(x0, 0.0, 0.0, x_low, y_low, k_low, c),
                corner(x_low, y_low, k_low, x1, 1.0, k1, c),
            ],
        })
    }

    /// f(λ) and df/dλ.
    pub fn eval(&self, lambda: f64) -> (f64, f64) {
        if lambda <= self.x0 {
            return (0.0, 0.0);
        }
        if lambda >= self.x1 {
            return (1.0 + self.stiffness * (lambda - self.x1), self.stiffness);
        }
        let (px, py) = if lambda < self.corners[1].0[0] {
            &self.corners[0]
        } else {
            &self.corners[1]
        };
        let u = solve_u(px, lambda);
        let (y, dy) = bezier(py, u);
        let (_, dx) = bezier(px, u);
        (y, if dx > 0.0 { dy / dx } else { 0.0 })
    }
}

/// The u in [0, 1] where the increasing Bézier `px` equals `x`: Newton's
/// steps, each kept inside a bisection bracket.
fn solve_u(px: &[f64; 6], x: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut u = (x - px[0]) / (px[5] - px[0]);
    for _ in 0..60 {
        let (v, d) = bezier(px, u);
        let r = v - x;
        if r.abs() <= 1e-14 * px[5].abs().max(1.0) {
            break;
        }
        if r > 0.0 {
            hi = u;
        } else {
            lo = u;
        }
        let next = if d > 0.0 { u - r / d } else { f64::NAN };
        u = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
    }
    u
}
