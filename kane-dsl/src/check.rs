//! Name resolution, loop unrolling and type checks: from statements to a
//! [`Model`].

use crate::ast::{self, BinOp, Clause, Index, Name};
use crate::diag::Diagnostic;
use crate::limits::{MAX_ERRORS, MAX_FAMILY, MAX_ITERATIONS, MAX_NODES};
use crate::model::*;
use crate::source::{FileId, Span};
use crate::suggest::closest;
use std::collections::{HashMap, HashSet};

mod configuration;
mod differentiated;
mod dims;
mod expr;
mod finish;
mod loop_vars;
mod stmt;

/// What a name denotes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Entity {
    Constant(usize),
    Coordinate(usize),
    Speed(usize),
    Input(usize),
    External(usize),
    Frame(usize),
    Point(usize),
    Body(usize),
    /// An intermediate variable (`let`).
    Let(usize),
    /// A constraint's multiplier or an output: reported, not referenced.
    Reported,
    /// A definition that had errors: uses of it are not reported again.
    Poisoned,
}

impl Entity {
    fn describe(self) -> &'static str {
        match self {
            Entity::Constant(_) => "constant",
            Entity::Coordinate(_) => "coordinate",
            Entity::Speed(_) => "speed",
            Entity::Input(_) => "input",
            Entity::External(_) => "external function",
            Entity::Frame(_) => "frame",
            Entity::Point(_) => "point",
            Entity::Body(_) => "body",
            Entity::Let(_) => "intermediate variable",
            Entity::Reported => "multiplier or output",
            Entity::Poisoned => "broken definition",
        }
    }
}

/// `a constant`, `an input`.
fn article(what: &str) -> String {
    let an = what.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {what}", if an { "an" } else { "a" })
}

/// What a reserved name means, and another to choose: AUTOLEV users name
/// speeds `omega` and `alpha`, which are functions here.
fn reserved_help(name: &str) -> String {
    let what = match name {
        "pi" => "the number π",
        "t" => "the time",
        "omega" => "a frame's angular velocity, `omega(A)`",
        "alpha" => "a frame's angular acceleration, `alpha(A)`",
        _ => "a built-in function",
    };
    format!("`{name}` is {what}; choose another name, such as `{name}1`")
}

/// Names the language gives meaning to; they cannot be redefined.
const RESERVED: &[&str] = &[
    "pi",
    "t",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "exp",
    "ln",
    "sqrt",
    "abs",
    "sign",
    "dot",
    "cross",
    "mag",
    "unit",
    "pos",
    "vel",
    "acc",
    "omega",
    "alpha",
    "dt",
    "ke",
    "pe",
    "momentum",
    "angular_momentum",
];

/// Names that generated Rust cannot spell, not even as raw identifiers
/// (`r#self` is not one): `kane gen` would fail on them without a place.
const NOT_RUST: &[&str] = &["self", "Self", "super", "crate", "_"];

/// Comparisons of names that "did you mean" may make in a whole model:
/// a file of many unknown names among many names would otherwise take
/// their product. Past it, errors come without the hint.
const MAX_HINT_COMPARISONS: usize = 2_000_000;

struct Def {
    entity: Entity,
    span: Span,
    used: bool,
}

