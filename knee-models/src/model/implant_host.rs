//! The extension model's `Host`, answered from an implant geometry file.
//!
//! The model measures each contact from one reference point per body
//! (TIBREF on the tibia, FEMREF on the femur, its constants), while each
//! surface in a geometry file has its own reference point; and the files
//! are drawn in the unscaled frames of the source knee, while a subject may
//! be scaled. This adapter moves and scales each surface and path so the
//! model's equations stay the same whatever the file.

use super::extension::{Host, Params};
use crate::geometry::poly::Poly1;
use crate::geometry::{Axis, GeometryError, GeometryFile, Path, PathDef, Surface, SurfaceDef};
use nalgebra::Vector3;

/// A height field as the model sees it: over coordinates relative to the
/// model's reference point, scaled by `scale`.
#[derive(Debug, Clone)]
struct Placed {
    surface: SurfaceDef,
    /// `model reference - scale * surface reference`, along `(u, w, n)`.
    shift: [f64; 3],
    scale: f64,
}

impl Placed {
    /// `surface` from `file`, which must be a height field with the axes
    /// `axes` (`u`, `w`, normal) that the model's constraint uses.
    fn new(
        file: &GeometryFile,
        name: &str,
        axes: [Axis; 3],
        model_reference: Vector3<f64>,
        scale: f64,
    ) -> Result<Placed, GeometryError> {
        let surface = file.height_surface(name)?.clone();
        let frame = surface.frame();
        if [frame.u, frame.w, frame.n] != axes {
            return Err(GeometryError::Invalid {
                file: file.file.clone(),
                key: format!("surfaces.{name}"),
                message: format!(
                    "the extension model needs u = {}, w = {}, normal = {}",
                    axes[0].name(),
                    axes[1].name(),
                    axes[2].name()
                ),
            });
        }
        let d = model_reference - scale * frame.reference;
        let along = |a: Axis| d.dot(&a.vector());
        let shift = [along(axes[0]), along(axes[1]), along(axes[2])];
        Ok(Placed { surface, shift, scale })
    }

    /// The height above `(a, w)` relative to the model's reference point,
    /// or a partial derivative: the file's surface scaled by `s` is
    /// `s h(u / s, w / s)`, so an `k`-th derivative carries `s^(1-k)`.
    fn height(&self, partials: &[u8], a: f64, b: f64) -> f64 {
        let s = self.scale;
        let (u, w) = ((a + self.shift[0]) / s, (b + self.shift[1]) / s);
        let h = self.surface.height(partials, u, w) * s.powi(1 - partials.len() as i32);
        if partials.is_empty() { h - self.shift[2] } else { h }
    }
}

/// A contact path scaled by `scale`.
#[derive(Debug, Clone)]
struct Scaled {
    path: PathDef,
    scale: f64,
}

impl Scaled {
    fn new(file: &GeometryFile, name: &str, scale: f64) -> Result<Scaled, GeometryError> {
        Ok(Scaled {
            path: file.path(name)?.path.clone(),
            scale,
        })
    }

    fn point(&self, partials: &[u8], theta: f64) -> [f64; 3] {
        self.path.point(partials, theta).map(|c| c * self.scale)
    }
}

/// The extension model's host functions from an implant geometry file
/// with surfaces `tibia_medial`, `tibia_lateral`, `trochlea_medial`,
/// `trochlea_lateral` and paths `femur_medial`, `femur_lateral`,
/// `patella_medial`, `patella_lateral`, and the patella's flexion as a
/// polynomial in knee flexion (radians).
#[derive(Debug, Clone)]
pub struct ImplantHost {
    tibia: [Placed; 2],
    trochlea: [Placed; 2],
    femur: [Scaled; 2],
    patella: [Scaled; 2],
    patella_flexion: Poly1,
}

impl ImplantHost {
    /// The host for `file`, its lengths multiplied by `scale`, measured from
    /// the reference points in `params`. Fails, naming the file and key, if
    /// a surface or path is missing, is not a height field, or has other
    /// axes than the model's constraints use.
    pub fn new(
        file: &GeometryFile,
        scale: f64,
        params: &Params,
        patella_flexion: Poly1,
    ) -> Result<Self, GeometryError> {
        let tibref = Vector3::new(params.tibref_x, params.tibref_y, params.tibref_z);
        let femref = Vector3::new(params.femref_x, params.femref_y, params.femref_z);
        let tibia_axes = [Axis::X, Axis::Z, Axis::Y];
        let trochlea_axes = [Axis::Y, Axis::Z, Axis::X];
        Ok(ImplantHost {
            tibia: [
                Placed::new(file, "tibia_medial", tibia_axes, tibref, scale)?,
                Placed::new(file, "tibia_lateral", tibia_axes, tibref, scale)?,
            ],
            trochlea: [
                Placed::new(file, "trochlea_medial", trochlea_axes, femref, scale)?,
                Placed::new(file, "trochlea_lateral", trochlea_axes, femref, scale)?,
            ],
            femur: [
                Scaled::new(file, "femur_medial", scale)?,
                Scaled::new(file, "femur_lateral", scale)?,
            ],
            patella: [
                Scaled::new(file, "patella_medial", scale)?,
                Scaled::new(file, "patella_lateral", scale)?,
            ],
            patella_flexion,
        })
    }

    /// The prescribed patella flexion at knee flexion `flexion` (radians).
    pub fn patella_flexion_at(&self, flexion: f64) -> f64 {
        self.patella_flexion.eval(flexion, 0)
    }
}

impl Host for ImplantHost {
    fn femur_medial_path(&self, partials: &[u8], flexion: f64) -> [f64; 3] {
        self.femur[0].point(partials, flexion)
    }
    fn femur_lateral_path(&self, partials: &[u8], flexion: f64) -> [f64; 3] {
        self.femur[1].point(partials, flexion)
    }
    fn patella_medial_path(&self, partials: &[u8], flexion: f64) -> [f64; 3] {
        self.patella[0].point(partials, flexion)
    }
    fn patella_lateral_path(&self, partials: &[u8], flexion: f64) -> [f64; 3] {
        self.patella[1].point(partials, flexion)
    }
    fn tibia_medial_height(&self, partials: &[u8], x: f64, z: f64) -> f64 {
        self.tibia[0].height(partials, x, z)
    }
    fn tibia_lateral_height(&self, partials: &[u8], x: f64, z: f64) -> f64 {
        self.tibia[1].height(partials, x, z)
    }
    fn trochlea_medial_depth(&self, partials: &[u8], y: f64, z: f64) -> f64 {
        self.trochlea[0].height(partials, y, z)
    }
    fn trochlea_lateral_depth(&self, partials: &[u8], y: f64, z: f64) -> f64 {
        self.trochlea[1].height(partials, y, z)
    }
    fn patella_flexion_of(&self, partials: &[u8], flexion: f64) -> f64 {
        self.patella_flexion.eval(flexion, partials.len())
    }
}
