//! Weighted linear least squares over polynomial bases, with the per-degree
//! figures and the rule that picks a degree.

use crate::geometry::poly::{exponents2, terms2};

/// One sample: the variables, the value and a weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The first variable (`u`, or `θ` for one-variable fits).
    pub u: f64,
    /// The second variable (ignored by one-variable fits).
    pub w: f64,
    /// The value to fit.
    pub value: f64,
    /// The weight (for example a facet's area).
    pub weight: f64,
}

/// The fit of one degree.
#[derive(Debug, Clone, PartialEq)]
pub struct DegreeFit {
    /// The degree.
    pub degree: usize,
    /// The coefficients in the basis order ([`exponents2`] for two variables,
    /// powers for one), in the samples' units.
    pub coefficients: Vec<f64>,
    /// The weighted coefficient of determination.
    pub r2: f64,
    /// R² adjusted for the number of coefficients.
    pub adj_r2: f64,
    /// The weighted root-mean-square residual, in the value's units.
    pub rms: f64,
    /// The largest absolute residual.
    pub max_abs: f64,
    /// The residual variance per degree of freedom, `SS_res / (n - p)`.
    pub sigma2: f64,
}

/// The fits of degrees 1-5 (those the samples can determine) and the chosen one.
#[derive(Debug, Clone, PartialEq)]
pub struct FitTable {
    /// The fits, lowest degree first.
    pub fits: Vec<DegreeFit>,
    /// The index into `fits` of the chosen degree.
    pub chosen: usize,
    /// The number of samples.
    pub samples: usize,
}

impl FitTable {
    /// The chosen fit.
    pub fn best(&self) -> &DegreeFit {
        &self.fits[self.chosen]
    }

    /// The fit of `degree`, if it was made.
    pub fn degree(&self, degree: usize) -> Option<&DegreeFit> {
        self.fits.iter().find(|f| f.degree == degree)
    }
}

/// The residual variance below which two fits count as equally exact: f32 mesh
/// coordinates near 0.05 m carry about 4e-9 m of rounding, so (1e-8)² in the
/// value's units (m or rad) is noise.
const SIGMA2_FLOOR: f64 = 1e-16;

/// The rule for the degree: the lowest degree whose residual variance per degree of
/// freedom (equivalently, whose `1 - adjusted R²`) is within 10 % of the best
/// degree's, plus a noise floor. Higher degrees always lower the raw residual, so
/// R² alone would always pick 5 and overfit; the adjusted figure charges each
/// extra coefficient, and the 10 % margin prefers the simpler surface when the
/// gain is small.
pub fn choose(fits: &[DegreeFit]) -> usize {
    let best = fits.iter().map(|f| f.sigma2).fold(f64::INFINITY, f64::min);
    fits.iter()
        .position(|f| f.sigma2 <= 1.1 * best + SIGMA2_FLOOR)
        .unwrap_or(0)
}

/// Fits two-variable polynomials of the given degrees.
pub fn fit2(samples: &[Sample], degrees: std::ops::RangeInclusive<usize>) -> Option<FitTable> {
    table(
        samples,
        degrees,
        terms2,
        |d, u, w, out| {
            out.extend(exponents2(d).map(|(i, j)| u.powi(i as i32) * w.powi(j as i32)));
        },
        |d| exponents2(d).collect(),
    )
}

/// Fits one-variable polynomials (in `u`) of the given degrees.
pub fn fit1(samples: &[Sample], degrees: std::ops::RangeInclusive<usize>) -> Option<FitTable> {
    table(
        samples,
        degrees,
        |d| d + 1,
        |d, u, _w, out| out.extend((0..=d).map(|k| u.powi(k as i32))),
        |d| (0..=d).map(|k| (k, 0)).collect(),
    )
}

fn table(
    samples: &[Sample],
    degrees: std::ops::RangeInclusive<usize>,
    terms: impl Fn(usize) -> usize,
    basis: impl Fn(usize, f64, f64, &mut Vec<f64>),
    powers: impl Fn(usize) -> Vec<(usize, usize)>,
) -> Option<FitTable> {
    // Scaling the variables to about unit size keeps the Vandermonde matrix well
    // conditioned: u⁵ of a 10 mm offset is 1e-10 m⁵ otherwise. Each variable has its
    // own scale, since a polar surface's angle (rad) is a hundred times its w (m).
    let largest = |v: fn(&Sample) -> f64| {
        let s = samples.iter().map(|s| v(s).abs()).fold(0.0, f64::max);
        if s > 0.0 { s } else { 1.0 }
    };
    let scale = (largest(|s| s.u), largest(|s| s.w));
    let mut fits = Vec::new();
    for d in degrees {
        let p = terms(d);
        if samples.len() <= p {
            break;
        }
        if let Some(f) = fit_one(samples, d, p, scale, &basis, &powers(d)) {
            fits.push(f);
        }
    }
    if fits.is_empty() {
        return None;
    }
    let chosen = choose(&fits);
    Some(FitTable {
        fits,
        chosen,
        samples: samples.len(),
    })
}