pub(crate) struct Checker {
    root: FileId,
    model: Model,
    names: HashMap<String, Def>,
    order: Vec<String>,
    loop_vars: loop_vars::LoopVars,
    /// Whether `q'` may appear (kinematics only).
    allow_rates: bool,
    diags: Vec<Diagnostic>,
    model_name: Option<(String, Span)>,
    /// Expression nodes and declared names so far, for [`MAX_NODES`].
    nodes: u64,
    /// Loop iterations so far, for [`MAX_ITERATIONS`].
    iterations: u64,
    /// Set when a limit is reached: checking stops there.
    exhausted: bool,
    /// Spans already reported as not whole numbers (a loop repeats them).
    not_integer: HashSet<Span>,
    /// What has been reported, to say it once.
    reported: HashSet<(&'static str, Span, String)>,
    /// What is left of [`MAX_HINT_COMPARISONS`].
    hint_comparisons: usize,
    /// What the checks need to know of each intermediate variable.
    lets: Vec<expr::LetFacts>,
    /// The names that `let` statements define, with where, so that a use
    /// before the definition says so.
    later_lets: HashMap<String, Span>,
    /// Where energy and momentum cannot be used (they are formed from what
    /// is being checked), as a phrase: "a mass".
    whole_forbidden: Option<&'static str>,
    /// The dimensions of what has a unit.
    dims: dims::Dims,
    /// A coordinate or speed was refused (a reserved name, a duplicate), so
    /// the counts the kinematics check compares are not the ones written.
    states_refused: bool,
    /// The first coordinate or speed written `Q{2}`, a family of one, with
    /// its number: AUTOLEV's `Q{2}` declares `Q1` and `Q2`.
    family_of_one: Option<(String, i64)>,
}

/// The plain names that `let` statements define, loops included (an
/// indexed name depends on its loop and is left out), with the first
/// definition of each.
fn let_names(stmts: &[ast::Stmt]) -> HashMap<String, Span> {
    let mut out = HashMap::new();
    // Pre-order with an explicit stack: loops nest up to the nesting limit.
    let mut todo: Vec<&ast::Stmt> = stmts.iter().rev().collect();
    while let Some(s) = todo.pop() {
        match &s.kind {
            ast::StmtKind::Let(n, _) if n.index.is_none() => {
                out.entry(n.base.text.clone()).or_insert(n.span);
            }
            ast::StmtKind::For { body, .. } => todo.extend(body.iter().rev()),
            _ => {}
        }
    }
    out
}

/// Checks the statements of a model (includes already spliced in).
pub fn check(root: FileId, default_name: &str, stmts: &[ast::Stmt]) -> (Model, Vec<Diagnostic>) {
    let mut c = Checker {
        root,
        model: Model::default(),
        names: HashMap::new(),
        order: Vec::new(),
        loop_vars: loop_vars::LoopVars::default(),
        allow_rates: false,
        diags: Vec::new(),
        model_name: None,
        nodes: 0,
        iterations: 0,
        exhausted: false,
        not_integer: HashSet::new(),
        reported: HashSet::new(),
        hint_comparisons: MAX_HINT_COMPARISONS,
        states_refused: false,
        family_of_one: None,
        lets: Vec::new(),
        later_lets: let_names(stmts),
        whole_forbidden: None,
        dims: dims::Dims::default(),
    };
    for s in stmts {
        c.statement(s);
    }
    c.finish(default_name);
    (c.model, c.diags)
}

impl Checker {
    /// Records an error once (a loop repeats its body's), and stops the
    /// check after [`MAX_ERRORS`] of them.
    fn error(&mut self, d: Diagnostic) {
        if self.reported.insert((d.code, d.primary.0, d.message.clone())) {
            self.diags.push(d);
        }
        if self.diags.len() >= MAX_ERRORS {
            self.exhausted = true;
        }
    }

    /// Counts `n` nodes (expression nodes or declared names) against
    /// [`MAX_NODES`]; false, once reported at `at`, when the limit is passed.
    fn spend_nodes(&mut self, n: u64, at: Span) -> bool {
        self.nodes += n;
        let within = self.nodes <= MAX_NODES;
        self.within_budget(within, || {
            Diagnostic::error(
                "too-large",
                at,
                format!("the model has more than {MAX_NODES} expression nodes and names"),
            )
            .label("the limit is reached here")
            .help("loops repeat their statements once per iteration; shorten the expressions or the loops")
        })
    }

    fn spend_node(&mut self, at: Span) -> bool {
        self.spend_nodes(1, at)
    }

    /// Counts one loop iteration against [`MAX_ITERATIONS`], all loops
    /// together; false, once reported at `at`, when the limit is passed.
    fn spend_iteration(&mut self, at: Span) -> bool {
        self.iterations += 1;
        let within = self.iterations <= MAX_ITERATIONS;
        self.within_budget(within, || {
            Diagnostic::error(
                "too-many-iterations",
                at,
                format!("the loops run more than {MAX_ITERATIONS} iterations in total"),
            )
            .label("the limit is reached in this loop")
            .help("every iteration of every loop counts, those of nested loops too")
        })
    }

