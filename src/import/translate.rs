//! AUTOLEV statements as `.kane` statements.
//!
//! The file is read in order, as AUTOLEV runs it: intermediates take the
//! value they have where they are used, and a statement that cannot be
//! translated becomes a `# not translated:` comment and a warning at its
//! place. What `.kane` states in one line and AUTOLEV in several (a body's
//! frame, centre, mass and inertia; a constant and its `INPUT` value) is
//! gathered first and written once.

use super::Located;
use super::constraints::Constraints;
use super::expr::{Rates, Scope, what};
use super::frames::Frames;
use super::kinematics::{Equation, Var, plan};
use super::lexer::{Pos, Tok, Token};
use super::masses::Masses;
use super::names::Role;
use super::output::{Output, needs};
use super::parser::{Cursor, Expr, Kind, Lhs, Stmt};
use super::points::Points;
use super::target::K;
use kane_dsl::limits::MAX_NODES;
use std::collections::HashMap;

/// The `.kane` text and what was not translated.
pub struct Translation {
    /// The `.kane` model.
    pub text: String,
    /// One warning for each statement (or part) not translated.
    pub warnings: Vec<Located>,
}

/// AUTOLEV's simulation settings, which a `.kane` model has no place for.
const SETTINGS: &[&str] = &["TFINAL", "TINITIAL", "INTEGSTP", "PRINTINT", "ABSERR", "RELERR"];

/// AUTOLEV's algebra commands: `.kane` forms and solves its equations
/// itself and has none.
const ALGEBRA: &[&str] = &[
    "EXPAND", "FACTOR", "SOLVE", "ARRANGE", "EXPLICIT", "RHS", "EVALUATE", "REPLACE", "TAYLOR", "COEF", "EXCLUDE",
    "INCLUDE", "ZEE_NOT", "SIMPLIFY", "AUTOZ", "AUTORHS", "AUTOEPS", "FR", "FRSTAR",
];

/// One `NAME = value [UNIT]` of `MASS` or `INPUT`.
struct Setting {
    name: String,
    pos: Pos,
    value: Expr,
    unit: Option<String>,
}

#[derive(Default)]
struct Translator {
    s: Scope,
    out: Output,
    frames: Frames,
    points: Points,
    masses: Masses,
    constraints: Constraints,
    /// `INPUT` values by upper-case name, for the declarations.
    inputs: HashMap<String, Setting>,
    /// The coordinates and speeds in declaration order.
    coordinates: Vec<String>,
    speeds: Vec<String>,
    /// Each `kinematics q' = u` item, with `q`, `u` and the AUTOLEV text
    /// it translates (none for a speed made for a rate).
    pairs: Vec<(usize, String, String, Option<String>)>,
    /// Whether some kinematical equation is more than `q' = u`.
    general_kinematics: bool,
}

/// Translates the statements of a file whose model is `model`; the first
/// command whose arguments do not read is the error.
pub fn translate(model: &str, source: &str, stmts: &[Stmt]) -> Result<Translation, Located> {
    let mut t = Translator::default();
    t.s.plan = plan(stmts);
    for st in stmts {
        if let Kind::Command(w, toks) = &st.kind
            && (w == "INPUT" || w == "INPUTS")
            && let Ok(list) = settings(toks, st.pos)
        {
            for s in list {
                t.inputs.insert(s.name.to_ascii_uppercase(), s);
            }
        }
    }
    for (k, st) in stmts.iter().enumerate() {
        let before = t.out.items.len();
        let done = match &st.kind {
            Kind::Blank => {
                t.out.line(k, String::new());
                Ok(())
            }
            Kind::Comment(c) => {
                t.out.line(k, format!("#{c}"));
                Ok(())
            }
            Kind::Command(word, toks) => t.command(k, st, word, toks),
            Kind::Assign(lhs, rhs) => t.assign(k, st, lhs, rhs),
        };
        match done {
            Err(e) if e.syntax => return Err(e),
            Err(e) => t.out.not_translated(k, &st.text, e),
            Ok(()) => {}
        }
        if let Some(c) = &st.comment {
            match t.out.items[before..].iter_mut().find(|i| !i.lines.is_empty()) {
                Some(i) => i.lines[0].push_str(&format!("  #{c}")),
                None => t.out.line(k, format!("#{c}")),
            }
        }
    }
    t.finish();
    let header = format!("# Translated from {source} by `kane import`.\nmodel {model}\n");
    let (text, warnings) = t.out.finish(header);
    Ok(Translation { text, warnings })
}

