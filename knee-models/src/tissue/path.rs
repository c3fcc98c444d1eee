//! Element paths: a straight line between two attachments, or through a
//! frictionless via point (or over a frictionless via line, an edge the path
//! slides along), with length, lengthening rate and the forces a unit
//! tension puts on each point.

use nalgebra::Vector3;

use super::kinematics::{Anchor, BodyStates, Frames, Placed};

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
    /// Where the path from `o` to `i` (N positions) crosses the via, placed
    /// in N, with the same point as an anchor in the via body.
    fn touch(&self, frames: &Frames, o: Vector3<f64>, i: Vector3<f64>) -> (Placed, Anchor) {
        let w = frames.place(self.anchor);
        let Some(axis) = self.axis else {
            return (w, self.anchor);
        };
        let a = frames.rotate(self.anchor.body, axis);
        // Unfolded about the line, the shortest path is straight: it crosses
        // the line at the point dividing the two ends' offsets along it in
        // the ratio of their distances from it.
        let (wo, wi) = (o - w.position, i - w.position);
        let (so, si) = (wo.dot(&a), wi.dot(&a));
        let (ro, ri) = ((wo - so * a).norm(), (wi - si * a).norm());
        let s = if ro + ri > 0.0 {
            so + (si - so) * ro / (ro + ri)
        } else {
            so
        };
        (
            frames.at_arm(self.anchor.body, w.arm + s * a),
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
    /// For origin, via and insertion: where that force acts, N position, m
    /// (the via entry is zero when unwrapped).
    pub positions: [Vector3<f64>; 3],
}

/// A path's course at one instant, before its velocities: the placed ends,
/// the crossing of its via when wrapped, the unit vectors of its one or two
/// straight runs and the length.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PathShape {
    o: Placed,
    i: Placed,
    /// Path length, m.
    pub length: f64,
    via: Option<(Placed, Anchor)>,
    /// From the origin towards the via (or the insertion), and from the via
    /// towards the insertion (the same when unwrapped).
    directions: [Vector3<f64>; 2],
}

impl PathShape {
    /// The path's state, its velocities taken from `frames` (those the
    /// shape was found in).
    #[inline(always)]
    pub(crate) fn state(&self, frames: &Frames) -> PathState {
        let (vo, vi) = (frames.velocity(&self.o), frames.velocity(&self.i));
        let [u_o, u_i] = self.directions;
        match &self.via {
            None => PathState {
                length: self.length,
                rate: u_o.dot(&(vi - vo)),
                wrapped: false,
                crossing: None,
                unit_forces: [u_o, Vector3::zeros(), -u_o],
                positions: [self.o.position, Vector3::zeros(), self.i.position],
            },
            Some((w, at)) => {
                // The crossing slides along a via line, but the path is
                // shortest there, so its sliding does not change the length:
                // the rate needs only the velocity of the material point.
                let vw = frames.velocity(w);
                PathState {
                    length: self.length,
                    rate: u_o.dot(&(vw - vo)) + u_i.dot(&(vi - vw)),
                    wrapped: true,
                    crossing: Some(*at),
                    // At W the pulls towards O and towards I add (seed Figure 15).
                    unit_forces: [u_o, u_i - u_o, -u_i],
                    positions: [self.o.position, w.position, self.i.position],
                }
            }
        }
    }
}

/// The unit vector along `v` and the length of `v`.
fn direction(v: Vector3<f64>) -> (Vector3<f64>, f64) {
    let n = v.norm();
    // Coincident points give no direction; no force is better than a NaN in the equations.
    (if n > 0.0 { v * n.recip() } else { Vector3::zeros() }, n)
}

/// Whether the straight line from `o` to `i` passes behind `w`: its point
/// closest to `w` lies on the inner side of the outward normal `n` (all N).
fn passes_behind(o: Vector3<f64>, i: Vector3<f64>, w: Vector3<f64>, n: Vector3<f64>) -> bool {
    let d = i - o;
    let dd = d.norm_squared();
    let t = if dd > 0.0 {
        ((w - o).dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (o + t * d - w).dot(&n) < 0.0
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
        let frames = Frames::new(states);
        let (o, i) = (frames.place(self.origin), frames.place(self.insertion));
        self.crossing(&frames, o.position, i.position).is_some()
    }

    /// Where the path from `o` to `i` (N positions) crosses its via, if the
    /// via engages: the rule [`WrapRule::Behind`] tests the crossing itself,
    /// so it is found once for the rule and the path.
    fn crossing(&self, frames: &Frames, o: Vector3<f64>, i: Vector3<f64>) -> Option<(Placed, Anchor)> {
        let via = self.via.as_ref()?;
        match via.rule {
            WrapRule::Always => Some(via.touch(frames, o, i)),
            WrapRule::FlexionAbove(t) => (frames.states().flexion > t).then(|| via.touch(frames, o, i)),
            WrapRule::Behind(n) => {
                let crossing = via.touch(frames, o, i);
                let outward = frames.rotate(via.anchor.body, n);
                passes_behind(o, i, crossing.0.position, outward).then_some(crossing)
            }
        }
    }

    /// Length, rate and unit-tension forces in `states`.
    pub fn state(&self, states: &BodyStates) -> PathState {
        self.state_in(&Frames::new(states))
    }

    /// [`Path::state`] in frames built once for many paths.
    pub(crate) fn state_in(&self, frames: &Frames) -> PathState {
        self.shape_in(frames).state(frames)
    }

    /// Where the path runs in `frames`, and its length, without the
    /// velocities: all a slack ligament's force needs.
    // Inlined with `PathShape::state`: called apart, the two passed the
    // shape through memory, and the right-hand side ran 2 % more
    // instructions than before the split instead of 2 % fewer.
    #[inline(always)]
    pub(crate) fn shape_in(&self, frames: &Frames) -> PathShape {
        let (o, i) = (frames.place(self.origin), frames.place(self.insertion));
        match self.crossing(frames, o.position, i.position) {
            None => {
                let (u, length) = direction(i.position - o.position);
                PathShape {
                    o,
                    i,
                    length,
                    via: None,
                    directions: [u, u],
                }
            }
            Some((w, at)) => {
                let (u_ow, l_ow) = direction(w.position - o.position);
                let (u_wi, l_wi) = direction(i.position - w.position);
                PathShape {
                    o,
                    i,
                    length: l_ow + l_wi,
                    via: Some((w, at)),
                    directions: [u_ow, u_wi],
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
