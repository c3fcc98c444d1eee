//! The calibration file (`data/calibration/*.toml`): which ligament
//! reference strains a calibration may move and how far, and the targets a
//! sweep of rest states is scored against, each with its source.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::check::Checker;
use super::error::{Invalid, KeyPath};
use super::load::Validate;
use super::tissues::StrainPose;

/// A calibration of a tissue file's reference strains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationFile {
    /// The pose the ranges are strains at; the tissue file must measure its
    /// strains at the same pose.
    pub strain_pose: StrainPose,
    /// The rest states each candidate is scored on.
    pub sweep: Sweep,
    /// The search's budget.
    pub search: Search,
    /// What may move.
    pub parameter: Vec<Parameter>,
    /// What is wanted.
    pub target: Vec<Target>,
}

/// The flexions of the sweep, degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// The first flexion.
    pub from_deg: f64,
    /// The last flexion.
    pub to_deg: f64,
    /// The step.
    pub step_deg: f64,
}

/// How long the search may go on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Search {
    /// The most Nelder–Mead iterations (each one to n + 2 sweeps).
    pub max_iterations: usize,
    /// The first simplex's edge, as a fraction of each parameter's range.
    pub initial_step: f64,
}

/// One free parameter: the mean reference strain of a set of bundles,
/// moved together (each element of each bundle by the same amount).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// A unique name.
    pub name: String,
    /// The tissue file's bundles it moves.
    pub bundles: Vec<String>,
    /// The lowest and highest strain each bundle's own `reference_strain`
    /// may take.
    #[serde(deserialize_with = "super::vector::exact")]
    pub range: [f64; 2],
    /// Where the range comes from.
    pub source: String,
}

/// One wanted property of the sweep: a column of its table, read one way,
/// inside a range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// A unique name.
    pub name: String,
    /// A column of the statics table (`lig_ACL_bw`), or a prefix ending in
    /// `*` (`strain_*`) for the largest of the columns it matches.
    pub column: String,
    /// The value at this flexion, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_deg: Option<f64>,
    /// The largest (`max`) or smallest (`min`) value over the sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub over: Option<Extreme>,
    /// The value at the second flexion less the value at the first, degrees.
    #[serde(
        default,
        deserialize_with = "super::vector::exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub change_deg: Option<[f64; 2]>,
    /// The range wanted.
    #[serde(deserialize_with = "super::vector::exact")]
    pub range: [f64; 2],
    /// Where the range comes from.
    pub source: String,
}

/// Which extreme over a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extreme {
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
}

fn check_range(c: &mut Checker, key: KeyPath, [lo, hi]: [f64; 2]) {
    if c.finite(key.index(0), lo) && c.finite(key.index(1), hi) && lo >= hi {
        c.fail(key, format!("the lowest, {lo}, must be below the highest, {hi}"));
    }
}

impl Validate for CalibrationFile {
    fn validate(&self) -> Vec<Invalid> {
        let mut c = Checker::default();
        let root = KeyPath::root();
        let s = root.key("sweep");
        c.within(s.key("from_deg"), self.sweep.from_deg, 0.0, 150.0);
        c.within(s.key("to_deg"), self.sweep.to_deg, 0.0, 150.0);
        c.positive(s.key("step_deg"), self.sweep.step_deg);
        let search = root.key("search");
        if self.search.max_iterations == 0 {
            c.fail(search.key("max_iterations"), "must be at least 1");
        }
        c.within(search.key("initial_step"), self.search.initial_step, 1e-6, 1.0);
        if self.parameter.is_empty() {
            c.fail(root.key("parameter"), "needs at least one parameter");
        }
        let mut names = BTreeSet::new();
        let mut bundles = BTreeSet::new();
        for (i, p) in self.parameter.iter().enumerate() {
            let k = root.key("parameter").index(i);
            if !names.insert(p.name.as_str()) {
                c.fail(k.key("name"), format!("`{}` is defined twice", p.name));
            }
            if p.bundles.is_empty() {
                c.fail(k.key("bundles"), "needs at least one bundle");
            }
            for (j, b) in p.bundles.iter().enumerate() {
                if !bundles.insert(b.as_str()) {
                    c.fail(
                        k.key("bundles").index(j),
                        format!("`{b}` is moved by another parameter too"),
                    );
                }
            }
            check_range(&mut c, k.key("range"), p.range);
            c.within(k.key("range").index(0), p.range[0], -0.5, 0.5);
            c.within(k.key("range").index(1), p.range[1], -0.5, 0.5);
        }
        let mut names = BTreeSet::new();
        for (i, t) in self.target.iter().enumerate() {
            let k = root.key("target").index(i);
            if !names.insert(t.name.as_str()) {
                c.fail(k.key("name"), format!("`{}` is defined twice", t.name));
            }
            let ways = [t.at_deg.is_some(), t.over.is_some(), t.change_deg.is_some()];
            if ways.iter().filter(|w| **w).count() != 1 {
                c.fail(k.clone(), "needs exactly one of `at_deg`, `over` and `change_deg`");
            }
            if t.column.trim_end_matches('*').is_empty() {
                c.fail(k.key("column"), "names no column");
            }
            // A flexion the sweep cannot reach has no value to score.
            if let Some(at) = t.at_deg {
                c.within(k.key("at_deg"), at, 0.0, 150.0);
            }
            for (j, at) in t.change_deg.iter().flatten().enumerate() {
                c.within(k.key("change_deg").index(j), *at, 0.0, 150.0);
            }
            check_range(&mut c, k.key("range"), t.range);
        }
        c.errors
    }
}
