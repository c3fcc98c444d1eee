//! Placing a mesh in a body frame.

use nalgebra::{Rotation3, Vector3};

/// `p_body = R p_mesh + translation`, with `R` the body-fixed X-Y-Z rotation of the
/// given angles (as OpenSim places a mesh in its body, and as `DM.osim` turns the
/// implant meshes by 180° about y).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Placement {
    /// The X-Y-Z angles (degrees).
    pub rotation_deg: [f64; 3],
    /// The translation (m).
    pub translation: [f64; 3],
}

impl Placement {
    /// The rotation matrix.
    pub fn rotation(&self) -> Rotation3<f64> {
        let [a, b, c] = self.rotation_deg.map(f64::to_radians);
        Rotation3::from_axis_angle(&Vector3::x_axis(), a)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), c)
    }

    /// A mesh point in the body frame.
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation() * p + Vector3::from(self.translation)
    }

    /// The mesh in the body frame.
    pub fn place(&self, mesh: &super::Mesh) -> super::Mesh {
        let r = self.rotation();
        let t = Vector3::from(self.translation);
        mesh.map(|p| r * p + t)
    }
}
