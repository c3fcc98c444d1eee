//! The part of a mesh a surface is fitted to, and its facets in the
//! surface's local coordinates.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::Mesh;
use crate::geometry::{SurfaceFrame, polar_coordinates};

/// The part of a mesh (already in the body frame) a surface is fitted to.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The surface's axes and reference point.
    pub frame: SurfaceFrame,
    /// Whether the coordinates are polar about the axis through the reference point
    /// along `e_w`: `u` is then the angle `φ` (rad) and the height is the radius.
    pub polar: bool,
    /// `[u_min, u_max]`, local (m; rad for a polar region).
    pub u: [f64; 2],
    /// `[w_min, w_max]`, local (m).
    pub w: [f64; 2],
    /// Optional `[h_min, h_max]` along `e_n` (the radius for a polar region), local (m),
    /// to drop far-away facets.
    pub h: Option<[f64; 2]>,
    /// Keep only facets whose unit normal has at least this `e_n` component (`e_r`
    /// for a polar region): the articular side, not the underside or the walls.
    pub min_normal: Option<f64>,
}

/// A facet of the region, in local coordinates: `(u, w, h)`, or `(φ, w, r)` for a
/// polar region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFacet {
    /// The centroid.
    pub centroid: Vector3<f64>,
    /// The unit normal's components along `(e_u, e_w, e_n)`, or along `(e_φ, e_w, e_r)`
    /// at the centroid for a polar region.
    pub normal: Vector3<f64>,
    /// The area (m²).
    pub area: f64,
    /// The vertices.
    pub vertices: [Vector3<f64>; 3],
}

impl Region {
    /// The facets inside the region (by centroid) that pass the normal filter.
    pub fn select(&self, mesh: &Mesh) -> Vec<LocalFacet> {
        mesh.triangles
            .iter()
            .filter_map(|t| {
                let (n, area) = Mesh::normal_area(t);
                if area == 0.0 {
                    return None;
                }
                let (c, v, normal) = self.local(t, &n);
                let inside = (self.u[0]..=self.u[1]).contains(&c.x)
                    && (self.w[0]..=self.w[1]).contains(&c.y)
                    && self.h.is_none_or(|h| (h[0]..=h[1]).contains(&c.z));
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

    /// A triangle's centroid, vertices and unit normal `n` in the region's coordinates.
    fn local(&self, t: &[Vector3<f64>; 3], n: &Vector3<f64>) -> (Vector3<f64>, [Vector3<f64>; 3], Vector3<f64>) {
        let f = &self.frame;
        let n = Vector3::new(n.dot(&f.u.vector()), n.dot(&f.w.vector()), n.dot(&f.n.vector()));
        let v = t.map(|p| f.to_local(&p));
        if !self.polar {
            return ((v[0] + v[1] + v[2]) / 3.0, v, n);
        }
        // The centroid's angle is that of the Cartesian centroid, and each vertex's is
        // taken within half a turn of it, so a facet across φ = ±180° stays small.
        let c = polar_coordinates(f, &((t[0] + t[1] + t[2]) / 3.0));
        let v = t.map(|p| {
            let mut q = polar_coordinates(f, &p);
            q.x = c.x + (q.x - c.x + PI).rem_euclid(2.0 * PI) - PI;
            q
        });
        let (sin, cos) = c.x.sin_cos();
        let normal = Vector3::new(-sin * n.x + cos * n.z, n.y, cos * n.x + sin * n.z);
        (c, v, normal)
    }
}
