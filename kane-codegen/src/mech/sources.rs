//! What each entry of `M` and `f` is formed from: which bodies, particles,
//! loads and gravity, so that generated code can cite the model's lines
//! beside each entry.
//!
//! A mass is cited where its motion depends on the entry's speeds (its
//! mass centre's velocity on both `u_r` and `u_s`, or its angular velocity
//! on both), which is where the sums over partial velocities give it a
//! term: tracing the terms themselves through the composite-body recursion
//! would cost more than the equations. A load or gravity is cited where its
//! generalized active force is not zero.

/// One contribution to the equations, by its index in the order given to
/// [`super::KanesMethod`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Source {
    /// A rigid body.
    Body(usize),
    /// A particle.
    Particle(usize),
    /// A load.
    Load(usize),
    /// Gravity.
    Gravity,
}

/// The sources of every entry of `M` (full, row-major) and of `f`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sources {
    /// `mass[r][s]`: what `M[r,s]` is formed from, in order.
    pub mass: Vec<Vec<Vec<Source>>>,
    /// `forcing[r]`: what `f[r]` is formed from, in order.
    pub forcing: Vec<Vec<Source>>,
}

/// Which speeds one mass moves with: per speed, whether its mass centre's
/// partial velocity, its partial angular velocity (none for a particle)
/// and its weight's generalized force are non-zero.
pub(super) struct Moving {
    pub source: Source,
    pub linear: Vec<bool>,
    pub angular: Vec<bool>,
    pub weighed: Vec<bool>,
}

impl Sources {
    /// The sources of `n` speeds' equations, from the masses and, per load,
    /// the rows where its generalized active force is not zero.
    pub(super) fn new(n: usize, masses: &[Moving], loads: &[Vec<bool>]) -> Sources {
        let mut mass = vec![vec![Vec::new(); n]; n];
        let mut forcing = vec![Vec::new(); n];
        for m in masses {
            let angular = |r: usize| m.angular.get(r).copied().unwrap_or(false);
            for r in 0..n {
                if m.linear[r] || angular(r) || m.weighed[r] {
                    forcing[r].push(m.source);
                }
                for (s, entry) in mass[r].iter_mut().enumerate() {
                    if (m.linear[r] && m.linear[s]) || (angular(r) && angular(s)) {
                        entry.push(m.source);
                    }
                }
            }
        }
        for (k, rows) in loads.iter().enumerate() {
            for (r, &loaded) in rows.iter().enumerate() {
                if loaded {
                    forcing[r].push(Source::Load(k));
                }
            }
        }
        for (r, entry) in forcing.iter_mut().enumerate() {
            if masses.iter().any(|m| m.weighed[r]) {
                entry.push(Source::Gravity);
            }
        }
        Sources { mass, forcing }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mass_is_cited_where_it_moves_with_both_speeds_and_a_load_where_it_acts() {
        // Two links of a chain: the first moves with u0 only, the second
        // with both; a torque acts on u1 alone; gravity weighs on both.
        let masses = [
            Moving {
                source: Source::Body(0),
                linear: vec![true, false],
                angular: vec![true, false],
                weighed: vec![true, false],
            },
            Moving {
                source: Source::Particle(0),
                linear: vec![true, true],
                angular: vec![],
                weighed: vec![true, true],
            },
        ];
        let s = Sources::new(2, &masses, &[vec![false, true]]);
        assert_eq!(s.mass[0][0], [Source::Body(0), Source::Particle(0)]);
        assert_eq!(s.mass[0][1], [Source::Particle(0)]);
        assert_eq!(s.mass[1][0], [Source::Particle(0)]);
        assert_eq!(s.forcing[0], [Source::Body(0), Source::Particle(0), Source::Gravity]);
        assert_eq!(s.forcing[1], [Source::Particle(0), Source::Load(0), Source::Gravity]);
    }
}