    /// False from the first budget passed on: that one is reported, once,
    /// and the check stops growing the model.
    fn within_budget(&mut self, within: bool, report: impl FnOnce() -> Diagnostic) -> bool {
        if self.exhausted {
            return false;
        }
        if !within {
            self.exhausted = true;
            self.error(report());
        }
        within
    }

    /// Marks a name whose definition failed, so that its uses are quiet.
    fn poison(&mut self, name: &str, span: Span) {
        if !self.names.contains_key(name) && !RESERVED.contains(&name) {
            self.define(name, span, Entity::Poisoned);
        }
    }

    /// Registers a definition, reporting a duplicate against the first.
    fn define(&mut self, name: &str, span: Span, entity: Entity) -> bool {
        if RESERVED.contains(&name) {
            self.error(
                Diagnostic::error("reserved-name", span, format!("`{name}` is a built-in name"))
                    .label("cannot be redefined")
                    .help(reserved_help(name)),
            );
            return false;
        }
        if NOT_RUST.contains(&name) {
            self.error(
                Diagnostic::error("reserved-name", span, format!("`{name}` cannot be a name"))
                    .label("generated Rust code cannot use it")
                    .help("choose another name"),
            );
            return false;
        }
        if let Some(prev) = self.names.get(name) {
            let what = prev.entity.describe();
            let prev_span = prev.span;
            self.error(
                Diagnostic::error("duplicate", span, format!("`{name}` is defined twice"))
                    .label("defined again here")
                    .also(prev_span, format!("first defined here, as {}", article(what))),
            );
            return false;
        }
        self.names.insert(
            name.to_owned(),
            Def {
                entity,
                span,
                used: false,
            },
        );
        self.order.push(name.to_owned());
        true
    }

    /// Evaluates an integer expression (indices and loop bounds).
    fn integer(&mut self, e: &ast::Expr) -> Option<i64> {
        use ast::ExprKind as K;
        let v = match &e.kind {
            K::Num(s) => s.parse::<i64>().ok(),
            K::Name(n) if n.index.is_none() => self.loop_vars.get(&n.base.text),
            K::Neg(a) => self.integer(a)?.checked_neg(),
            K::Chain(first, rest) => {
                let mut acc = Some(self.integer(first)?);
                for (op, x) in rest {
                    let (a, b) = (acc?, self.integer(x)?);
                    acc = match op {
                        BinOp::Add => a.checked_add(b),
                        BinOp::Sub => a.checked_sub(b),
                        BinOp::Mul => a.checked_mul(b),
                        BinOp::Div => (b != 0 && a % b == 0).then(|| a / b),
                    };
                }
                acc
            }
            K::Pow(a, b) => {
                let (a, b) = (self.integer(a)?, self.integer(b)?);
                u32::try_from(b).ok().and_then(|b| a.checked_pow(b))
            }
            _ => None,
        };
        if v.is_none() && self.not_integer.insert(e.span) {
            self.error(
                Diagnostic::error("not-integer", e.span, "expected a whole number")
                    .label("indices and loop bounds are whole numbers")
                    .help("use integer literals, loop variables and + - * (and exact /)"),
            );
        }
        v
    }

    /// The concrete name of a reference: `A{i-1}` with `i = 3` is `A2`.
    fn concrete(&mut self, n: &Name) -> Option<String> {
        match &n.index {
            None => Some(n.base.text.clone()),
            Some(Index::One(e)) => {
                let i = self.integer(e)?;
                if i < 0 {
                    self.error(
                        Diagnostic::error("bad-range", n.span, format!("the index {i} is negative"))
                            .label("indices are 0 or more")
                            .help("start the loop or family at 0 or 1"),
                    );
                    return None;
                }
                Some(format!("{}{i}", n.base.text))
            }
            Some(Index::Range(..)) => {
                self.error(
                    Diagnostic::error("range-in-reference", n.span, "a range names a family, not one item")
                        .label("a range is only allowed where items are declared")
                        .help(format!("refer to one item, such as `{}{{1}}`", n.base.text)),
                );
                None
            }
        }
    }

