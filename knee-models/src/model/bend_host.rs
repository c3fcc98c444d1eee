//! The deep knee bend's host: the implant's surfaces and paths, and the
//! bend's prescribed motions.

use super::implant_host::poly_jet;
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
/// question of them, and their jets differ in name only.
macro_rules! forward {
    ($($f:ident($($a:ident),*) -> $jet:ident;)*) => {
        $(fn $f(&self, $($a: f64),*) -> dkb::$jet {
            let j = extension::Host::$f(self.implant, $($a),*);
            dkb::$jet { value: j.value, gradient: j.gradient, hessian: j.hessian }
        })*
    };
}

/// Each prescribed motion's jet, from its polynomial in flexion.
macro_rules! prescribed {
    ($($f:ident -> $jet:ident = $motion:ident;)*) => {
        $(fn $f(&self, flexion: f64) -> dkb::$jet {
            let (value, gradient, hessian) = poly_jet(&self.prescribed.$motion, flexion);
            dkb::$jet { value, gradient, hessian }
        })*
    };
}

impl dkb::Host for BendHost<'_> {
    forward! {
        femur_medial_path(flexion) -> FemurMedialPathJet;
        femur_lateral_path(flexion) -> FemurLateralPathJet;
        patella_medial_path(flexion) -> PatellaMedialPathJet;
        patella_lateral_path(flexion) -> PatellaLateralPathJet;
        patella_flexion_of(flexion) -> PatellaFlexionOfJet;
        tibia_medial_gap(x, y, z) -> TibiaMedialGapJet;
        tibia_lateral_gap(x, y, z) -> TibiaLateralGapJet;
        trochlea_medial_gap(x, y, z) -> TrochleaMedialGapJet;
        trochlea_lateral_gap(x, y, z) -> TrochleaLateralGapJet;
    }

    prescribed! {
        tibia_lean_of -> TibiaLeanOfJet = tibia_lean;
        tibia_adduction_of -> TibiaAdductionOfJet = tibia_adduction;
        tibia_rotation_of -> TibiaRotationOfJet = tibia_rotation;
        trunk_lean_of -> TrunkLeanOfJet = trunk_lean;
        hip_ml_of -> HipMlOfJet = hip_ml;
    }
}