/// The `NAME = value [UNIT], ...` of `MASS` and `INPUT`.
fn settings(toks: &[Token], pos: Pos) -> Result<Vec<Setting>, Located> {
    let mut c = Cursor::args(toks, pos);
    let mut out = Vec::new();
    loop {
        let (name, pos) = c.name()?;
        c.expect('=')?;
        let value = c.expr()?;
        let unit = c.maybe_name().map(|(u, _)| u);
        out.push(Setting { name, pos, value, unit });
        if !c.eat(',') {
            break;
        }
    }
    c.finish()?;
    Ok(out)
}

impl Translator {
    fn expr(&self, e: &Expr) -> Result<K, Located> {
        self.s.expr(e, Rates::Replaced)
    }

    fn declare(&mut self, name: &str, kane: Option<&str>, role: Role, pos: Pos) -> Result<String, Located> {
        if self.s.names.count() as u64 >= MAX_NODES {
            return Err(Located::syntax(
                pos,
                format!("more than {MAX_NODES} names, more than `.kane` reads"),
            ));
        }
        self.s
            .names
            .declare(name, kane, role)
            .map_err(|r| Located::new(pos, format!("`{name}` is declared already, as a {}", what(r))))
    }

    fn command(&mut self, k: usize, st: &Stmt, word: &str, toks: &[Token]) -> Result<(), Located> {
        let args = || {
            let mut c = Cursor::args(toks, st.pos);
            c.expect('(')?;
            let a = c.list(')')?;
            c.finish()?;
            Ok::<_, Located>(a)
        };
        match word {
            "NEWTONIAN" => self.newtonian(k, toks, st.pos),
            "FRAMES" | "FRAME" | "BODIES" | "BODY" | "PARTICLES" | "PARTICLE" | "POINTS" | "POINT" => {
                self.geometry(k, word, toks, st.pos)
            }
            "CONSTANTS" | "CONSTANT" => self.constants(k, toks, st.pos),
            "VARIABLES" | "VARIABLE" | "MOTIONVARIABLES" | "MOTIONVARIABLE" | "SPECIFIED" => {
                self.variables(k, toks, st.pos)
            }
            "MASS" => self.mass(k, toks, st.pos),
            "INERTIA" => self.inertia(k, toks, st.pos),
            "SIMPROT" => self.frames.simprot(&mut self.out, &self.s, k, &args()?, st.pos),
            "DIRCOS" => self.frames.dircos(&mut self.out, &self.s, k, &args()?, st.pos),
            "GRAVITY" => match args()?.as_slice() {
                [g] => {
                    let g = self.expr(g)?;
                    let n = needs(&[&g]);
                    self.out.put(k, format!("gravity = {g}"), Vec::new(), n);
                    Ok(())
                }
                _ => Err(Located::new(
                    st.pos,
                    "GRAVITY on some bodies only has no `.kane` equivalent (it acts on every mass)",
                )),
            },
            "FORCE" | "TORQUE" => match args()?.as_slice() {
                [on, v] => self.load(k, word == "FORCE", on, v),
                _ => Err(Located::new(st.pos, format!("{word} takes two arguments"))),
            },
            "CONSTRAIN" => self.constraints.constrain(&self.s, k, &args()?, st.pos),
            "KANE" => {
                self.out.line(
                    k,
                    format!("# {}: kane forms Kane's equations itself (`kane eom`)", st.text),
                );
                Ok(())
            }
            "V2PTS" | "V1PT" | "A2PTS" | "A1PT" => {
                let what = if word.starts_with('V') {
                    "velocities"
                } else {
                    "accelerations"
                };
                self.out
                    .line(k, format!("# {}: kane derives {what} from the positions", st.text));
                Ok(())
            }
            "INPUT" | "INPUTS" => self.input(k, st, toks),
            "OUTPUT" | "OUTPUTS" => self.output(k, toks, st.pos),
            "CODE" => match toks.first().map(|t| &t.tok) {
                Some(Tok::Name(n)) if n.eq_ignore_ascii_case("DYNAMICS") => {
                    self.out.line(
                        k,
                        format!(
                            "# {}: `kane gen FILE.kane -o FILE.rs` writes the model as Rust",
                            st.text
                        ),
                    );
                    Ok(())
                }
                _ => Err(Located::new(
                    st.pos,
                    "only CODE DYNAMICS() has a kane equivalent (`kane gen`)",
                )),
            },
            "UNITS" => Err(Located::new(
                st.pos,
                "units are annotations in `.kane`: write the values in SI",
            )),
            w if ALGEBRA.contains(&w) => Err(Located::new(
                st.pos,
                format!("{w} is an algebra command; `.kane` has none (the equations are formed and solved for you)"),
            )),
            w => Err(Located::new(
                st.pos,
                format!("{w} is not a command kane import translates"),
            )),
        }
    }

