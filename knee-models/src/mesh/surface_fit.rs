//! Fitting a surface's normal angles and height field to a region of a mesh,
//! or a polar surface's radius about an axis (see [`crate::geometry::PolarSurface`]).

use std::collections::HashSet;
use std::f64::consts::PI;
use std::fmt::Write;

use super::data_span::data_span;
use super::lsq::{FitTable, Sample, fit2};
use super::region::Region;
use super::{Mesh, Placement};
use crate::geometry::poly::Poly2;
use crate::geometry::{GridDef, PolyDef, RawSurface, SourceDef, SpanDef, angles_of};

/// The fits of one surface.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFit {
    /// The region fitted.
    pub region: Region,
    /// The facets used.
    pub facets: usize,
    /// `α(u, w)` (rad), area-weighted over facet centroids; `None` for a polar region,
    /// whose surface has no normal-angle form.
    pub alpha: Option<FitTable>,
    /// `β(u, w)` (rad); `None` for a polar region.
    pub beta: Option<FitTable>,
    /// `h(u, w)` (m), or the radius `R(φ, w)` for a polar region, over the facets'
    /// distinct vertices.
    pub height: FitTable,
    /// Added to the fitted height (radius) when the surface is written, for a layer
    /// the mesh does not hold, such as the cartilage over a bone mesh; 0 as fitted.
    /// The figures in [`SurfaceFit::report`] are the mesh's.
    pub offset: f64,
    /// A polar fit's span, where its facets lie (see [`super::data_span`]);
    /// `None` for a height field, or where the facets are too few to say.
    pub span: Option<SpanDef>,
}

/// Why a fit could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FitError {
    /// Too few facets in the region.
    #[error("the region holds {found} facets facing along its normal filter; a degree-1 fit needs at least {needed}")]
    TooFew {
        /// How many were found.
        found: usize,
        /// How many are needed.
        needed: usize,
    },
    /// A grid step that gives fewer than two nodes a side, or too many nodes.
    #[error("grid step {step} m gives {nodes} nodes: it needs at least 2 along u and w and at most 250000")]
    Grid {
        /// The step.
        step: f64,
        /// The node count.
        nodes: usize,
    },
    /// A grid node with no facet above or below it.
    #[error(
        "no facet of the region covers the grid node at local (u, w) = ({:.3}, {:.3}) mm; shrink the region or filter less",
        u * 1e3,
        w * 1e3
    )]
    GridHole {
        /// The node's u.
        u: f64,
        /// The node's w.
        w: f64,
    },
}

/// The most grid nodes [`sample_grid`] makes (a 1 mm grid over 50 × 50 cm).
pub const MAX_GRID_NODES: usize = 250_000;

