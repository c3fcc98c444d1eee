//! The ligament force law: Blankevoort & Huiskes' quadratic toe and linear
//! region, damping only in tension, and a constant preload.

/// One ligament spring-damper element's constants, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LigamentLaw {
    /// Stiffness k of the seed's eq 1.27, N/m: the slope of the linear
    /// region. A stiffness per unit strain (as the data note and OpenSim give) is k L0.
    pub stiffness: f64,
    /// Slack length L0, m.
    pub slack_length: f64,
    /// ε1; the toe region is 0 < ε ≤ 2 ε1.
    pub toe_strain: f64,
    /// Damping c in F = c dL/dt, N s/m.
    pub damping: f64,
    /// Constant preload, N.
    pub preload: f64,
    /// Strain over which preload and damping phase in once the element is taut (0: a step at ε = 0).
    pub ramp_strain: f64,
}

/// An element's state and force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LigamentForce {
    /// Tension, N: spring + damping + preload, never negative.
    pub force: f64,
    /// The spring part, N.
    pub spring: f64,
    /// The damping part, N (negative while shortening).
    pub damping: f64,
    /// The preload part, N.
    pub preload: f64,
    /// Length L, m.
    pub length: f64,
    /// Strain (L − L0) / L0.
    pub strain: f64,
    /// dL/dt, m/s.
    pub rate: f64,
}

impl LigamentLaw {
    /// The slack length that gives strain `reference_strain` at length `reference_length`.
    pub fn slack_from_reference(reference_length: f64, reference_strain: f64) -> f64 {
        reference_length / (1.0 + reference_strain)
    }

    /// The spring force at length `l`: 0 when slack, k (L − L0)² / (4 ε1 L0) in
    /// the toe, k (L − (1 + ε1) L0) beyond 2 ε1. The two pieces meet with equal
    /// value and slope at ε = 2 ε1, so the force is C¹.
    pub fn spring(&self, l: f64) -> f64 {
        let (k, l0, e1) = (self.stiffness, self.slack_length, self.toe_strain);
        let stretch = l - l0;
        if stretch <= 0.0 {
            0.0
        } else if stretch <= 2.0 * e1 * l0 {
            k * stretch * stretch / (4.0 * e1 * l0)
        } else {
            k * (l - (1.0 + e1) * l0)
        }
    }

    /// dF_spring/dL, N/m.
    pub fn spring_slope(&self, l: f64) -> f64 {
        let (k, l0, e1) = (self.stiffness, self.slack_length, self.toe_strain);
        let stretch = l - l0;
        if stretch <= 0.0 {
            0.0
        } else if stretch <= 2.0 * e1 * l0 {
            k * stretch / (2.0 * e1 * l0)
        } else {
            k
        }
    }

    /// The phase-in weight of preload and damping: 0 when slack, 1 once
    /// ε ≥ ramp, a C¹ smoothstep between (a step when ramp = 0).
    pub fn taut_weight(&self, strain: f64) -> f64 {
        if strain <= 0.0 {
            0.0
        } else if strain >= self.ramp_strain {
            1.0
        } else {
            let s = strain / self.ramp_strain;
            s * s * (3.0 - 2.0 * s)
        }
    }

    /// The force at length `l` (m) lengthening at `rate` (m/s): zero, whatever
    /// the rate, at or below the slack length (the right-hand side skips slack
    /// elements on that account, `TissueSet::each_load`).
    pub fn force(&self, l: f64, rate: f64) -> LigamentForce {
        let strain = (l - self.slack_length) / self.slack_length;
        let w = self.taut_weight(strain);
        let spring = self.spring(l);
        let damping = w * self.damping * rate;
        let preload = w * self.preload;
        // A ligament cannot push: fast shortening would otherwise make the damping term win.
        let force = (spring + damping + preload).max(0.0);
        LigamentForce {
            force,
            spring,
            damping,
            preload,
            length: l,
            strain,
            rate,
        }
    }
}