    fn newtonian(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        let ds = Cursor::args(toks, pos).declarations()?;
        let [d] = ds.as_slice() else {
            return Err(Located::new(pos, "NEWTONIAN names one frame"));
        };
        if self.s.names.newtonian.is_some() {
            return Err(Located::new(d.pos, "a second NEWTONIAN frame"));
        }
        let n = self.declare(&d.name, None, Role::Newtonian, d.pos)?;
        let origin = self.declare(&format!("{}O", d.name), Some(&format!("{n}o")), Role::Point, d.pos)?;
        self.points.fixed(origin.clone());
        self.s.names.newtonian = Some(n.clone());
        self.out.put(k, format!("newtonian {n}"), vec![n, origin], Vec::new());
        Ok(())
    }

    /// Frames, bodies, particles and points: declared here, written where
    /// they are oriented, placed or given mass.
    fn geometry(&mut self, k: usize, word: &str, toks: &[Token], pos: Pos) -> Result<(), Located> {
        for d in Cursor::args(toks, pos).declarations()? {
            let up = d.name.to_ascii_uppercase();
            match word {
                "FRAMES" | "FRAME" => {
                    self.declare(&d.name, None, Role::Frame, d.pos)?;
                    self.frames.declare(up, k);
                }
                "BODIES" | "BODY" => {
                    let b = self.declare(&d.name, None, Role::Body, d.pos)?;
                    let center = self.declare(&format!("{}O", d.name), Some(&format!("{b}o")), Role::Point, d.pos)?;
                    self.frames.declare(up.clone(), k);
                    self.points.declare(format!("{up}O"), center, k);
                    self.masses.body(up, d.pos, k);
                }
                "PARTICLES" | "PARTICLE" => {
                    let p = self.declare(&d.name, None, Role::Particle, d.pos)?;
                    self.points.declare(up.clone(), p, k);
                    self.masses.particle(up, d.pos);
                }
                _ => {
                    let p = self.declare(&d.name, None, Role::Point, d.pos)?;
                    self.points.declare(up, p, k);
                }
            }
        }
        Ok(())
    }

