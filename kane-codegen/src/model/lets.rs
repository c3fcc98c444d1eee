//! Intermediate variables (`let`): each is lowered once and shared by every
//! use, and its value is named in the listing and in generated code.

use super::Builder;
use super::lower::Value;
use crate::expr::Expr;
use kane_dsl::Diagnostic;
use kane_dsl::model::{self as m, ExprKind};
use std::cell::RefCell;

/// The model's intermediate variables and, once used, their values.
pub(super) struct Lets {
    /// Each one's checked value.
    values: Vec<m::Expr>,
    /// The earlier lets each one uses directly.
    uses: Vec<Vec<usize>>,
    /// Each one's value, lowered on first use.
    lowered: RefCell<Vec<Option<Value>>>,
}

/// The lets that `e` uses directly.
fn uses(e: &m::Expr) -> Vec<usize> {
    let mut out = Vec::new();
    let mut todo = vec![e];
    while let Some(x) = todo.pop() {
        match &x.kind {
            ExprKind::Let(i) => out.push(*i),
            ExprKind::Neg(a)
            | ExprKind::Mag(a)
            | ExprKind::Unit(a)
            | ExprKind::Dt(a, _)
            | ExprKind::Dimensioned(a, _) => todo.push(a),
            ExprKind::Chain(a, rest) => {
                todo.push(a);
                todo.extend(rest.iter().map(|(_, x)| x));
            }
            ExprKind::Pow(a, b) | ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => todo.extend([&**a, &**b]),
            ExprKind::Builtin(_, xs) | ExprKind::External(_, xs) => todo.extend(xs),
            _ => {}
        }
    }
    out
}

impl Lets {
    pub(super) fn new(model: &m::Model) -> Lets {
        Lets {
            values: model.lets.iter().map(|l| l.value.clone()).collect(),
            uses: model.lets.iter().map(|l| uses(&l.value)).collect(),
            lowered: RefCell::new(vec![None; model.lets.len()]),
        }
    }

    /// Forgets the values lowered so far. Before the speeds are solved
    /// from general speed definitions, a velocity is in terms of the
    /// coordinates' rates; a let lowered then must be lowered again after.
    pub(super) fn forget(&self) {
        self.lowered.borrow_mut().fill(None);
    }

    /// `i` and every let it needs, directly or not, earliest first.
    fn needed(&self, i: usize) -> Vec<usize> {
        let mut seen = vec![false; self.values.len()];
        let mut todo = vec![i];
        while let Some(j) = todo.pop() {
            if !std::mem::replace(&mut seen[j], true) {
                todo.extend(&self.uses[j]);
            }
        }
        (0..=i).filter(|&j| seen[j]).collect()
    }

    fn get(&self, i: usize) -> Option<Value> {
        self.lowered.borrow()[i].clone()
    }
}

impl Builder {
    /// The value of let `i`, lowered once. The lets it needs are lowered
    /// first, earliest first, so that lowering one never recurses into
    /// another: a chain of thousands of lets would take as many levels of
    /// stack.
    pub(super) fn let_value(&self, i: usize) -> Result<Value, Box<Diagnostic>> {
        if let Some(v) = self.lets.get(i) {
            return Ok(v);
        }
        for j in self.lets.needed(i) {
            if self.lets.get(j).is_none() {
                let v = self.value(&self.lets.values[j])?;
                self.lets.lowered.borrow_mut()[j] = Some(v);
            }
        }
        Ok(self.lets.get(i).expect("lowered above"))
    }

    /// Every let's value by name, for the listing and generated code: a
    /// scalar as `z`, a vector's components in the frames it was written
    /// in as `r[A.x]`.
    pub(super) fn let_labels(&self, model: &m::Model) -> Result<Vec<(Expr, String)>, Box<Diagnostic>> {
        let mut out = Vec::new();
        for (i, l) in model.lets.iter().enumerate() {
            match self.let_value(i)? {
                Value::Scalar(x) => out.push((x, l.name.clone())),
                Value::Vector(v) => {
                    for (f, c) in v.terms() {
                        let frame = self.system.frame_name(*f);
                        for (k, x) in c.iter().enumerate() {
                            if !x.is_zero() {
                                out.push((*x, format!("{}[{frame}.{}]", l.name, ["x", "y", "z"][k])));
                            }
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}
