//! Fitting a surface's normal angles and height field to a region of a mesh.

use std::collections::HashSet;
use std::fmt::Write;

use nalgebra::Vector3;

use super::lsq::{FitTable, Sample, fit2};
use super::{Mesh, Placement};
use crate::geometry::{PolyDef, RawSurface, SourceDef, SurfaceFrame, angles_of};

/// The part of a mesh (already in the body frame) a surface is fitted to.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The surface's axes and reference point.
    pub frame: SurfaceFrame,
    /// `[u_min, u_max]`, local (m).
    pub u: [f64; 2],
    /// `[w_min, w_max]`, local (m).
    pub w: [f64; 2],
    /// Optional `[h_min, h_max]` along `e_n`, local (m), to drop far-away facets.
    pub h: Option<[f64; 2]>,
    /// Keep only facets whose unit normal has at least this `e_n` component
    /// (the articular side, not the underside or the walls).
    pub min_normal: Option<f64>,
}

/// A facet of the region, in local coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFacet {
    /// The centroid `(u, w, h)`.
    pub centroid: Vector3<f64>,
    /// The unit normal, local components.
    pub normal: Vector3<f64>,
    /// The area (m²).
    pub area: f64,
    /// The vertices `(u, w, h)`.
    pub vertices: [Vector3<f64>; 3],
}

impl Region {
    /// The facets inside the region (by centroid) that pass the normal filter.
    pub fn select(&self, mesh: &Mesh) -> Vec<LocalFacet> {
        let f = &self.frame;
        mesh.triangles
            .iter()
            .filter_map(|t| {
                let (n, area) = Mesh::normal_area(t);
                if area == 0.0 {
                    return None;
                }
                let v = [f.to_local(&t[0]), f.to_local(&t[1]), f.to_local(&t[2])];
                let c = (v[0] + v[1] + v[2]) / 3.0;
                let inside = (self.u[0]..=self.u[1]).contains(&c.x)
                    && (self.w[0]..=self.w[1]).contains(&c.y)
                    && self.h.is_none_or(|h| (h[0]..=h[1]).contains(&c.z));
                let normal = Vector3::new(n.dot(&f.u.vector()), n.dot(&f.w.vector()), n.dot(&f.n.vector()));
                let facing = self.min_normal.is_none_or(|m| normal.z >= m);
                (inside && facing).then_some(LocalFacet {
                    centroid: c,
                    normal,
                    area,
                    vertices: v,
                })
            })
            .collect()
    }
}

/// The fits of one surface.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFit {
    /// The region fitted.
    pub region: Region,
    /// The facets used.
    pub facets: usize,
    /// `α(u, w)` (rad), area-weighted over facet centroids.
    pub alpha: FitTable,
    /// `β(u, w)` (rad).
    pub beta: FitTable,
    /// `h(u, w)` (m), over the facets' distinct vertices.
    pub height: FitTable,
}

/// Why a fit could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FitError {
    /// Too few facets in the region.
    #[error("the region holds {found} facets facing along the normal axis; a degree-1 fit needs at least {needed}")]
    TooFew {
        /// How many were found.
        found: usize,
        /// How many are needed.
        needed: usize,
    },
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
    let alpha = fit2(&angle_samples(|a| a.0), 1..=5).ok_or_else(too_few)?;
    let beta = fit2(&angle_samples(|a| a.1), 1..=5).ok_or_else(too_few)?;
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
    })
}

impl SurfaceFit {
    /// The surface as a geometry-file entry with all three chosen polynomials;
    /// `representation` says which the model uses (`"height"` or `"angles"`).
    pub fn to_raw(&self, body: &str, representation: &str, mesh: Option<&str>, placement: &Placement) -> RawSurface {
        let def = |t: &FitTable| PolyDef {
            degree: t.best().degree,
            coefficients: t.best().coefficients.clone(),
        };
        let f = &self.region.frame;
        RawSurface {
            body: body.into(),
            reference: f.reference.into(),
            u: f.u.name().into(),
            w: f.w.name().into(),
            normal: f.n.name().into(),
            representation: representation.into(),
            height: Some(def(&self.height)),
            alpha: Some(def(&self.alpha)),
            beta: Some(def(&self.beta)),
            grid: None,
            source: Some(SourceDef {
                mesh: mesh.map(str::to_string),
                rotation_deg: placement.rotation_deg,
                translation: placement.translation,
                region: Some([self.region.u[0], self.region.u[1], self.region.w[0], self.region.w[1]]),
                min_normal: self.region.min_normal,
            }),
        }
    }

    /// A per-degree table of R², adjusted R² and rms for the three fits, one line
    /// per degree, each line starting with `prefix` (`"# "` for a TOML comment).
    pub fn report(&self, name: &str, prefix: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{prefix}surface `{name}`: {} facets", self.facets);
        for (label, table, unit, k) in [
            ("alpha", &self.alpha, "deg", 180.0 / std::f64::consts::PI),
            ("beta", &self.beta, "deg", 180.0 / std::f64::consts::PI),
            ("height", &self.height, "mm", 1e3),
        ] {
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
        if let Some(h) =
            crate::geometry::poly::Poly2::new(self.height.best().degree, self.height.best().coefficients.clone())
        {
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
        let _ = writeln!(
            s,
            "{prefix}rule: the lowest degree whose residual variance per degree of freedom (1 - adjusted R²) is within 10% of the best degree's"
        );
        s
    }
}