/// Samples the region's facets on a grid of spacing `step` (m) over its `u` and `w`
/// bounds, for a bicubic height field that passes through the mesh itself: each
/// node's height is interpolated in the facet above it along `e_n` (the highest
/// where facets overlap). A node no facet covers is an error naming it, since a
/// spline through a made-up height would be worse than none.
pub fn sample_grid(mesh: &Mesh, region: &Region, step: f64) -> Result<GridDef, FitError> {
    // Facets straddling the box edge cover its edge nodes, so select them all and
    // let the node loop do the bounding.
    let unbounded = Region {
        u: [f64::NEG_INFINITY, f64::INFINITY],
        w: [f64::NEG_INFINITY, f64::INFINITY],
        ..region.clone()
    };
    let facets = unbounded.select(mesh);
    // Checked before counting: a zero, negative or NaN step would overflow the count.
    let spans = (region.u[1] - region.u[0]) / step * ((region.w[1] - region.w[0]) / step);
    if step.is_nan() || step <= 0.0 || spans.is_nan() || spans > MAX_GRID_NODES as f64 {
        return Err(FitError::Grid {
            step,
            nodes: if spans.is_finite() { spans as usize } else { usize::MAX },
        });
    }
    let count = |r: [f64; 2]| ((r[1] - r[0]) / step + 1e-9).floor() as usize + 1;
    let (nu, nw) = (count(region.u), count(region.w));
    if nu < 2 || nw < 2 || nu * nw > MAX_GRID_NODES {
        return Err(FitError::Grid { step, nodes: nu * nw });
    }
    let us: Vec<f64> = (0..nu).map(|i| region.u[0] + step * i as f64).collect();
    let ws: Vec<f64> = (0..nw).map(|j| region.w[0] + step * j as f64).collect();
    let mut heights = vec![vec![f64::NEG_INFINITY; nu]; nw];
    for f in &facets {
        let [a, b, c] = f.vertices;
        let lo = a.inf(&b).inf(&c);
        let hi = a.sup(&b).sup(&c);
        let det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if det.abs() < 1e-300 {
            continue;
        }
        let i0 = ((lo.x - region.u[0]) / step).ceil().max(0.0) as usize;
        let j0 = ((lo.y - region.w[0]) / step).ceil().max(0.0) as usize;
        for (j, &w) in ws.iter().enumerate().skip(j0).take_while(|(_, w)| **w <= hi.y) {
            for (i, &u) in us.iter().enumerate().skip(i0).take_while(|(_, u)| **u <= hi.x) {
                let l1 = ((u - a.x) * (c.y - a.y) - (c.x - a.x) * (w - a.y)) / det;
                let l2 = ((b.x - a.x) * (w - a.y) - (u - a.x) * (b.y - a.y)) / det;
                let l0 = 1.0 - l1 - l2;
                // A node on a shared edge belongs to both facets; the small slack keeps it.
                if l0 >= -1e-9 && l1 >= -1e-9 && l2 >= -1e-9 {
                    let h = l0 * a.z + l1 * b.z + l2 * c.z;
                    heights[j][i] = heights[j][i].max(h);
                }
            }
        }
    }
    for (j, row) in heights.iter().enumerate() {
        if let Some(i) = row.iter().position(|h| !h.is_finite()) {
            return Err(FitError::GridHole { u: us[i], w: ws[j] });
        }
    }
    Ok(GridDef { u: us, w: ws, heights })
}

/// Fits the angles and the height for degrees 1-5.
pub fn fit_surface(mesh: &Mesh, region: &Region) -> Result<SurfaceFit, FitError> {
    let facets = region.select(mesh);
    let too_few = || FitError::TooFew {
        found: facets.len(),
        needed: 4,
    };
    let angle_samples = |pick: fn((f64, f64)) -> f64| -> Vec<Sample> {
        facets
            .iter()
            .map(|f| Sample {
                u: f.centroid.x,
                w: f.centroid.y,
                value: pick(angles_of(&f.normal)),
                weight: f.area,
            })
            .collect()
    };
    let (alpha, beta) = if region.polar {
        (None, None)
    } else {
        (
            Some(fit2(&angle_samples(|a| a.0), 1..=5).ok_or_else(too_few)?),
            Some(fit2(&angle_samples(|a| a.1), 1..=5).ok_or_else(too_few)?),
        )
    };
    let mut seen = HashSet::new();
    let heights: Vec<Sample> = facets
        .iter()
        .flat_map(|f| f.vertices)
        .filter(|v| seen.insert([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]))
        .map(|v| Sample {
            u: v.x,
            w: v.y,
            value: v.z,
            weight: 1.0,
        })
        .collect();
    let height = fit2(&heights, 1..=5).ok_or_else(too_few)?;
    Ok(SurfaceFit {
        region: region.clone(),
        facets: facets.len(),
        alpha,
        beta,
        height,
        offset: 0.0,
        span: region.polar.then(|| data_span(&facets, region.w)).flatten(),
    })
}

impl SurfaceFit {
    /// The surface as a geometry-file entry with the chosen polynomials, the height
    /// (radius) raised by the offset; `representation` says which the model uses
    /// (`"height"`, `"angles"` or `"grid"`; `"polar"` for a polar region).
    pub fn to_raw(&self, body: &str, representation: &str, mesh: Option<&str>, placement: &Placement) -> RawSurface {
        let def = |t: &FitTable| PolyDef {
            degree: t.best().degree,
            coefficients: t.best().coefficients.clone(),
        };
        let mut height = def(&self.height);
        height.coefficients[0] += self.offset;
        let f = &self.region.frame;
        RawSurface {
            body: body.into(),
            reference: f.reference.into(),
            u: f.u.name().into(),
            w: f.w.name().into(),
            normal: f.n.name().into(),
            representation: representation.into(),
            height: Some(height),
            alpha: self.alpha.as_ref().map(def),
            beta: self.beta.as_ref().map(def),
            grid: None,
            source: Some(SourceDef {
                mesh: mesh.map(str::to_string),
                rotation_deg: placement.rotation_deg,
                translation: placement.translation,
                region: Some([self.region.u[0], self.region.u[1], self.region.w[0], self.region.w[1]]),
                min_normal: self.region.min_normal,
                h_range: self.region.h,
                offset: (self.offset != 0.0).then_some(self.offset),
            }),
            span: self.span,
        }
    }

