//! The implied surface against its mesh, as SVG: the sagittal profile (mesh
//! points and the fitted surface along `u` at one `w`) and a residual map over
//! the region. A polar surface is drawn in its own coordinates: the radius
//! against the angle `φ` (degrees), and the radius residual over `(φ, w)`.

use std::path::Path as FsPath;
use std::sync::OnceLock;

use nalgebra::Vector3;
use plotters::prelude::*;

use super::Mesh;
use super::region::Region;
use crate::geometry::Surface;
use crate::report::draw_error::describe;

/// What to plot.
#[derive(Debug, Clone, PartialEq)]
pub struct ShowOptions {
    /// The region (axes, bounds, normal filter) whose facets are shown.
    pub region: Region,
    /// The sagittal slice: local `w` (m).
    pub slice_w: f64,
    /// Mesh vertices within this distance of the slice are drawn (m).
    pub half_width: f64,
    /// The title.
    pub title: String,
    /// What the surface adds to the mesh's height (radius), m (the `source`'s offset):
    /// the mesh is raised by it before it is compared and drawn.
    pub offset: f64,
}

/// The numbers behind the plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShowSummary {
    /// Facets in the residual map.
    pub facets: usize,
    /// Mesh points in the sagittal slice.
    pub slice_points: usize,
    /// The rms of the residuals: height (m) for a surface with a height, otherwise the
    /// angle between mesh and fitted normals (rad).
    pub rms: f64,
    /// The largest absolute residual, same units.
    pub max_abs: f64,
    /// Whether the residuals are heights (`true`) or normal angles (`false`).
    pub height_residuals: bool,
}

/// Why a plot failed.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// No facets of the mesh are in the region.
    #[error("no mesh facets in the region (check the placement, region and normal filter)")]
    Empty,
    /// A region of no width.
    #[error("the region u {u:?}, w {w:?} (m) has no area")]
    BadRegion {
        /// The u bounds.
        u: [f64; 2],
        /// The w bounds.
        w: [f64; 2],
    },
    /// The drawing backend failed (for example the output cannot be written).
    #[error("{file}: {message}")]
    Draw {
        /// The output.
        file: String,
        /// What the backend said.
        message: String,
    },
}

/// Registers a sans-serif font for labels once; without one the plot is drawn
/// without text rather than failing (plotters needs a font to lay out labels).
fn fonts() -> bool {
    static FONT: OnceLock<bool> = OnceLock::new();
    *FONT.get_or_init(|| {
        let candidates = [
            std::env::var("KNEE_FONT").unwrap_or_default(),
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into(),
            "/usr/share/fonts/TTF/DejaVuSans.ttf".into(),
            "/usr/share/fonts/dejavu/DejaVuSans.ttf".into(),
            "/System/Library/Fonts/Supplemental/Arial.ttf".into(),
            "C:\\Windows\\Fonts\\arial.ttf".into(),
        ];
        candidates
            .iter()
            .filter(|p| !p.is_empty())
            .any(|p| match std::fs::read(p) {
                Ok(bytes) => {
                    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
                }
                Err(_) => false,
            })
    })
}

fn local_normal(surface: &dyn Surface, u: f64, w: f64) -> Vector3<f64> {
    let f = surface.frame();
    let n = Vector3::from(surface.normal(&[], u, w));
    Vector3::new(n.dot(&f.u.vector()), n.dot(&f.w.vector()), n.dot(&f.n.vector()))
}

