//! Element paths: a straight line between two attachments, or through a
//! frictionless via point (or over a frictionless via line, an edge the path
//! slides along), with length, lengthening rate and the forces a unit
//! tension puts on each point.

use nalgebra::Vector3;

use super::kinematics::BodyStates;
use crate::params::Body;

/// A point fixed in a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// The body.
    pub body: Body,
    /// Coordinates in the body's frame, m.
    pub point: Vector3<f64>,
}

/// When a via point is in the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WrapRule {
    /// Always.
    Always,
    /// While knee flexion exceeds the threshold, rad (the seed's quadriceps
    /// rule; for a muscle of set tension only the directions change at the switch).
    FlexionAbove(f64),
    /// While the straight line's closest point to the via point lies behind
    /// it, against this outward normal (given in the via body's frame).
    /// Unless the line passes through the via point at the switch, the
    /// length jumps there by the detour |OW| + |WI| − |OI|.
    Behind(Vector3<f64>),
}

/// A via point and its rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Via {
    /// Where it is.
    pub anchor: Anchor,
    /// When it is used.
    pub rule: WrapRule,
    /// With an axis (a unit vector in the via body's frame) the via is the
    /// whole line through `anchor` along it, and the path crosses it where
    /// the path is shortest, as a cord slides along a frictionless edge. A
    /// wrapping surface's generator line taken so engages without a jump
    /// under [`WrapRule::Behind`]: the straight line meets it at the switch.
    pub axis: Option<Vector3<f64>>,
}

impl Via {
    /// Where the path from `o` to `i` (N positions) crosses the via, in N,
    /// with the same point as an anchor in the via body.
    fn touch(&self, states: &BodyStates, o: Vector3<f64>, i: Vector3<f64>) -> (Vector3<f64>, Anchor) {
        let w = states.position(self.anchor);
        let Some(axis) = self.axis else {
            return (w, self.anchor);
        };
        let pose = &states.get(self.anchor.body).pose;
        let a = pose.rotation * axis;
        // Unfolded about the line, the shortest path is straight: it crosses
        // the line at the point dividing the two ends' offsets along it in
        // the ratio of their distances from it.
        let (so, si) = ((o - w).dot(&a), (i - w).dot(&a));
        let (ro, ri) = ((o - w - so * a).norm(), (i - w - si * a).norm());
        let s = if ro + ri > 0.0 {
            so + (si - so) * ro / (ro + ri)
        } else {
            so
        };
        let p = w + s * a;
        (
            p,
            Anchor {
                body: self.anchor.body,
                point: self.anchor.point + s * axis,
            },
        )
    }
}

/// A path from origin to insertion, optionally through a via point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path {
    /// First end.
    pub origin: Anchor,
    /// Second end.
    pub insertion: Anchor,
    /// Optional via point.
    pub via: Option<Via>,
}

/// Which point of a path a load acts at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The origin.
    Origin,
    /// The via point.
    Via,
    /// The insertion.
    Insertion,
}

/// A path's geometry at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// Length, m.
    pub length: f64,
    /// dL/dt, m/s.
    pub rate: f64,
    /// Whether the via point is in the path.
    pub wrapped: bool,
    /// Where the path crosses the via, when wrapped (on a via line it moves).
    pub crossing: Option<Anchor>,
    /// For origin, via and insertion: the force a unit tension applies there,
    /// in N (world) components. The via entry is zero when unwrapped.
    /// Each is −∂L/∂x of that point, so the three sum to zero.
    pub unit_forces: [Vector3<f64>; 3],
}

fn unit(v: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    // Coincident points give no direction; no force is better than a NaN in the equations.
    if n > 0.0 { v / n } else { Vector3::zeros() }
}

impl Path {
    /// A straight path.
    pub fn straight(origin: Anchor, insertion: Anchor) -> Self {
        Self {
            origin,
            insertion,
            via: None,
        }
    }

    /// Whether the via point engages in `states`.
    pub fn engaged(&self, states: &BodyStates) -> bool {
        let Some(via) = &self.via else { return false };
        match via.rule {
            WrapRule::Always => true,
            WrapRule::FlexionAbove(t) => states.flexion > t,
            WrapRule::Behind(n) => {
                let o = states.position(self.origin);
                let i = states.position(self.insertion);
                let (w, _) = via.touch(states, o, i);
                let d = i - o;
                let t = if d.norm_squared() > 0.0 {
                    ((w - o).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let closest = o + t * d;
                let n_world = states.get(via.anchor.body).pose.rotation * n;
                (closest - w).dot(&n_world) < 0.0
            }
        }
    }

    /// Length, rate and unit-tension forces in `states`.
    pub fn state(&self, states: &BodyStates) -> PathState {
        let o = states.position(self.origin);
        let i = states.position(self.insertion);
        let vo = states.velocity(self.origin);
        let vi = states.velocity(self.insertion);
        match self.via.filter(|_| self.engaged(states)) {
            None => {
                let u = unit(i - o);
                PathState {
                    length: (i - o).norm(),
                    rate: u.dot(&(vi - vo)),
                    wrapped: false,
                    crossing: None,
                    unit_forces: [u, Vector3::zeros(), -u],
                }
            }
            Some(via) => {
                // The crossing slides along a via line, but the path is
                // shortest there, so its sliding does not change the length:
                // the rate needs only the velocity of the material point.
                let (w, at) = via.touch(states, o, i);
                let vw = states.velocity(at);
                let u_ow = unit(w - o);
                let u_wi = unit(i - w);
                PathState {
                    length: (w - o).norm() + (i - w).norm(),
                    rate: u_ow.dot(&(vw - vo)) + u_wi.dot(&(vi - vw)),
                    wrapped: true,
                    crossing: Some(at),
                    // At W the pulls towards O and towards I add (seed Figure 15).
                    unit_forces: [u_ow, u_wi - u_ow, -u_wi],
                }
            }
        }
    }

    /// The anchor of `role` (the via anchor even when unwrapped).
    pub fn anchor(&self, role: Role) -> Option<Anchor> {
        match role {
            Role::Origin => Some(self.origin),
            Role::Insertion => Some(self.insertion),
            Role::Via => self.via.map(|v| v.anchor),
        }
    }
}
