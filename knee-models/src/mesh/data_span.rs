//! Where a polar fit's data lies: the span of angles, as two lines across
//! the surface, past which the fitted radius is extrapolation (see
//! [`crate::geometry::PolarSurface`]). A facet's articular edge slants across it
//! (the trochlea's medial facet ends 35° lower at 18 mm from the groove than
//! beside it), so a straight edge at the fit box's angle leaves part of the
//! box without data.
//!
//! Per band of `w` ([`SPAN_BAND`] wide) holding at least
//! [`MIN_BAND_FACETS`] facets, the upper edge is the angle that all but
//! [`SPAN_STRAYS`] of the band's facet centroids lie below, the lower edge
//! its mirror; each is then fitted across the bands by a least-squares line
//! `φ = φ₀ + b w`. The few facets allowed past the edge keep a stray facet
//! at the mesh's cut from setting it.

use crate::geometry::SpanDef;

use super::region::LocalFacet;

/// The width of a band across the surface, m.
pub const SPAN_BAND: f64 = 0.002;

/// The fewest facets a band needs to say where its data ends.
pub const MIN_BAND_FACETS: usize = 20;

/// How many of a band's facets may lie past its edge.
pub const SPAN_STRAYS: usize = 4;

/// The span of `facets` (centroids in `(φ, w, r)`) over `w` from `w_range`,
/// or `None` when fewer than two bands hold enough facets for a line.
pub fn data_span(facets: &[LocalFacet], w_range: [f64; 2]) -> Option<SpanDef> {
    let bands = ((w_range[1] - w_range[0]) / SPAN_BAND).ceil().max(1.0) as usize;
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    for b in 0..bands {
        let lo = w_range[0] + b as f64 * SPAN_BAND;
        let mut angles: Vec<f64> = facets
            .iter()
            .filter(|f| (lo..lo + SPAN_BAND).contains(&f.centroid.y))
            .map(|f| f.centroid.x)
            .collect();
        if angles.len() < MIN_BAND_FACETS {
            continue;
        }
        angles.sort_by(f64::total_cmp);
        let centre = lo + 0.5 * SPAN_BAND;
        lower.push((centre, angles[SPAN_STRAYS]));
        upper.push((centre, angles[angles.len() - 1 - SPAN_STRAYS]));
    }
    Some(SpanDef {
        lower: line(&lower)?,
        upper: line(&upper)?,
    })
}

/// The least-squares line `y = a + b x` through `points` as `[a, b]`, or
/// `None` for fewer than two distinct `x`.
fn line(points: &[(f64, f64)]) -> Option<[f64; 2]> {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(sx, sy), (x, y)| (sx + x / n, sy + y / n));
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (points.len() >= 2 && sxx > 0.0).then(|| {
        let b = sxy / sxx;
        [my - b * mx, b]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn facet(phi: f64, w: f64) -> LocalFacet {
        let c = Vector3::new(phi, w, 0.02);
        LocalFacet {
            centroid: c,
            normal: Vector3::z(),
            area: 1e-6,
            vertices: [c; 3],
        }
    }

    #[test]
    fn a_slanted_edge_is_found_and_strays_past_it_are_ignored() {
        // Data from -1 rad up to 0.1 + 20 w (rad, w in m), 50 facets a band,
        // plus four strays far past the edge in every band.
        let mut facets = Vec::new();
        for b in 0..10 {
            let w = -0.01 + 0.002 * b as f64 + 0.001;
            let top = 0.1 + 20.0 * w;
            for k in 0..50 {
                facets.push(facet(-1.0 + (top + 1.0) * k as f64 / 49.0, w));
            }
            for _ in 0..SPAN_STRAYS {
                facets.push(facet(top + 0.5, w));
            }
        }
        let span = data_span(&facets, [-0.01, 0.01]).expect("a span");
        assert!(
            (span.upper[0] - 0.1).abs() < 1e-9 && (span.upper[1] - 20.0).abs() < 1e-6,
            "{span:?}"
        );
        // The lowest four facets of each band lie below the lower edge.
        let second = (0.1 + 1.0) * 4.0 / 49.0;
        assert!((span.lower[1] - 20.0 * 4.0 / 49.0).abs() < 1e-6, "{span:?}");
        assert!((span.lower[0] - (-1.0 + second)).abs() < 1e-9, "{span:?}");
    }

    #[test]
    fn too_few_bands_give_no_span() {
        let facets: Vec<LocalFacet> = (0..100).map(|k| facet(k as f64 * 0.01, 0.0005)).collect();
        assert!(data_span(&facets, [0.0, 0.002]).is_none());
        assert!(data_span(&facets[..10], [0.0, 0.01]).is_none());
    }
}