/// The surface's local height along the slice at `us`: the height itself when the
/// representation has one, otherwise the integral of the slope `-n_u/n_n` the
/// normal implies (the seed's "discrete integration" of the angles), anchored at
/// `(u0, h0)`.
pub fn profile(surface: &dyn Surface, w: f64, us: &[f64], anchor: (f64, f64)) -> Vec<f64> {
    if surface.has_height() {
        return us.iter().map(|&u| surface.height(&[], u, w)).collect();
    }
    let slope = |u: f64| {
        let n = local_normal(surface, u, w);
        -n.x / n.z
    };
    // Simpson's rule from the anchor to each u, in steps of at most 0.05 mm.
    us.iter()
        .map(|&u| {
            let steps = (((u - anchor.0).abs() / 5e-5).ceil() as usize).max(1) * 2;
            let h = (u - anchor.0) / steps as f64;
            let mut s = slope(anchor.0) + slope(u);
            for k in 1..steps {
                s += slope(anchor.0 + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
            }
            anchor.1 + s * h / 3.0
        })
        .collect()
}

/// Residuals of the region's facets against the surface: `(u, w, residual)`, the
/// residual being the height (radius) difference at the centroid (m), the mesh raised
/// by `offset`, or the normal angle (rad).
pub fn residuals(surface: &dyn Surface, mesh: &Mesh, region: &Region, offset: f64) -> Vec<(f64, f64, f64)> {
    region
        .select(mesh)
        .iter()
        .map(|facet| {
            let (u, w) = (facet.centroid.x, facet.centroid.y);
            let r = if surface.has_height() {
                facet.centroid.z + offset - surface.height(&[], u, w)
            } else {
                local_normal(surface, u, w).dot(&facet.normal).clamp(-1.0, 1.0).acos()
            };
            (u, w, r)
        })
        .collect()
}

/// Blue (negative) through white to red (positive), `t` in [-1, 1].
fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let c = |x: f64| (255.0 * (1.0 - x)) as u8;
    if t < 0.0 {
        RGBColor(c(-t), c(-t), 255)
    } else {
        RGBColor(255, c(t), c(t))
    }
}

/// Draws the profile and the residual map side by side into `out`: SVG, or PNG
/// when the name ends in `.png`.
pub fn show_svg(
    surface: &dyn Surface,
    mesh: &Mesh,
    opts: &ShowOptions,
    out: &FsPath,
) -> Result<ShowSummary, PlotError> {
    let file = out.display().to_string();
    let res = residuals(surface, mesh, &opts.region, opts.offset);
    let [[u0, u1], [w0, w1]] = [opts.region.u, opts.region.w];
    if !(u1 > u0 && w1 > w0) {
        return Err(PlotError::BadRegion {
            u: opts.region.u,
            w: opts.region.w,
        });
    }
    if res.is_empty() {
        return Err(PlotError::Empty);
    }
    let facets = opts.region.select(mesh);
    let slice: Vec<(f64, f64)> = facets
        .iter()
        .flat_map(|f| f.vertices)
        .filter(|v| (v.y - opts.slice_w).abs() <= opts.half_width)
        .map(|v| (v.x, v.z + opts.offset))
        .collect();
    let rms = (res.iter().map(|r| r.2 * r.2).sum::<f64>() / res.len() as f64).sqrt();
    let max_abs = res.iter().map(|r| r.2.abs()).fold(0.0, f64::max);
    let us: Vec<f64> = (0..=200).map(|k| u0 + (u1 - u0) * k as f64 / 200.0).collect();
    let anchor = slice
        .iter()
        .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
        .copied()
        .unwrap_or((0.0, 0.0));
    let curve = profile(surface, opts.slice_w, &us, anchor);

    let plot = Plot {
        surface,
        opts,
        slice: &slice,
        us: &us,
        curve: &curve,
        res: &res,
        max_abs,
    };
    let drawn = if out.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        plot.draw(BitMapBackend::new(out, (1280, 560)).into_drawing_area())
    } else {
        plot.draw(SVGBackend::new(out, (1280, 560)).into_drawing_area())
    };
    drawn.map_err(|message| PlotError::Draw {
        file: file.clone(),
        message,
    })?;
    Ok(ShowSummary {
        facets: res.len(),
        slice_points: slice.len(),
        rms,
        max_abs,
        height_residuals: surface.has_height(),
    })
}