    /// `NAME = value [UNIT]` for a constant's declaration, from `INPUT`.
    fn default_value(&self, name: &str, written: Option<&Expr>) -> Result<String, Located> {
        let (value, unit) = match (written, self.inputs.get(&name.to_ascii_uppercase())) {
            (Some(v), _) => (v, None),
            (None, Some(s)) => (&s.value, s.unit.as_deref()),
            (None, None) => return Ok(String::new()),
        };
        let v = self.expr(value)?;
        Ok(match unit.map(str::to_ascii_uppercase).as_deref() {
            Some("DEG" | "DEGREE" | "DEGREES") => format!(" = {}", degrees(v)),
            Some("RAD" | "RADIAN" | "RADIANS") | None => format!(" = {v}"),
            Some(_) => format!(" = {v} [{}]", unit.expect("a unit")),
        })
    }

    fn constants(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        let mut parts = Vec::new();
        let mut defined = Vec::new();
        for d in Cursor::args(toks, pos).declarations()? {
            let value = self.default_value(&d.name, d.value.as_ref())?;
            let name = self.declare(&d.name, None, Role::Constant, d.pos)?;
            parts.push(format!("{name}{value}"));
            defined.push(name);
        }
        self.out
            .put(k, format!("constant {}", parts.join(", ")), defined, Vec::new());
        Ok(())
    }

    fn variables(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        let skip = usize::from(toks.first().is_some_and(|t| t.tok == Tok::Sym('\'')));
        let (mut coords, mut speeds, mut inputs, mut own) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for d in Cursor::args(&toks[skip..], pos).declarations()? {
            let up = d.name.to_ascii_uppercase();
            match self.s.plan.vars.get(&up).copied().unwrap_or(Var::Input) {
                Var::Coordinate => {
                    let q = self.declare(&d.name, None, Role::Coordinate, d.pos)?;
                    if self.s.plan.own_speed.contains(&up) {
                        let u =
                            self.declare(&format!("{}'", d.name), Some(&format!("{q}_rate")), Role::Speed, d.pos)?;
                        self.s.rate.insert(up, u.clone());
                        speeds.push(u.clone());
                        own.push((q.clone(), u));
                    }
                    coords.push(q);
                }
                Var::Speed => speeds.push(self.declare(&d.name, None, Role::Speed, d.pos)?),
                Var::Input => inputs.push(self.declare(&d.name, None, Role::Input, d.pos)?),
                Var::Intermediate => {}
            }
        }
        self.coordinates.extend(coords.iter().cloned());
        self.speeds.extend(speeds.iter().cloned());
        for (word, names) in [("coordinate", &coords), ("speed", &speeds), ("input", &inputs)] {
            if !names.is_empty() {
                let mut line = format!("{word} {}", names.join(", "));
                if word == "speed" && !own.is_empty() {
                    let rates: Vec<String> = own.iter().map(|(q, _)| format!("{q}'")).collect();
                    line.push_str(&format!("  # {} made speeds of their own", rates.join(", ")));
                }
                self.out.put(k, line, names.clone(), Vec::new());
            }
        }
        for (q, u) in own {
            let line = if self.s.plan.speed_form {
                format!("kinematics {u} = {q}'")
            } else {
                format!("kinematics {q}' = {u}")
            };
            let item = self.out.put(k, line, Vec::new(), vec![q.clone(), u.clone()]);
            self.pairs.push((item, q, u, None));
        }
        Ok(())
    }

    /// Declares the names `e` uses that nothing declares, as AUTOLEV's
    /// `MASS` and `INERTIA` do: constants, with their `INPUT` values.
    fn implicit_constants(&mut self, k: usize, e: &Expr) -> Result<(), Located> {
        let mut used = Vec::new();
        super::kinematics::names(e, &mut used);
        for (n, primes) in used {
            let known = self.s.names.get(&n).is_some() || self.s.is_intermediate(&n) || n == "T" || n == "PI";
            if primes == 0 && !known {
                let value = self.default_value(&n, None)?;
                let spelt = spelling(e, &n);
                let name = self.declare(&spelt, None, Role::Constant, e.pos())?;
                self.out
                    .put(k, format!("constant {name}{value}"), vec![name], Vec::new());
            }
        }
        Ok(())
    }

