//! Which energy a run watches for drift: a model's own scalar `output
//! energy`, or, for a conservative model, the kinetic energy plus the
//! potential of gravity and the springs.
//!
//! A model is taken as conservative when nothing in it can add or remove
//! energy: every load is a spring (gravity is always conservative), and it
//! has no inputs, no prescribed motions and no external functions. Its
//! constraints do no work (they are ideal, and do not depend on time
//! without a prescribed motion). Forces, torques and dampers may be
//! conservative too (a force written as minus a gradient), but that is not
//! decided here; such a model reports no drift unless it declares an
//! `output energy`.

use kane_codegen::model::Built;
use kane_dsl::model::Load;

/// The energy to watch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Energy {
    /// The scalar output at this index among the output values.
    Output(usize),
    /// `T + V` of the model's equations.
    Mechanical,
}

impl Energy {
    /// What the summary calls it.
    pub fn source(self) -> &'static str {
        match self {
            Energy::Output(_) => "output energy",
            Energy::Mechanical => "kinetic plus potential (gravity and springs)",
        }
    }
}

/// The energy `b` conserves, or why none is watched.
pub fn watched(b: &Built) -> Result<Energy, &'static str> {
    let mut at = 0;
    for o in &b.outputs {
        if o.name == "energy" && o.frame.is_none() {
            return Ok(Energy::Output(at));
        }
        at += o.values.len();
    }
    let d = &b.declared;
    if !d.loads.iter().all(|l| matches!(l, Load::Spring { .. })) {
        Err("the model has forces, torques or dampers and no `output energy`")
    } else if !b.inputs.is_empty() {
        Err("the model has inputs")
    } else if !d.prescribed.is_empty() {
        Err("the model has prescribed motions")
    } else if !d.externals.is_empty() {
        Err("the model has external functions")
    } else {
        Ok(Energy::Mechanical)
    }
}

/// The largest drift of an energy over a run, relative to its size.
#[derive(Clone, Copy, Debug, Default)]
pub struct Drift {
    initial: Option<f64>,
    /// The largest `|E - E₀|`.
    worst: f64,
    /// The largest of `|E₀|` and the kinetic energies seen: the energy's
    /// scale, which is not `E₀` when that is near zero (a pendulum
    /// released level with its potential's zero).
    scale: f64,
}

impl Drift {
    /// Records the energy `e` with kinetic energy `kinetic`.
    pub fn record(&mut self, e: f64, kinetic: f64) {
        let e0 = *self.initial.get_or_insert(e);
        self.worst = self.worst.max((e - e0).abs());
        self.scale = self.scale.max(e0.abs()).max(kinetic.abs());
    }

    /// The initial energy.
    pub fn initial(&self) -> Option<f64> {
        self.initial
    }

    /// `max |E - E₀| / max(|E₀|, max T)` (0 when the scale is 0: nothing moved).
    pub fn relative(&self) -> f64 {
        if self.scale > 0.0 { self.worst / self.scale } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::Drift;

    #[test]
    fn drift_is_relative_to_the_larger_of_the_start_and_the_motion() {
        let mut d = Drift::default();
        d.record(10.0, 0.0);
        d.record(10.5, 4.0);
        d.record(9.8, 2.0);
        assert_eq!(d.initial(), Some(10.0));
        assert!((d.relative() - 0.05).abs() < 1e-15);
        // Released from E₀ = 0, the scale is the motion's kinetic energy.
        let mut d = Drift::default();
        d.record(0.0, 0.0);
        d.record(1e-6, 2.0);
        assert!((d.relative() - 5e-7).abs() < 1e-18);
    }
}
