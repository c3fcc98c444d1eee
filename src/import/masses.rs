//! Bodies and particles: AUTOLEV gives a body's frame, mass centre, `MASS`
//! and `INERTIA` in separate statements; `.kane` in one line, written
//! once the last of them is read.

use super::expr::Scope;
use super::lexer::Pos;
use super::output::{Output, list, needs};
use super::target::K;
use std::collections::HashMap;

/// A body's parts, gathered from `BODIES`, `MASS` and `INERTIA`.
struct Body {
    name: String,
    pos: Pos,
    key: usize,
    mass: Option<(K, usize)>,
    inertia: Option<(Vec<K>, usize)>,
}

/// A particle, and its mass with the statement giving it.
struct Particle {
    name: String,
    pos: Pos,
    mass: Option<(K, usize)>,
}

/// The bodies and particles declared so far.
#[derive(Default)]
pub struct Masses {
    bodies: Vec<Body>,
    particles: Vec<Particle>,
    /// Bodies and particles by upper-case name, for MASS and INERTIA.
    body_index: HashMap<String, usize>,
    particle_index: HashMap<String, usize>,
}

impl Masses {
    /// Notes the body `upper` declared at `pos`, statement `key`.
    pub fn body(&mut self, upper: String, pos: Pos, key: usize) {
        self.body_index.insert(upper.clone(), self.bodies.len());
        self.bodies.push(Body {
            name: upper,
            pos,
            key,
            mass: None,
            inertia: None,
        });
    }

    /// Notes the particle `upper` declared at `pos`.
    pub fn particle(&mut self, upper: String, pos: Pos) {
        self.particle_index.insert(upper.clone(), self.particles.len());
        self.particles.push(Particle {
            name: upper,
            pos,
            mass: None,
        });
    }

    /// Gives the body or particle `upper` the mass `m` at statement `k`;
    /// false if it is neither.
    pub fn set_mass(&mut self, upper: &str, m: K, k: usize) -> bool {
        if let Some(&b) = self.body_index.get(upper) {
            self.bodies[b].mass = Some((m, k));
        } else if let Some(&p) = self.particle_index.get(upper) {
            self.particles[p].mass = Some((m, k));
        } else {
            return false;
        }
        true
    }

    /// Gives the body `upper` its central inertia at statement `k`; false
    /// if it is not a body.
    pub fn set_inertia(&mut self, upper: &str, entries: Vec<K>, k: usize) -> bool {
        match self.body_index.get(upper) {
            Some(&b) => self.bodies[b].inertia = Some((entries, k)),
            None => return false,
        }
        true
    }

    /// Writes each body and particle where its last part was given.
    pub fn finish(self, out: &mut Output, s: &Scope) {
        for b in self.bodies {
            let f = s.names.kane(&b.name).expect("declared");
            let Some((m, mk)) = b.mass else {
                out.warn(b.pos, format!("not translated: body `{f}` has no MASS"));
                continue;
            };
            let (inertia, ik) = b.inertia.unwrap_or_else(|| (vec![K::Num("0".into()); 3], b.key));
            let mut used = needs(&[&m]);
            used.extend(needs(&inertia.iter().collect::<Vec<_>>()));
            used.extend([f.clone(), format!("{f}o")]);
            out.put(
                mk.max(ik),
                format!("body {f} frame {f} center {f}o mass {m} inertia ({})", list(&inertia)),
                Vec::new(),
                used,
            );
        }
        for Particle { name, pos, mass } in self.particles {
            let p = s.names.kane(&name).expect("declared");
            match mass {
                Some((m, k)) => {
                    let mut used = needs(&[&m]);
                    used.push(p.clone());
                    out.put(k, format!("particle {p} mass {m}"), Vec::new(), used);
                }
                None => out.warn(pos, format!("not translated: particle `{p}` has no MASS")),
            }
        }
    }
}