    fn mass(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        for s in settings(toks, pos)? {
            if s.unit.is_some() {
                return Err(Located::new(s.pos, "a mass takes no unit here"));
            }
            self.implicit_constants(k, &s.value)?;
            let m = self.expr(&s.value)?;
            if !self.masses.set_mass(&s.name.to_ascii_uppercase(), m, k) {
                return Err(Located::new(s.pos, format!("`{}` is not a body or particle", s.name)));
            }
        }
        Ok(())
    }

    fn inertia(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        let mut c = Cursor::args(toks, pos);
        let (name, npos) = c.name()?;
        if c.peek() == Some(&Tok::Sym('(')) {
            return Err(Located::new(
                c.pos(),
                "an inertia about another point: `.kane` takes the central inertia",
            ));
        }
        let mut entries = Vec::new();
        while c.eat(',') {
            entries.push(c.expr()?);
        }
        c.finish()?;
        if entries.len() != 3 && entries.len() != 6 {
            return Err(Located::new(npos, "INERTIA takes 3 or 6 entries"));
        }
        let mut ks = Vec::new();
        for e in &entries {
            self.implicit_constants(k, e)?;
            ks.push(self.expr(e)?);
        }
        if !self.masses.set_inertia(&name.to_ascii_uppercase(), ks, k) {
            return Err(Located::new(npos, format!("`{name}` is not a body")));
        }
        Ok(())
    }

    /// `FORCE(P, v)`, `FORCE(P/Q, v)`, `TORQUE(A, v)`, `TORQUE(A/B, v)`.
    fn load(&mut self, k: usize, force: bool, on: &Expr, v: &Expr) -> Result<(), Located> {
        let name = |t: &Self, e: &Expr| {
            if force {
                t.s.point_of(e)
            } else {
                t.s.frame_of(e).map(|f| f.1)
            }
        };
        let (target, mut n) = match on {
            Expr::Bin('/', a, b) => {
                let (a, b) = (name(self, a)?, name(self, b)?);
                (format!("between {a} and {b}"), vec![a, b])
            }
            e => {
                let a = name(self, e)?;
                (format!("on {a}"), vec![a])
            }
        };
        let v = self.expr(v)?;
        n.extend(needs(&[&v]));
        let word = if force { "force" } else { "torque" };
        self.out.put(k, format!("{word} {target} = {v}"), Vec::new(), n);
        Ok(())
    }

    fn input(&mut self, k: usize, st: &Stmt, toks: &[Token]) -> Result<(), Located> {
        let list = settings(toks, st.pos)?;
        self.out.line(k, format!("# {}", st.text));
        for s in list {
            let up = s.name.to_ascii_uppercase();
            let text = format!(
                "{} = {}",
                s.name,
                self.expr(&s.value).map_or_else(|_| "...".into(), |v| v.to_string())
            );
            if SETTINGS.contains(&up.as_str()) {
                self.out
                    .line(k, format!("# not translated: {text} (a simulation setting)"));
                self.out.warn(
                    s.pos,
                    format!(
                        "not translated: {} is a simulation setting; a `.kane` model has none",
                        s.name
                    ),
                );
                continue;
            }
            match self.s.names.get(&s.name) {
                Some((_, Role::Constant)) => {}
                Some((q, Role::Coordinate | Role::Speed)) => {
                    let q = q.to_owned();
                    let v = self.expr(&s.value)?;
                    let v = match s.unit.as_deref().map(str::to_ascii_uppercase).as_deref() {
                        Some("DEG" | "DEGREE" | "DEGREES") => degrees(v),
                        _ => v,
                    };
                    let n = needs(&[&v, &K::Name(q.clone())]);
                    self.out.put(k, format!("initial {q} = {v}"), Vec::new(), n);
                }
                Some((q, Role::Input)) => {
                    let q = q.to_owned();
                    self.out
                        .line(k, format!("# not translated: {text} (give it with `--set {q}=...`)"));
                    self.out.warn(
                        s.pos,
                        format!(
                            "not translated: the value of input `{q}`; a `.kane` input has none (use `--set {q}=...`)"
                        ),
                    );
                }
                _ => {
                    self.out.line(k, format!("# not translated: {text}"));
                    self.out.warn(
                        s.pos,
                        format!("not translated: `{}` is not a constant, coordinate or speed", s.name),
                    );
                }
            }
        }
        Ok(())
    }

