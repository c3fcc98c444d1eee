//! Ligament-group preloads from static equilibrium of one body (seed eqs
//! 1.33-1.35, KNEE-SPEC Ligaments): the constant group forces that, added to
//! the spring forces, hold the body still against the other loads.
//!
//! The body's resultant force and moment are six equations; each group's
//! preload contributes one column (the wrench of a unit group preload, shared
//! over its elements as [`TissueSet::build`] shares it, and only through
//! elements that are taut, as the preload rule says). The least-squares
//! solution is taken; every group that comes out negative gets no preload and
//! the rest are solved again, until none is negative (the seed's rule, with all
//! negative groups dropped in one round).

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector, Vector3};

use super::kinematics::BodyStates;
use super::set::{Drive, ElementKind, TissueSet, unit_loads};
use crate::params::Body;

/// The preloads found.
#[derive(Debug, Clone, PartialEq)]
pub struct PreloadSolution {
    /// Preload of each requested group, N (0 for a dropped group).
    pub preloads: BTreeMap<String, f64>,
    /// Groups given no preload: negative in a solve, or with no taut element on the body.
    pub dropped: Vec<String>,
    /// Norm of the equilibrium residual left, N and N m together.
    pub residual: f64,
}

/// Why preloads could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreloadError {
    /// A requested group has no elements.
    #[error("no ligament group `{0}`")]
    UnknownGroup(String),
    /// The remaining columns are dependent, so the least-squares solution is not unique.
    #[error("the preload columns of {0:?} are not independent")]
    RankDeficient(Vec<String>),
}

/// The wrench (force, moment about N's origin) on `body` from a unit preload of each element group.
fn unit_wrench(set: &TissueSet, states: &BodyStates, body: Body, group: &str) -> Option<DVector<f64>> {
    let members: Vec<usize> = set
        .elements
        .iter()
        .enumerate()
        .filter(|(_, e)| matches!(&e.kind, ElementKind::Ligament { group: g, .. } if g == group))
        .map(|(i, _)| i)
        .collect();
    if members.is_empty() {
        return None;
    }
    let share = 1.0 / members.len() as f64;
    let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
    for i in members {
        let e = &set.elements[i];
        let ElementKind::Ligament { law, .. } = &e.kind else {
            continue;
        };
        let p = e.path.state(states);
        let w = law.taut_weight((p.length - law.slack_length) / law.slack_length);
        unit_loads(i, &e.path, &p, |l| {
            if l.body == body {
                let force = share * w * l.force;
                f += force;
                m += l.position.cross(&force);
            }
        });
    }
    Some(DVector::from_iterator(6, f.iter().chain(m.iter()).copied()))
}

/// Solves for the preloads of `groups` that hold `body` in equilibrium in
/// `states`, given the other loads on it (`external`: force and moment about
/// N's origin, e.g. its weight) besides the tissues' own forces under `drive`
/// (evaluated with `set` as built, so build it with zero preloads).
pub fn solve_preloads(
    set: &TissueSet,
    states: &BodyStates,
    drive: &Drive,
    body: Body,
    groups: &[&str],
    external: (Vector3<f64>, Vector3<f64>),
) -> Result<PreloadSolution, PreloadError> {
    let loads = set.evaluate(states, drive);
    let (f0, m0) = loads.resultant(body, states);
    let rhs = -DVector::from_iterator(6, (f0 + external.0).iter().chain((m0 + external.1).iter()).copied());
    let mut columns = Vec::new();
    let mut dropped = Vec::new();
    for g in groups {
        let c = unit_wrench(set, states, body, g).ok_or_else(|| PreloadError::UnknownGroup((*g).to_owned()))?;
        // A group with nothing taut on this body cannot help hold it.
        if c.norm() > 0.0 {
            columns.push(((*g).to_owned(), c));
        } else {
            dropped.push((*g).to_owned());
        }
    }
    let mut preloads: BTreeMap<String, f64> = groups.iter().map(|g| ((*g).to_owned(), 0.0)).collect();
    loop {
        if columns.is_empty() {
            return Ok(PreloadSolution {
                preloads,
                dropped,
                residual: rhs.norm(),
            });
        }
        let a = DMatrix::from_columns(&columns.iter().map(|(_, c)| c.clone()).collect::<Vec<_>>());
        let svd = a.clone().svd(true, true);
        let tol = 1e-10 * svd.singular_values.max();
        if svd.rank(tol) < columns.len() {
            return Err(PreloadError::RankDeficient(
                columns.iter().map(|(g, _)| g.clone()).collect(),
            ));
        }
        let Ok(x) = svd.solve(&rhs, tol) else {
            return Err(PreloadError::RankDeficient(
                columns.iter().map(|(g, _)| g.clone()).collect(),
            ));
        };
        if x.iter().all(|v| *v >= 0.0) {
            for ((g, _), v) in columns.iter().zip(x.iter()) {
                preloads.insert(g.clone(), *v);
            }
            let residual = (&a * &x - &rhs).norm();
            return Ok(PreloadSolution {
                preloads,
                dropped,
                residual,
            });
        }
        let (keep, neg): (Vec<_>, Vec<_>) = columns.into_iter().zip(x.iter()).partition(|(_, v)| **v >= 0.0);
        dropped.extend(neg.into_iter().map(|((g, _), _)| g));
        columns = keep.into_iter().map(|(c, _)| c).collect();
    }
}
