//! The axes and reference point of a surface in its body frame.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A body-frame axis with a sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Axis {
    /// `+x`.
    #[serde(rename = "x", alias = "+x")]
    X,
    /// `+y`.
    #[serde(rename = "y", alias = "+y")]
    Y,
    /// `+z`.
    #[serde(rename = "z", alias = "+z")]
    Z,
    /// `-x`.
    #[serde(rename = "-x")]
    NegX,
    /// `-y`.
    #[serde(rename = "-y")]
    NegY,
    /// `-z`.
    #[serde(rename = "-z")]
    NegZ,
}

impl Axis {
    /// The unit vector.
    pub fn vector(self) -> Vector3<f64> {
        match self {
            Axis::X => Vector3::x(),
            Axis::Y => Vector3::y(),
            Axis::Z => Vector3::z(),
            Axis::NegX => -Vector3::x(),
            Axis::NegY => -Vector3::y(),
            Axis::NegZ => -Vector3::z(),
        }
    }

    /// The index of the body axis, whatever the sign.
    pub fn index(self) -> usize {
        match self {
            Axis::X | Axis::NegX => 0,
            Axis::Y | Axis::NegY => 1,
            Axis::Z | Axis::NegZ => 2,
        }
    }

    /// Parses `x`, `+x`, `-x`, ... .
    pub fn parse(s: &str) -> Option<Axis> {
        Some(match s.trim() {
            "x" | "+x" => Axis::X,
            "y" | "+y" => Axis::Y,
            "z" | "+z" => Axis::Z,
            "-x" => Axis::NegX,
            "-y" => Axis::NegY,
            "-z" => Axis::NegZ,
            _ => return None,
        })
    }

    /// The name as written in a geometry file.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::NegX => "-x",
            Axis::NegY => "-y",
            Axis::NegZ => "-z",
        }
    }
}

/// Where a surface sits in its body frame: the two in-plane axes `e_u`, `e_w`,
/// the nominal normal `e_n` (three distinct body axes), and the reference point
/// (the seed's TIBREF or FEMREF) from which the surface's coordinates
/// `u = (p - ref)·e_u`, `w = (p - ref)·e_w` and height `h = (p - ref)·e_n` are
/// measured. The model must place its reference point where the file does.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFrame {
    /// The reference point, body frame (m).
    pub reference: Vector3<f64>,
    /// The first in-plane axis.
    pub u: Axis,
    /// The second in-plane axis.
    pub w: Axis,
    /// The nominal normal, pointing out of the body's surface.
    pub n: Axis,
}

impl SurfaceFrame {
    /// A frame; `None` unless the three axes are distinct body axes.
    pub fn new(reference: Vector3<f64>, u: Axis, w: Axis, n: Axis) -> Option<Self> {
        let distinct = u.index() != w.index() && w.index() != n.index() && u.index() != n.index();
        distinct.then_some(Self { reference, u, w, n })
    }

    /// Local `(u, w, h)` of a body-frame point.
    pub fn to_local(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let d = p - self.reference;
        Vector3::new(
            d.dot(&self.u.vector()),
            d.dot(&self.w.vector()),
            d.dot(&self.n.vector()),
        )
    }

    /// Body-frame components of a vector given in the local axes.
    pub fn to_body(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.u.vector() * v.x + self.w.vector() * v.y + self.n.vector() * v.z
    }

    /// The body-frame point of local `(u, w, h)`.
    pub fn point_to_body(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.reference + self.to_body(local)
    }
}