    fn output(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        let mut c = Cursor::args(toks, pos);
        let mut lines = Vec::new();
        loop {
            let e = c.expr()?;
            let unit = c.maybe_name();
            let mut v = self.expr(&e)?;
            if let Some((u, _)) = &unit
                && matches!(u.to_ascii_uppercase().as_str(), "DEG" | "DEGREE" | "DEGREES")
            {
                v = K::bin('/', K::bin('*', v, K::Num("180".into())), K::Name("pi".into()));
            }
            let base = match &e {
                Expr::Name(n, 0, _) | Expr::Vector(n, _) => n.clone(),
                _ => format!("output{}", lines.len() + 1),
            };
            let name = self.s.names.fresh(&format!("{base}_out"));
            let frame = if is_vector(&e) {
                format!(" in {}", self.s.names.newtonian.clone().unwrap_or_else(|| "N".into()))
            } else {
                String::new()
            };
            lines.push((format!("output {name} = {v}{frame}"), needs(&[&v])));
            if !c.eat(',') {
                break;
            }
        }
        c.finish()?;
        for (l, n) in lines {
            self.out.put(k, l, Vec::new(), n);
        }
        Ok(())
    }

    fn assign(&mut self, k: usize, st: &Stmt, lhs: &Lhs, rhs: &Expr) -> Result<(), Located> {
        let up = lhs.name.to_ascii_uppercase();
        if lhs.vector {
            return self.assign_vector(k, st, lhs, rhs);
        }
        if !lhs.index.is_empty() {
            return self.assign_indexed(k, st, lhs, rhs);
        }
        if let Some(eq) = self.s.plan.equations.get(&k).cloned() {
            return self.kinematics(k, st, lhs, rhs, eq);
        }
        if lhs.primes > 0 {
            return Err(Located::new(
                lhs.pos,
                format!("`{}'` is not a coordinate's rate", lhs.name),
            ));
        }
        if up == "ZERO" {
            return match rhs {
                Expr::Bin('+', a, b) if is_call(a, "FR") && is_call(b, "FRSTAR") => {
                    self.out.line(
                        k,
                        format!("# {}: kane forms Kane's equations itself (`kane eom`)", st.text),
                    );
                    Ok(())
                }
                _ => Err(Located::new(lhs.pos, "ZERO is translated only as FR() + FRSTAR()")),
            };
        }
        if let Expr::Matrix(rows, mpos) = rhs {
            return self
                .frames
                .direction_cosines(&mut self.out, &self.s, k, (&lhs.name, lhs.pos), rows, *mpos);
        }
        if let Some((_, r)) = self.s.names.get(&lhs.name) {
            return Err(Located::new(
                lhs.pos,
                format!("`{}` is a {} and cannot be assigned", lhs.name, what(r)),
            ));
        }
        let v = self.expr(rhs)?;
        self.s.define(up, false, v);
        self.out.line(k, format!("# {}  (substituted where used)", st.text));
        Ok(())
    }