    /// The name a statement defines, `what` (a point, a frame, ...): one
    /// item with its own definition, so a range is refused with the loop
    /// that defines a family of them.
    fn defined(&mut self, n: &Name, what: &str) -> Option<String> {
        if let Some(Index::Range(..)) = &n.index {
            let base = &n.base.text;
            self.error(
                Diagnostic::error(
                    "range-in-definition",
                    n.span,
                    format!("a {what} is defined one at a time"),
                )
                .label("a range declares a family only in `constant`, `coordinate`, `speed` and `input`")
                .help(format!(
                    "define the family in a loop: `for i in FIRST:LAST`, then `{what} {base}{{i}} = ...`, then `end`"
                )),
            );
            return None;
        }
        self.concrete(n)
    }

    /// The names a declaration introduces: one, or a whole family.
    fn declared(&mut self, n: &Name) -> Vec<(String, Span)> {
        match &n.index {
            Some(Index::Range(a, b)) => {
                let (Some(a), Some(b)) = (self.integer(a), self.integer(b)) else {
                    return Vec::new();
                };
                self.family(n, a, b)
            }
            _ => self.concrete(n).map(|s| (s, n.span)).into_iter().collect(),
        }
    }

    fn family(&mut self, n: &Name, a: i64, b: i64) -> Vec<(String, Span)> {
        if a < 0 || b < a || b - a >= MAX_FAMILY {
            let why = if a < 0 {
                "starts below 0"
            } else if b < a {
                "is empty"
            } else {
                "is too long"
            };
            self.error(
                Diagnostic::error("bad-range", n.span, format!("the range {a}:{b} {why}"))
                    .label("here")
                    .help(format!(
                        "a family has 1 to {MAX_FAMILY} members, first:last with first <= last"
                    )),
            );
            return Vec::new();
        }
        if !self.spend_nodes((b - a + 1) as u64, n.span) {
            return Vec::new();
        }
        (a..=b).map(|i| (format!("{}{i}", n.base.text), n.span)).collect()
    }

    /// Looks a name up, marking it used; reports unknown names.
    fn lookup(&mut self, name: &str, span: Span) -> Option<Entity> {
        if let Some(d) = self.names.get_mut(name) {
            d.used = true;
            return (d.entity != Entity::Poisoned).then_some(d.entity);
        }
        let message = format!("unknown name `{name}`");
        // A loop repeats its lookups: the hints below are worked out once per place.
        if self.reported.contains(&("unknown-name", span, message.clone())) {
            return None;
        }
        let mut d = Diagnostic::error("unknown-name", span, message).label("not defined");
        if let Some(&later) = self.later_lets.get(name) {
            self.error(
                d.label("used before its definition")
                    .also(later, "defined here: a `let` can use only what comes before it")
                    .help("an intermediate variable is defined before the lines that use it: move the `let` up"),
            );
            return None;
        }
        if let Some(hint) = self.family_hint(name) {
            self.error(d.help(hint));
            return None;
        }
        let known = self.order.iter().map(String::as_str).chain(RESERVED.iter().copied());
        let count = self.order.len() + RESERVED.len();
        let affordable = count <= self.hint_comparisons;
        self.hint_comparisons = self.hint_comparisons.saturating_sub(count);
        if let Some(s) = affordable.then(|| closest(name, known)).flatten() {
            d = d.help(format!("did you mean `{s}`?"));
        } else {
            d = d.help("names must be declared before they are used");
        }
        self.error(d);
        None
    }

