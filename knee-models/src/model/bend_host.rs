//! The deep knee bend's host: the implant's surfaces and paths, and the
//! bend's prescribed motions.

use super::{ImplantHost, dkb, extension};
use crate::geometry::poly::Poly1;

/// The motions the deep knee bend prescribes as functions of knee flexion
/// (radians to radians, or to metres), from the simulation file.
#[derive(Debug, Clone, PartialEq)]
pub struct Prescribed {
    /// The tibia's forward lean from vertical.
    pub tibia_lean: Poly1,
    /// The tibia's adduction, about its anterior axis after the lean.
    pub tibia_adduction: Poly1,
    /// The tibia's axial turn, positive internal, after lean and adduction.
    pub tibia_rotation: Poly1,
    /// The trunk's forward lean from vertical.
    pub trunk_lean: Poly1,
    /// The femoral head's mediolateral path (m), added to where the start
    /// places it.
    pub hip_ml: Poly1,
}

/// [`ImplantHost`] with the bend's [`Prescribed`] motions: `dkb::Host`.
#[derive(Debug, Clone, Copy)]
pub struct BendHost<'a> {
    implant: &'a ImplantHost,
    prescribed: &'a Prescribed,
}

impl<'a> BendHost<'a> {
    /// The host of `implant` leaning as `prescribed`.
    pub fn new(implant: &'a ImplantHost, prescribed: &'a Prescribed) -> Self {
        BendHost { implant, prescribed }
    }
}

/// Forwards each of the bend's surface and path functions to the
/// extension's answer from the same implant: the two models ask the same
/// question of them.
macro_rules! forward {
    ($($f:ident($($a:ident),*) -> $out:ty;)*) => {
        $(fn $f(&self, partials: &[u8], $($a: f64),*) -> $out {
            extension::Host::$f(self.implant, partials, $($a),*)
        })*
    };
}

impl dkb::Host for BendHost<'_> {
    forward! {
        femur_medial_path(flexion) -> [f64; 3];
        femur_lateral_path(flexion) -> [f64; 3];
        patella_medial_path(flexion) -> [f64; 3];
        patella_lateral_path(flexion) -> [f64; 3];
        patella_flexion_of(flexion) -> f64;
        tibia_medial_gap(x, y, z) -> f64;
        tibia_lateral_gap(x, y, z) -> f64;
        trochlea_medial_gap(x, y, z) -> f64;
        trochlea_lateral_gap(x, y, z) -> f64;
    }

    fn tibia_lean_of(&self, partials: &[u8], flexion: f64) -> f64 {
        self.prescribed.tibia_lean.eval(flexion, partials.len())
    }

    fn tibia_adduction_of(&self, partials: &[u8], flexion: f64) -> f64 {
        self.prescribed.tibia_adduction.eval(flexion, partials.len())
    }

    fn tibia_rotation_of(&self, partials: &[u8], flexion: f64) -> f64 {
        self.prescribed.tibia_rotation.eval(flexion, partials.len())
    }

    fn trunk_lean_of(&self, partials: &[u8], flexion: f64) -> f64 {
        self.prescribed.trunk_lean.eval(flexion, partials.len())
    }

    fn hip_ml_of(&self, partials: &[u8], flexion: f64) -> f64 {
        self.prescribed.hip_ml.eval(flexion, partials.len())
    }
}