    fn kinematics(&mut self, k: usize, st: &Stmt, lhs: &Lhs, rhs: &Expr, eq: Equation) -> Result<(), Located> {
        let lhs_k = self
            .s
            .names
            .kane(&lhs.name)
            .ok_or_else(|| Located::new(lhs.pos, "not declared"))?;
        let pair = match (&eq, rhs) {
            (Equation::TurnedRound(q), _) => self.s.names.kane(q).map(|q| (q, lhs_k.clone())),
            (Equation::AsWritten, Expr::Name(u, 0, _)) if lhs.primes == 1 => {
                self.s.names.kane(u).map(|u| (lhs_k.clone(), u))
            }
            _ => None,
        };
        let (line, used) = match eq {
            Equation::Mixed => {
                return Err(Located::new(
                    lhs.pos,
                    "a speed defined beside rate equations `q' = ...`; `.kane` takes one form",
                ));
            }
            Equation::TurnedRound(q) => {
                let q = self
                    .s
                    .names
                    .kane(&q)
                    .ok_or_else(|| Located::new(rhs.pos(), "not declared"))?;
                (format!("kinematics {q}' = {lhs_k}"), vec![q, lhs_k])
            }
            Equation::AsWritten => {
                let v = self.s.expr(rhs, Rates::Kept)?;
                let mut n = needs(&[&v]);
                n.push(lhs_k.clone());
                let prime = if lhs.primes == 1 { "'" } else { "" };
                (format!("kinematics {lhs_k}{prime} = {v}"), n)
            }
        };
        let item = self.out.put(k, line, Vec::new(), used);
        match pair {
            Some((q, u)) => self.pairs.push((item, q, u, Some(st.text.clone()))),
            None => self.general_kinematics = true,
        }
        Ok(())
    }

    /// Drops the kinematical equations when they are `.kane`'s default
    /// pairing (`q_i' = u_i` in declaration order), which says the same
    /// and lets a given velocity differentiate positions (`dt(...)`).
    fn default_pairing(&mut self) {
        let mut by_q: HashMap<&str, &str> = HashMap::new();
        for (_, q, u, _) in &self.pairs {
            by_q.insert(q, u);
        }
        let paired = !self.general_kinematics
            && self.coordinates.len() == self.speeds.len()
            && by_q.len() == self.pairs.len()
            && self
                .coordinates
                .iter()
                .zip(&self.speeds)
                .all(|(q, u)| by_q.get(q.as_str()) == Some(&u.as_str()));
        if !paired {
            return;
        }
        for (item, q, u, text) in std::mem::take(&mut self.pairs) {
            let it = &mut self.out.items[item];
            // A comment after the AUTOLEV statement stays.
            let after = it.lines[0].find("  #").map_or("", |i| &it.lines[0][i..]).to_owned();
            it.needs.clear();
            it.lines = match text {
                Some(t) => vec![format!("# {t}: kane pairs {q} with {u} by default{after}")],
                None => Vec::new(),
            };
        }
    }

    fn assign_vector(&mut self, k: usize, st: &Stmt, lhs: &Lhs, rhs: &Expr) -> Result<(), Located> {
        let n = &lhs.name;
        let names = &self.s.names;
        let after = |prefix: &str| {
            n.get(..prefix.len())
                .filter(|p| p.eq_ignore_ascii_case(prefix))
                .map(|_| &n[prefix.len()..])
        };
        let v = self.expr(rhs)?;
        if let Some((from, to)) = after("P_").and_then(|r| names.split(r, Role::is_point, Role::is_point)) {
            return self
                .points
                .position(&mut self.out, &self.s, k, (&from, &to), v, lhs.pos);
        }
        if let Some((p, f)) = after("V_").and_then(|r| names.split(r, Role::is_point, Role::is_frame)) {
            if names.role(&f) != Some(Role::Newtonian) {
                return Err(Located::new(
                    lhs.pos,
                    "a velocity in a frame other than the Newtonian one",
                ));
            }
            let p = self.s.point(&p, lhs.pos)?;
            self.points.velocity(k, p, v, st.text.clone());
            return Ok(());
        }
        if let Some(ab) = after("W_").and_then(|r| names.split(r, Role::is_frame, Role::is_frame)) {
            return self.frames.angular_velocity(&mut self.out, &self.s, k, ab, v, lhs.pos);
        }
        if after("ALF_")
            .and_then(|r| names.split(r, Role::is_frame, Role::is_frame))
            .is_some()
            || after("A_")
                .and_then(|r| names.split(r, Role::is_point, Role::is_frame))
                .is_some()
        {
            return Err(Located::new(
                lhs.pos,
                "kane derives accelerations and has no statement to set one",
            ));
        }
        for (prefix, force) in [("FORCE_", true), ("TORQUE_", false)] {
            if let Some(r) = after(prefix)
                && names.get(r).is_some()
            {
                return self.load(k, force, &Expr::Name(r.to_owned(), 0, lhs.pos), rhs);
            }
        }
        self.s.define(n.to_ascii_uppercase(), true, v);
        self.out.line(k, format!("# {}  (substituted where used)", st.text));
        Ok(())
    }

