//! The motion of a model's frames and points as generated code gives it,
//! each relative to the Newtonian frame, and the relative motion of one
//! frame or point seen from another, composed from those.
//!
//! A generated module emits one motion per frame and per point, not one
//! per pair: with `n` of them, pairs would be `n²` functions, while
//! composing two absolute motions costs a few dozen multiplications.

use nalgebra::{Matrix3, Vector3};

/// A frame's orientation and angular velocity in the Newtonian frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameMotion {
    /// The direction cosines `C` with `v_N = C v_frame`: its columns are
    /// the frame's basis vectors, components in the Newtonian frame.
    pub rotation: Matrix3<f64>,
    /// The angular velocity in the Newtonian frame, components in it.
    pub angular_velocity: Vector3<f64>,
}

/// A point's position from the Newtonian origin and its velocity in the
/// Newtonian frame, components in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMotion {
    /// The position from the origin.
    pub position: Vector3<f64>,
    /// The velocity.
    pub velocity: Vector3<f64>,
}

impl FrameMotion {
    /// The components in this frame of `v`, given in the Newtonian frame.
    pub fn express(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(v)
    }

    /// The motion of `other` relative to this frame, components in this
    /// frame: its direction cosines `C` with `v_self = C v_other`, and its
    /// angular velocity in this frame, `ω_other − ω_self`.
    pub fn relative(&self, other: &FrameMotion) -> FrameMotion {
        FrameMotion {
            rotation: self.rotation.tr_mul(&other.rotation),
            angular_velocity: self.express(&(other.angular_velocity - self.angular_velocity)),
        }
    }
}

impl PointMotion {
    /// The motion of this point relative to `from`, seen in `frame` and
    /// given in its components: the position from `from`, and that
    /// position's rate of change in `frame`, `d/dt|_frame r`, which is the
    /// velocity in `frame` when `from` is fixed in it. By the transport
    /// theorem it is `v − v_from − ω_frame × r`.
    pub fn relative(&self, from: &PointMotion, frame: &FrameMotion) -> PointMotion {
        let r = self.position - from.position;
        let rate = self.velocity - from.velocity - frame.angular_velocity.cross(&r);
        PointMotion {
            position: frame.express(&r),
            velocity: frame.express(&rate),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{FrameMotion, PointMotion};
    use nalgebra::{Matrix3, Rotation3, Vector3};

    /// A frame turning about `axis` at `rate`, at `angle` now.
    fn turning(axis: Vector3<f64>, angle: f64, rate: f64) -> FrameMotion {
        let axis = axis.normalize();
        FrameMotion {
            rotation: *Rotation3::new(axis * angle).matrix(),
            angular_velocity: axis * rate,
        }
    }

    #[test]
    fn relative_orientation_and_angular_velocity_compose_back() {
        let a = turning(Vector3::new(1.0, 2.0, -0.5), 0.7, 1.3);
        let b = turning(Vector3::new(-0.3, 0.4, 2.0), -1.1, 0.4);
        let ba = a.relative(&b);
        // Rotating back out of `a` gives `b`'s own orientation, and `a`'s
        // angular velocity plus the relative one gives `b`'s.
        assert!((a.rotation * ba.rotation - b.rotation).abs().max() < 1e-15);
        let w = a.angular_velocity + a.rotation * ba.angular_velocity;
        assert!((w - b.angular_velocity).abs().max() < 1e-15);
        let itself = a.relative(&a);
        assert!((itself.rotation - Matrix3::identity()).abs().max() < 1e-15);
        assert_eq!(itself.angular_velocity, Vector3::zeros());
    }

    #[test]
    fn relative_velocity_is_the_rate_seen_in_the_frame() {
        // A frame turning at 0.8 rad/s about N.z, a point fixed in it at
        // (1, 2, 0) in its components: seen in the frame it stands still.
        let (w, angle) = (0.8, 0.3);
        let f = turning(Vector3::z(), angle, w);
        let local = Vector3::new(1.0, 2.0, 0.0);
        let r = f.rotation * local;
        let fixed = PointMotion {
            position: r,
            velocity: f.angular_velocity.cross(&r),
        };
        let origin = PointMotion {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
        };
        let seen = fixed.relative(&origin, &f);
        assert!((seen.position - local).norm() < 1e-15);
        assert!(seen.velocity.norm() < 1e-15);
        // In the Newtonian frame (identity rotation, no turning) it is the
        // absolute motion again.
        let n = turning(Vector3::z(), 0.0, 0.0);
        assert_eq!(fixed.relative(&origin, &n), fixed);
    }
}