    /// For an unknown `Q1` beside a declared `Q2`: `Q{2}` declares one name,
    /// where AUTOLEV's `Q{2}` declares `Q1` and `Q2`.
    fn family_hint(&self, name: &str) -> Option<String> {
        let base = name.trim_end_matches(|c: char| c.is_ascii_digit());
        let wanted: u64 = name[base.len()..].parse().ok()?;
        if base.is_empty() {
            return None;
        }
        let last = self
            .order
            .iter()
            .filter_map(|n| n.strip_prefix(base)?.parse::<u64>().ok())
            .filter(|k| *k > wanted)
            .max()?;
        Some(format!(
            "`{base}{last}` is declared but not `{name}`: `{base}{{{last}}}` declares only `{base}{last}`; `{base}{{1:{last}}}` declares `{base}1` to `{base}{last}` (AUTOLEV's `{base}{{{last}}}`)"
        ))
    }

    fn mismatch(&mut self, span: Span, expected: &str, name: &str, found: Entity) {
        let def_span = self.names.get(name).map(|d| d.span);
        let mut d = Diagnostic::error(
            "wrong-kind",
            span,
            format!("expected {expected}, found {} `{name}`", found.describe()),
        )
        .label(format!("this is {}", article(found.describe())));
        if let Some(s) = def_span {
            d = d.also(s, format!("`{name}` is defined here"));
        }
        if let (Entity::Point(_), "a frame") = (found, expected) {
            d = d.help("frames orient things; points locate them");
        }
        self.error(d);
    }

    fn frame_ref(&mut self, n: &Name) -> Option<FrameRef> {
        let name = self.concrete(n)?;
        match self.lookup(&name, n.span)? {
            Entity::Frame(f) => Some(f),
            Entity::Body(b) => Some(self.model.bodies[b].frame),
            other => {
                self.mismatch(n.span, "a frame", &name, other);
                None
            }
        }
    }

    fn point_ref(&mut self, n: &Name) -> Option<PointRef> {
        let name = self.concrete(n)?;
        match self.lookup(&name, n.span)? {
            Entity::Point(p) => Some(p),
            other => {
                self.mismatch(n.span, "a point", &name, other);
                None
            }
        }
    }

    fn state_ref(&mut self, n: &Name) -> Option<State> {
        let name = self.concrete(n)?;
        match self.lookup(&name, n.span)? {
            Entity::Coordinate(i) => Some(State::Coordinate(i)),
            Entity::Speed(i) => Some(State::Speed(i)),
            other => {
                self.mismatch(n.span, "a coordinate or speed", &name, other);
                None
            }
        }
    }

    /// Splits `key value` clauses into the expected keys; reports unknown,
    /// repeated and missing ones.
    fn clauses<'c>(
        &mut self,
        what: &str,
        at: Span,
        clauses: &'c [Clause],
        required: &[&str],
        optional: &[&str],
    ) -> Option<HashMap<&'c str, &'c ast::Expr>> {
        let mut out = HashMap::new();
        let mut ok = true;
        let mut firsts: HashMap<&str, Span> = HashMap::new();
        for c in clauses {
            let key = c.key.text.as_str();
            if !required.contains(&key) && !optional.contains(&key) {
                let all = required.iter().chain(optional).copied();
                let mut d = Diagnostic::error("unknown-clause", c.key.span, format!("a {what} has no `{key}`"))
                    .label("unknown clause");
                d = match closest(key, all) {
                    Some(s) => d.help(format!("did you mean `{s}`?")),
                    None => d.help(format!(
                        "a {what} takes {}",
                        required.iter().chain(optional).copied().collect::<Vec<_>>().join(", ")
                    )),
                };
                self.error(d);
                ok = false;
            } else if let Some(first) = firsts.get(key) {
                let first = *first;
                self.error(
                    Diagnostic::error("duplicate", c.key.span, format!("`{key}` is given twice"))
                        .label("again here")
                        .also(first, "first here"),
                );
                ok = false;
            } else {
                firsts.insert(key, c.key.span);
                out.insert(key, &c.value);
            }
        }
        for r in required {
            if !out.contains_key(r) && ok {
                self.error(
                    Diagnostic::error("missing-clause", at, format!("this {what} has no `{r}`"))
                        .label(format!("needs `{r} ...`"))
                        .help(format!("a {what} takes {}", required.join(", "))),
                );
                ok = false;
            }
        }
        ok.then_some(out)
    }
}