fn fit_one(
    samples: &[Sample],
    degree: usize,
    p: usize,
    scale: (f64, f64),
    basis: &impl Fn(usize, f64, f64, &mut Vec<f64>),
    powers: &[(usize, usize)],
) -> Option<DegreeFit> {
    let n = samples.len();
    // Column-major design matrix, rows weighted by sqrt(weight).
    let mut a = vec![0.0; n * p];
    let mut b = vec![0.0; n];
    let mut row = Vec::with_capacity(p);
    for (r, s) in samples.iter().enumerate() {
        row.clear();
        basis(degree, s.u / scale.0, s.w / scale.1, &mut row);
        let sw = s.weight.max(0.0).sqrt();
        for (c, v) in row.iter().enumerate() {
            a[c * n + r] = sw * v;
        }
        b[r] = sw * s.value;
    }
    let x = householder_solve(&mut a, &mut b, n, p)?;
    let coefficients: Vec<f64> = x
        .iter()
        .zip(powers)
        .map(|(c, &(i, j))| c / (scale.0.powi(i as i32) * scale.1.powi(j as i32)))
        .collect();
    let wsum: f64 = samples.iter().map(|s| s.weight).sum();
    let mean = samples.iter().map(|s| s.weight * s.value).sum::<f64>() / wsum;
    let mut ss_res = 0.0;
    let mut ss_tot = 0.0;
    let mut max_abs: f64 = 0.0;
    for s in samples {
        row.clear();
        basis(degree, s.u / scale.0, s.w / scale.1, &mut row);
        let fitted: f64 = row.iter().zip(x.iter()).map(|(v, c)| v * c).sum();
        let res = s.value - fitted;
        ss_res += s.weight * res * res;
        ss_tot += s.weight * (s.value - mean).powi(2);
        max_abs = max_abs.max(res.abs());
    }
    // The weights are areas, not counts, so the degrees of freedom use the
    // sample count and the sums are normalised by the total weight.
    let r2 = if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 1.0 };
    let adj_r2 = 1.0 - (1.0 - r2) * (n as f64 - 1.0) / (n - p) as f64;
    let sigma2 = ss_res / wsum * n as f64 / (n - p) as f64;
    Some(DegreeFit {
        degree,
        coefficients,
        r2,
        adj_r2,
        rms: (ss_res / wsum).sqrt(),
        max_abs,
        sigma2,
    })
}

/// Least squares `min |A x - b|` by Householder QR, in place on a column-major
/// `n × p` matrix. Plain loops over contiguous columns, rather than a general
/// matrix library, keep the fits quick in unoptimised test builds too. `None`
/// when `A` is rank deficient (a pivot below 1e-12 of the largest).
fn householder_solve(a: &mut [f64], b: &mut [f64], n: usize, p: usize) -> Option<Vec<f64>> {
    let mut diag = vec![0.0; p];
    for k in 0..p {
        let (before, rest) = a.split_at_mut((k + 1) * n);
        let col = &mut before[k * n..];
        let norm = col[k..].iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            return None;
        }
        let alpha = if col[k] > 0.0 { -norm } else { norm };
        col[k] -= alpha;
        let vv: f64 = col[k..].iter().map(|v| v * v).sum();
        diag[k] = alpha;
        if vv == 0.0 {
            continue;
        }
        let v = &col[k..];
        for j in 0..p - k - 1 {
            let other = &mut rest[j * n + k..(j + 1) * n];
            let f = 2.0 * v.iter().zip(other.iter()).map(|(x, y)| x * y).sum::<f64>() / vv;
            other.iter_mut().zip(v).for_each(|(y, x)| *y -= f * x);
        }
        let f = 2.0 * v.iter().zip(&b[k..]).map(|(x, y)| x * y).sum::<f64>() / vv;
        b[k..].iter_mut().zip(v).for_each(|(y, x)| *y -= f * x);
    }
    let largest = diag.iter().map(|d| d.abs()).fold(0.0, f64::max);
    if diag.iter().any(|d| d.abs() <= 1e-12 * largest) {
        return None;
    }
    let mut x = vec![0.0; p];
    for k in (0..p).rev() {
        let s: f64 = (k + 1..p).map(|j| a[j * n + k] * x[j]).sum();
        x[k] = (b[k] - s) / diag[k];
    }
    Some(x)
}
