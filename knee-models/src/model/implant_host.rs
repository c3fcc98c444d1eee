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
use std::cell::Cell;

use crate::geometry::{GeometryError, GeometryFile, Jet3, Path, PathDef, SurfaceDef};
use nalgebra::Vector3;

/// A surface as the model sees it: its gap at a point given relative to
/// the model's reference point, scaled by `scale`.
#[derive(Debug, Clone)]
struct Placed {
    surface: SurfaceDef,
    /// The model's reference point, body frame (m).
    reference: Vector3<f64>,
    scale: f64,
    /// The last point asked for and its gap: the equations ask for the value
    /// and up to nine partials at one point in a row, and one evaluation
    /// gives them all.
    last: Cell<Option<([f64; 3], Jet3)>>,
}

impl Placed {
    /// `surface` from `file`, which must have a gap (a height field or a
    /// polar surface; the angles representation has no position).
    fn new(file: &GeometryFile, name: &str, reference: Vector3<f64>, scale: f64) -> Result<Placed, GeometryError> {
        Ok(Placed {
            surface: file.positioned_surface(name)?.clone(),
            reference,
            scale,
            last: Cell::new(None),
        })
    }

    /// The gap at `d` (the point relative to the model's reference point,
    /// body frame), or a partial derivative: the file's surface scaled by
    /// `s` has the gap `s g(p / s)`, so a `k`-th derivative carries `s^(1-k)`.
    fn gap(&self, partials: &[u8], d: [f64; 3]) -> f64 {
        let jet = match self.last.get() {
            Some((at, jet)) if at == d => Some(jet),
            _ => {
                let jet = self.surface.gap(&((Vector3::from(d) + self.reference) / self.scale));
                self.last.set(jet.map(|j| (d, j)));
                jet
            }
        };
        match jet {
            Some(jet) => jet.select(partials) * self.scale.powi(1 - partials.len() as i32),
            None => f64::NAN,
        }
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
        Ok(ImplantHost {
            tibia: [
                Placed::new(file, "tibia_medial", tibref, scale)?,
                Placed::new(file, "tibia_lateral", tibref, scale)?,
            ],
            trochlea: [
                Placed::new(file, "trochlea_medial", femref, scale)?,
                Placed::new(file, "trochlea_lateral", femref, scale)?,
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

    /// The axis the trochlea wraps round, `(x, y)` in the femur frame (m,
    /// scaled): the mean of the two facets' axes when both are polar
    /// surfaces about the femur's z axis, else `None`.
    pub fn trochlea_axis(&self) -> Option<[f64; 2]> {
        let axis = |p: &Placed| match &p.surface {
            SurfaceDef::Polar(s) if s.frame.w.index() == 2 => Some(s.frame.reference * p.scale),
            _ => None,
        };
        let (m, l) = (axis(&self.trochlea[0])?, axis(&self.trochlea[1])?);
        Some([(m.x + l.x) / 2.0, (m.y + l.y) / 2.0])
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
    fn tibia_medial_gap(&self, partials: &[u8], x: f64, y: f64, z: f64) -> f64 {
        self.tibia[0].gap(partials, [x, y, z])
    }
    fn tibia_lateral_gap(&self, partials: &[u8], x: f64, y: f64, z: f64) -> f64 {
        self.tibia[1].gap(partials, [x, y, z])
    }
    fn trochlea_medial_gap(&self, partials: &[u8], x: f64, y: f64, z: f64) -> f64 {
        self.trochlea[0].gap(partials, [x, y, z])
    }
    fn trochlea_lateral_gap(&self, partials: &[u8], x: f64, y: f64, z: f64) -> f64 {
        self.trochlea[1].gap(partials, [x, y, z])
    }
    fn patella_flexion_of(&self, partials: &[u8], flexion: f64) -> f64 {
        self.patella_flexion.eval(flexion, partials.len())
    }
}