struct Plot<'a> {
    surface: &'a dyn Surface,
    opts: &'a ShowOptions,
    slice: &'a [(f64, f64)],
    us: &'a [f64],
    curve: &'a [f64],
    res: &'a [(f64, f64, f64)],
    max_abs: f64,
}

impl Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let [u0, u1] = self.opts.region.u;
        let [w0, w1] = self.opts.region.w;
        let text = fonts();
        root.fill(&WHITE).map_err(|e| describe(&e))?;
        let (left, right) = root.split_horizontally(640);
        let mm = |x: f64| x * 1e3;
        let polar = self.opts.region.polar;
        // The first coordinate: an angle in degrees on a polar surface, else mm.
        let ux = |u: f64| if polar { u.to_degrees() } else { mm(u) };
        let (u_desc, h_desc) = if polar {
            ("φ (deg)", "radius (mm)")
        } else {
            ("u (mm)", "height along the normal axis (mm)")
        };
        let hs: Vec<f64> = self
            .slice
            .iter()
            .map(|p| p.1)
            .chain(self.curve.iter().copied())
            .filter(|h| h.is_finite())
            .collect();
        let (hmin, hmax) = hs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| (a.min(h), b.max(h)));
        // Nothing finite to show (a normal lying in the plane): an empty 2 mm window.
        let (hmin, hmax) = if hmin <= hmax { (hmin, hmax) } else { (-1e-3, 1e-3) };
        let pad = ((hmax - hmin) * 0.1).max(1e-4);
        {
            let mut b = ChartBuilder::on(&left);
            b.margin(20);
            if text {
                b.caption(
                    format!(
                        "{}: sagittal profile at w = {:.1} mm",
                        self.opts.title,
                        mm(self.opts.slice_w)
                    ),
                    ("sans-serif", 18),
                )
                .x_label_area_size(40)
                .y_label_area_size(55);
            }
            let mut chart = b
                .build_cartesian_2d(ux(u0)..ux(u1), mm(hmin - pad)..mm(hmax + pad))
                .map_err(|e| describe(&e))?;
            if text {
                chart
                    .configure_mesh()
                    .x_desc(u_desc)
                    .y_desc(h_desc)
                    .draw()
                    .map_err(|e| describe(&e))?;
            }
            chart
                .draw_series(
                    self.slice
                        .iter()
                        .map(|&(u, h)| Circle::new((ux(u), mm(h)), 2, BLACK.mix(0.5).filled())),
                )
                .map_err(|e| describe(&e))?;
            chart
                .draw_series(LineSeries::new(
                    self.us.iter().zip(self.curve).map(|(&u, &h)| (ux(u), mm(h))),
                    RED.stroke_width(2),
                ))
                .map_err(|e| describe(&e))?;
        }
        {
            let mut b = ChartBuilder::on(&right);
            b.margin(20);
            let what = if self.surface.has_height() {
                let h = if polar { "radius" } else { "height" };
                format!("{h} residual, ±{:.3} mm (red: mesh above)", mm(self.max_abs))
            } else {
                format!("normal angle error, 0..{:.2}°", self.max_abs.to_degrees())
            };
            if text {
                b.caption(what, ("sans-serif", 18))
                    .x_label_area_size(40)
                    .y_label_area_size(55);
            }
            let mut chart = b
                .build_cartesian_2d(ux(u0)..ux(u1), mm(w0)..mm(w1))
                .map_err(|e| describe(&e))?;
            if text {
                chart
                    .configure_mesh()
                    .x_desc(u_desc)
                    .y_desc("w (mm)")
                    .draw()
                    .map_err(|e| describe(&e))?;
            }
            let scale = if self.max_abs > 0.0 { self.max_abs } else { 1.0 };
            chart
                .draw_series(
                    self.res
                        .iter()
                        .map(|&(u, w, r)| Circle::new((ux(u), mm(w)), 3, diverging(r / scale).filled())),
                )
                .map_err(|e| describe(&e))?;
        }
        root.present().map_err(|e| describe(&e))?;
        Ok(())
    }
}