    fn assign_indexed(&mut self, k: usize, st: &Stmt, lhs: &Lhs, rhs: &Expr) -> Result<(), Located> {
        if lhs.name.eq_ignore_ascii_case("ZERO") {
            self.out.line(
                k,
                format!("# {}: kane keeps every constraint in its equations", st.text),
            );
            return Ok(());
        }
        self.constraints.row(&mut self.out, &mut self.s, k, lhs, rhs)
    }

    /// What waits for the whole file: frames and points never given a
    /// place, bodies and particles, velocities, and the dependent states.
    fn finish(&mut self) {
        if self.s.names.newtonian.is_none() {
            self.out.warn(
                Pos { line: 1, col: 1 },
                "not translated: the file has no NEWTONIAN frame, so its frames and points are left unplaced".into(),
            );
        }
        self.frames.finish(&mut self.out, &self.s);
        self.points.finish(&mut self.out, &self.s);
        std::mem::take(&mut self.masses).finish(&mut self.out, &self.s);
        self.default_pairing();
        std::mem::take(&mut self.constraints).finish(&mut self.out, &self.s);
    }
}

fn degrees(v: K) -> K {
    K::bin('/', K::bin('*', v, K::Name("pi".into())), K::Num("180".into()))
}

fn is_call(e: &Expr, name: &str) -> bool {
    matches!(e, Expr::Call(n, args, _) if n.eq_ignore_ascii_case(name) && args.is_empty())
}

/// How `upper` is spelt in `e`.
fn spelling(e: &Expr, upper: &str) -> String {
    let mut found = None;
    visit(e, &mut |x| {
        if let Expr::Name(n, _, _) = x
            && n.eq_ignore_ascii_case(upper)
            && found.is_none()
        {
            found = Some(n.clone());
        }
    });
    found.unwrap_or_else(|| upper.to_owned())
}

fn visit(e: &Expr, f: &mut dyn FnMut(&Expr)) {
    f(e);
    match e {
        Expr::Call(_, args, _) | Expr::Index(_, args, _) => args.iter().for_each(|a| visit(a, f)),
        Expr::Neg(a) => visit(a, f),
        Expr::Bin(_, a, b) => {
            visit(a, f);
            visit(b, f);
        }
        Expr::Matrix(rows, _) => rows.iter().flatten().for_each(|a| visit(a, f)),
        _ => {}
    }
}

/// Whether an AUTOLEV expression is a vector, from its shape.
fn is_vector(e: &Expr) -> bool {
    match e {
        Expr::Vector(..) => true,
        Expr::Call(f, args, _) => match f.to_ascii_uppercase().as_str() {
            "CROSS" | "UNITVEC" => true,
            "DT" | "EXPRESS" | "EXPLICIT" => args.first().is_some_and(is_vector),
            _ => false,
        },
        Expr::Neg(a) => is_vector(a),
        Expr::Bin('*', a, b) => is_vector(a) || is_vector(b),
        Expr::Bin(_, a, _) => is_vector(a),
        _ => false,
    }
}