    /// A per-degree table of R², adjusted R² and rms for each fit, one line per
    /// degree, each line starting with `prefix` (`"# "` for a TOML comment), and a
    /// check of the chosen height (radius) away from the samples.
    pub fn report(&self, name: &str, prefix: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{prefix}surface `{name}`: {} facets", self.facets);
        let label = if self.region.polar { "radius" } else { "height" };
        let deg = 180.0 / PI;
        for (label, table, unit, k) in [
            ("alpha", self.alpha.as_ref(), "deg", deg),
            ("beta", self.beta.as_ref(), "deg", deg),
            (label, Some(&self.height), "mm", 1e3),
        ] {
            let Some(table) = table else { continue };
            let _ = writeln!(
                s,
                "{prefix}  {label} ({} samples): degree  R²        adj R²    rms ({unit})  max ({unit})",
                table.samples
            );
            for (i, f) in table.fits.iter().enumerate() {
                let mark = if i == table.chosen { "  <- chosen" } else { "" };
                let _ = writeln!(
                    s,
                    "{prefix}    {:>6}  {:<9.6} {:<9.6} {:<9.4} {:<9.4}{mark}",
                    f.degree,
                    f.r2,
                    f.adj_r2,
                    f.rms * k,
                    f.max_abs * k
                );
            }
        }
        if let Some(h) = Poly2::new(self.height.best().degree, self.height.best().coefficients.clone()) {
            if self.region.polar {
                // A polynomial in φ can swing between the samples' rows; its range over
                // the whole box shows whether it does.
                let [p0, p1] = self.region.u;
                let [w0, w1] = self.region.w;
                let (lo, hi) = (0..=100)
                    .flat_map(|i| (0..=20).map(move |j| (i, j)))
                    .map(|(i, j)| {
                        h.eval(
                            p0 + (p1 - p0) * i as f64 / 100.0,
                            w0 + (w1 - w0) * j as f64 / 20.0,
                            0,
                            0,
                        )
                    })
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(r), b.max(r)));
                let _ = writeln!(
                    s,
                    "{prefix}  radius over the region's box (101 × 21 points): {:.2} to {:.2} mm",
                    lo * 1e3,
                    hi * 1e3
                );
            } else {
                // Radii of the normal sections along u and w at the reference point,
                // positive for a dish (concave towards +e_n).
                let radius = |d1: f64, d2: f64| (1.0 + d1 * d1).powf(1.5) / d2 * 1e3;
                let _ = writeln!(
                    s,
                    "{prefix}  height curvature radius at the reference point: along u {:.1} mm, along w {:.1} mm",
                    radius(h.eval(0.0, 0.0, 1, 0), h.eval(0.0, 0.0, 2, 0)),
                    radius(h.eval(0.0, 0.0, 0, 1), h.eval(0.0, 0.0, 0, 2))
                );
            }
        }
        if let Some(span) = &self.span {
            let line = |e: [f64; 2]| format!("{:.1}° {:+.2}°/mm", e[0] * deg, e[1] * deg / 1e3);
            let _ = writeln!(
                s,
                "{prefix}  the data's span, where the radius holds: lower edge {}, upper edge {} (angle at w = 0, change per mm of w)",
                line(span.lower),
                line(span.upper)
            );
        }
        if self.offset != 0.0 {
            let _ = writeln!(
                s,
                "{prefix}  written {:+.2} mm {}: the figures above are the mesh's",
                self.offset * 1e3,
                if self.region.polar { "in radius" } else { "in height" }
            );
        }
        let _ = writeln!(
            s,
            "{prefix}rule: the lowest degree whose residual variance per degree of freedom (1 - adjusted R²) is within 10% of the best degree's"
        );
        s
    }
}
