//! AUTOLEV statements as `.kane` statements.
//!
//! The file is read in order, as AUTOLEV runs it: intermediates take the
//! value they have where they are used, and a statement that cannot be
//! translated becomes a `# not translated:` comment and a warning at its
//! place. What `.kane` states in one line and AUTOLEV in several (a body's
//! frame, centre, mass and inertia; a constant and its `INPUT` value) is
//! gathered first and written once.

use super::Located;
use super::expr::{Rates, Scope, what};
use super::kinematics::{Equation, Var, plan};
use super::lexer::{Pos, Tok, Token};
use super::names::Role;
use super::order::{Item, render};
use super::parser::{Cursor, Expr, Kind, Lhs, Stmt};
use super::target::K;
use kane_dsl::limits::MAX_NODES;
use std::collections::{HashMap, HashSet};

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
    items: Vec<Item>,
    warnings: Vec<Located>,
    /// `INPUT` values by upper-case name, for the declarations.
    inputs: HashMap<String, Setting>,
    /// Frames oriented so far, by upper-case name, with their parents.
    parent: HashMap<String, String>,
    /// Points placed so far (`.kane` names).
    placed: HashSet<String>,
    /// Points placed at the Newtonian origin for want of a position, with
    /// the item placing them: a position given later replaces it.
    at_origin: HashMap<String, usize>,
    /// Each placed point's base point.
    base: HashMap<String, String>,
    /// Declared frames and points (upper case) and where.
    frames: Vec<(String, usize)>,
    points: Vec<(String, usize)>,
    /// Where each point (`.kane` name) is declared.
    point_keys: HashMap<String, usize>,
    bodies: Vec<Body>,
    /// Bodies and particles by upper-case name, for MASS and INERTIA.
    body_index: HashMap<String, usize>,
    particle_index: HashMap<String, usize>,
    /// Particles (upper case) and their masses.
    particles: Vec<Particle>,
    /// `V_P_N>` statements, decided at the end: a zero velocity of a point
    /// left at the origin is what `.kane` derives anyway.
    velocities: Vec<(usize, String, K, String)>,
    /// `DEPENDENT[i]` and `CONFIG[i]` items by `i`.
    dependent: HashMap<u32, (usize, Pos)>,
    config: HashMap<u32, usize>,
    /// `CONSTRAIN(DEPENDENT[...])`: the speeds, where, and its place.
    constrain: Option<(Vec<String>, Pos, usize)>,
    /// The coordinates and speeds in declaration order.
    coordinates: Vec<String>,
    speeds: Vec<String>,
    /// Each `kinematics q' = u` item, with `q`, `u` and the AUTOLEV text
    /// it translates (none for a speed made for a rate).
    pairs: Vec<(usize, String, String, Option<String>)>,
    /// Whether some kinematical equation is more than `q' = u`.
    general_kinematics: bool,
    /// The statement being translated.
    key: usize,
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
        t.key = k;
        let before = t.items.len();
        let done = match &st.kind {
            Kind::Blank => {
                t.line(k, String::new());
                Ok(())
            }
            Kind::Comment(c) => {
                t.line(k, format!("#{c}"));
                Ok(())
            }
            Kind::Command(word, toks) => t.command(k, st, word, toks),
            Kind::Assign(lhs, rhs) => t.assign(k, st, lhs, rhs),
        };
        match done {
            Err(e) if e.syntax => return Err(e),
            Err(e) => t.not_translated(k, &st.text, e),
            Ok(()) => {}
        }
        if let Some(c) = &st.comment {
            match t.items[before..].iter_mut().find(|i| !i.lines.is_empty()) {
                Some(i) => i.lines[0].push_str(&format!("  #{c}")),
                None => t.line(k, format!("#{c}")),
            }
        }
    }
    t.finish();
    t.warnings.sort_by_key(|w| w.pos);
    let header = format!("# Translated from {source} by `kane import`.\nmodel {model}\n");
    Ok(Translation {
        text: header + &render(t.items),
        warnings: t.warnings,
    })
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

fn needs(ks: &[&K]) -> Vec<String> {
    let mut out = Vec::new();
    for k in ks {
        k.names(&mut out);
    }
    out
}

fn list(ks: &[K]) -> String {
    ks.iter().map(K::to_string).collect::<Vec<_>>().join(", ")
}

fn err(pos: Pos, message: impl Into<String>) -> Located {
    Located::new(pos, message)
}

impl Translator {
    fn put(&mut self, key: usize, line: String, defines: Vec<String>, needs: Vec<String>) -> usize {
        self.items.push(Item {
            key,
            lines: vec![line],
            defines,
            needs,
        });
        self.items.len() - 1
    }

    fn line(&mut self, key: usize, line: String) {
        self.put(key, line, Vec::new(), Vec::new());
    }

    fn not_translated(&mut self, key: usize, text: &str, e: Located) {
        self.line(key, format!("# not translated: {text}"));
        self.warnings
            .push(Located::new(e.pos, format!("not translated: {}", e.message)));
    }

    fn warn(&mut self, pos: Pos, message: String) {
        self.warnings.push(Located::new(pos, message));
    }

    fn expr(&self, e: &Expr) -> Result<K, Located> {
        self.s.expr(e, Rates::Replaced)
    }

    fn frame(&self, e: &Expr) -> Result<(String, String), Located> {
        match e {
            Expr::Name(n, 0, p) => match self.s.names.get(n) {
                Some((k, r)) if r.is_frame() => Ok((n.to_ascii_uppercase(), k.to_owned())),
                _ => Err(err(*p, format!("`{n}` is not a frame or body"))),
            },
            other => Err(err(other.pos(), "expected a frame's name")),
        }
    }

    fn point(&self, e: &Expr) -> Result<String, Located> {
        match e {
            Expr::Name(n, 0, p) => self.s.point(n, *p),
            other => Err(err(other.pos(), "expected a point's name")),
        }
    }

    fn declare(&mut self, name: &str, kane: Option<&str>, role: Role, pos: Pos) -> Result<String, Located> {
        if self.s.names.count() as u64 >= MAX_NODES {
            return Err(Located::syntax(
                pos,
                format!("more than {MAX_NODES} names, more than `.kane` reads"),
            ));
        }
        let declared = self
            .s
            .names
            .declare(name, kane, role)
            .map_err(|r| err(pos, format!("`{name}` is declared already, as a {}", what(r))))?;
        if role.is_point() {
            self.point_keys.insert(declared.clone(), self.key);
        }
        Ok(declared)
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
            "SIMPROT" => self.simprot(k, &args()?, st.pos),
            "DIRCOS" => self.dircos(k, &args()?, st.pos),
            "GRAVITY" => match args()?.as_slice() {
                [g] => {
                    let g = self.expr(g)?;
                    let n = needs(&[&g]);
                    self.put(k, format!("gravity = {g}"), Vec::new(), n);
                    Ok(())
                }
                _ => Err(err(
                    st.pos,
                    "GRAVITY on some bodies only has no `.kane` equivalent (it acts on every mass)",
                )),
            },
            "FORCE" | "TORQUE" => match args()?.as_slice() {
                [on, v] => self.load(k, word == "FORCE", on, v),
                _ => Err(err(st.pos, format!("{word} takes two arguments"))),
            },
            "CONSTRAIN" => self.constrain(k, &args()?, st.pos),
            "KANE" => {
                self.line(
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
                self.line(k, format!("# {}: kane derives {what} from the positions", st.text));
                Ok(())
            }
            "INPUT" | "INPUTS" => self.input(k, st, toks),
            "OUTPUT" | "OUTPUTS" => self.output(k, toks, st.pos),
            "CODE" => match toks.first().map(|t| &t.tok) {
                Some(Tok::Name(n)) if n.eq_ignore_ascii_case("DYNAMICS") => {
                    self.line(
                        k,
                        format!(
                            "# {}: `kane gen FILE.kane -o FILE.rs` writes the model as Rust",
                            st.text
                        ),
                    );
                    Ok(())
                }
                _ => Err(err(st.pos, "only CODE DYNAMICS() has a kane equivalent (`kane gen`)")),
            },
            "UNITS" => Err(err(st.pos, "units are annotations in `.kane`: write the values in SI")),
            w if ALGEBRA.contains(&w) => Err(err(
                st.pos,
                format!("{w} is an algebra command; `.kane` has none (the equations are formed and solved for you)"),
            )),
            w => Err(err(st.pos, format!("{w} is not a command kane import translates"))),
        }
    }

    fn newtonian(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        let ds = Cursor::args(toks, pos).declarations()?;
        let [d] = ds.as_slice() else {
            return Err(err(pos, "NEWTONIAN names one frame"));
        };
        if self.s.names.newtonian.is_some() {
            return Err(err(d.pos, "a second NEWTONIAN frame"));
        }
        let n = self.declare(&d.name, None, Role::Newtonian, d.pos)?;
        let origin = self.declare(&format!("{}O", d.name), Some(&format!("{n}o")), Role::Point, d.pos)?;
        self.placed.insert(origin.clone());
        self.s.names.newtonian = Some(n.clone());
        self.put(k, format!("newtonian {n}"), vec![n, origin], Vec::new());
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
                    self.frames.push((up, k));
                }
                "BODIES" | "BODY" => {
                    let b = self.declare(&d.name, None, Role::Body, d.pos)?;
                    self.declare(&format!("{}O", d.name), Some(&format!("{b}o")), Role::Point, d.pos)?;
                    self.frames.push((up.clone(), k));
                    self.points.push((format!("{up}O"), k));
                    self.body_index.insert(up.clone(), self.bodies.len());
                    self.bodies.push(Body {
                        name: up,
                        pos: d.pos,
                        key: k,
                        mass: None,
                        inertia: None,
                    });
                }
                "PARTICLES" | "PARTICLE" => {
                    self.declare(&d.name, None, Role::Particle, d.pos)?;
                    self.points.push((up.clone(), k));
                    self.particle_index.insert(up.clone(), self.particles.len());
                    self.particles.push(Particle {
                        name: up,
                        pos: d.pos,
                        mass: None,
                    });
                }
                _ => {
                    self.declare(&d.name, None, Role::Point, d.pos)?;
                    self.points.push((up, k));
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
        self.put(k, format!("constant {}", parts.join(", ")), defined, Vec::new());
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
                self.put(k, line, names.clone(), Vec::new());
            }
        }
        for (q, u) in own {
            let line = if self.s.plan.speed_form {
                format!("kinematics {u} = {q}'")
            } else {
                format!("kinematics {q}' = {u}")
            };
            let item = self.put(k, line, Vec::new(), vec![q.clone(), u.clone()]);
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
                self.put(k, format!("constant {name}{value}"), vec![name], Vec::new());
            }
        }
        Ok(())
    }

    fn mass(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        for s in settings(toks, pos)? {
            if s.unit.is_some() {
                return Err(err(s.pos, "a mass takes no unit here"));
            }
            self.implicit_constants(k, &s.value)?;
            let m = self.expr(&s.value)?;
            let up = s.name.to_ascii_uppercase();
            if let Some(&b) = self.body_index.get(&up) {
                self.bodies[b].mass = Some((m, k));
            } else if let Some(&p) = self.particle_index.get(&up) {
                self.particles[p].mass = Some((m, k));
            } else {
                return Err(err(s.pos, format!("`{}` is not a body or particle", s.name)));
            }
        }
        Ok(())
    }

    fn inertia(&mut self, k: usize, toks: &[Token], pos: Pos) -> Result<(), Located> {
        let mut c = Cursor::args(toks, pos);
        let (name, npos) = c.name()?;
        if c.peek() == Some(&Tok::Sym('(')) {
            return Err(err(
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
            return Err(err(npos, "INERTIA takes 3 or 6 entries"));
        }
        let mut ks = Vec::new();
        for e in &entries {
            self.implicit_constants(k, e)?;
            ks.push(self.expr(e)?);
        }
        let up = name.to_ascii_uppercase();
        match self.body_index.get(&up) {
            Some(&b) => self.bodies[b].inertia = Some((ks, k)),
            None => return Err(err(npos, format!("`{name}` is not a body"))),
        }
        Ok(())
    }

    fn orient(&mut self, k: usize, child: (String, String), parent: (String, String), how: String, used: &[&K]) {
        let mut n = needs(used);
        n.push(parent.1.clone());
        self.put(k, format!("frame {} = {how}", child.1), vec![child.1], n);
        self.parent.insert(child.0, parent.0);
    }

    fn is_oriented(&self, up: &str) -> bool {
        self.parent.contains_key(up) || self.s.names.role(up) == Some(Role::Newtonian)
    }

    fn simprot(&mut self, k: usize, args: &[Expr], pos: Pos) -> Result<(), Located> {
        let [a, b, axis, angle] = args else {
            return Err(err(pos, "SIMPROT takes a frame, a frame, an axis and an angle"));
        };
        let (a, b) = (self.frame(a)?, self.frame(b)?);
        let axis_k = match axis {
            Expr::Num(n, _) => basis(n).map(|c| K::Name(c.to_string())),
            Expr::Neg(inner) => match &**inner {
                Expr::Num(n, _) => basis(n).map(|c| K::negated(K::Axis(a.1.clone(), c))),
                _ => None,
            },
            _ => None,
        };
        let axis_k = match axis_k {
            Some(x) => x,
            None => self.expr(axis)?,
        };
        let angle_k = self.expr(angle)?;
        if !self.is_oriented(&b.0) {
            let how = format!("rotate({}, {axis_k}, {angle_k})", a.1);
            self.orient(k, b, a, how, &[&axis_k, &angle_k]);
        } else if !self.is_oriented(&a.0) {
            // B in A by +angle is A in B by -angle about the same axis.
            let axis_b = match &axis_k {
                K::Neg(x) => K::negated(rename_frame((**x).clone(), &b.1)),
                x => x.clone(),
            };
            let back = K::negated(angle_k.clone());
            let how = format!("rotate({}, {axis_b}, {back})", b.1);
            self.orient(k, a, b, how, &[&axis_b, &angle_k]);
        } else {
            return Err(err(pos, format!("both `{}` and `{}` are oriented already", a.1, b.1)));
        }
        Ok(())
    }

    fn dircos(&mut self, k: usize, args: &[Expr], pos: Pos) -> Result<(), Located> {
        let [a, b, Expr::Name(seq, 0, spos), q1, q2, q3] = args else {
            return Err(err(
                pos,
                "DIRCOS is translated as DIRCOS(A, B, BODYijk or SPACEijk, q1, q2, q3)",
            ));
        };
        let (a, b) = (self.frame(a)?, self.frame(b)?);
        let up = seq.to_ascii_uppercase();
        let (kind, digits) = if let Some(d) = up.strip_prefix("BODY") {
            ("body", d)
        } else if let Some(d) = up.strip_prefix("SPACE") {
            ("space", d)
        } else {
            return Err(err(*spos, format!("`{seq}` is not BODYijk or SPACEijk")));
        };
        let axes: Option<String> = digits.chars().map(|c| basis(&c.to_string())).collect();
        let axes = axes
            .filter(|s| s.len() == 3 && s.as_bytes()[0] != s.as_bytes()[1] && s.as_bytes()[1] != s.as_bytes()[2])
            .ok_or_else(|| err(*spos, format!("`{seq}` is not one of the 12 rotation sequences")))?;
        if self.is_oriented(&b.0) {
            return Err(err(pos, format!("`{}` is oriented already", b.1)));
        }
        let qs = [self.expr(q1)?, self.expr(q2)?, self.expr(q3)?];
        let how = format!("{kind}_{axes}({}, {})", a.1, list(&qs));
        self.orient(k, b, a, how, &[&qs[0], &qs[1], &qs[2]]);
        Ok(())
    }

    /// `FORCE(P, v)`, `FORCE(P/Q, v)`, `TORQUE(A, v)`, `TORQUE(A/B, v)`.
    fn load(&mut self, k: usize, force: bool, on: &Expr, v: &Expr) -> Result<(), Located> {
        let name = |t: &Self, e: &Expr| {
            if force { t.point(e) } else { t.frame(e).map(|f| f.1) }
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
        self.put(k, format!("{word} {target} = {v}"), Vec::new(), n);
        Ok(())
    }

    fn constrain(&mut self, k: usize, args: &[Expr], pos: Pos) -> Result<(), Located> {
        let [Expr::Index(n, speeds, _)] = args else {
            return Err(err(pos, "CONSTRAIN is translated as CONSTRAIN(DEPENDENT[speeds])"));
        };
        if !n.eq_ignore_ascii_case("DEPENDENT") {
            return Err(err(pos, "CONSTRAIN is translated as CONSTRAIN(DEPENDENT[speeds])"));
        }
        let mut out = Vec::new();
        for s in speeds {
            match self.expr(s)? {
                K::Name(u) if self.s.names.get(&u).is_none_or(|(_, r)| r == Role::Speed) => out.push(u),
                _ => return Err(err(s.pos(), "a dependent speed must be a speed or a coordinate's rate")),
            }
        }
        self.constrain = Some((out, pos, k));
        Ok(())
    }

    fn input(&mut self, k: usize, st: &Stmt, toks: &[Token]) -> Result<(), Located> {
        let list = settings(toks, st.pos)?;
        self.line(k, format!("# {}", st.text));
        for s in list {
            let up = s.name.to_ascii_uppercase();
            let text = format!(
                "{} = {}",
                s.name,
                self.expr(&s.value).map_or_else(|_| "...".into(), |v| v.to_string())
            );
            if SETTINGS.contains(&up.as_str()) {
                self.line(k, format!("# not translated: {text} (a simulation setting)"));
                self.warn(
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
                    self.put(k, format!("initial {q} = {v}"), Vec::new(), n);
                }
                Some((q, Role::Input)) => {
                    let q = q.to_owned();
                    self.line(k, format!("# not translated: {text} (give it with `--set {q}=...`)"));
                    self.warn(
                        s.pos,
                        format!(
                            "not translated: the value of input `{q}`; a `.kane` input has none (use `--set {q}=...`)"
                        ),
                    );
                }
                _ => {
                    self.line(k, format!("# not translated: {text}"));
                    self.warn(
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
            self.put(k, l, Vec::new(), n);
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
            return Err(err(lhs.pos, format!("`{}'` is not a coordinate's rate", lhs.name)));
        }
        if up == "ZERO" {
            return match rhs {
                Expr::Bin('+', a, b) if is_call(a, "FR") && is_call(b, "FRSTAR") => {
                    self.line(
                        k,
                        format!("# {}: kane forms Kane's equations itself (`kane eom`)", st.text),
                    );
                    Ok(())
                }
                _ => Err(err(lhs.pos, "ZERO is translated only as FR() + FRSTAR()")),
            };
        }
        if let Expr::Matrix(rows, mpos) = rhs {
            return self.direction_cosines(k, lhs, rows, *mpos);
        }
        if let Some((_, r)) = self.s.names.get(&lhs.name) {
            return Err(err(
                lhs.pos,
                format!("`{}` is a {} and cannot be assigned", lhs.name, what(r)),
            ));
        }
        let v = self.expr(rhs)?;
        self.s.define(up, false, v);
        self.line(k, format!("# {}  (substituted where used)", st.text));
        Ok(())
    }

    fn kinematics(&mut self, k: usize, st: &Stmt, lhs: &Lhs, rhs: &Expr, eq: Equation) -> Result<(), Located> {
        let lhs_k = self
            .s
            .names
            .kane(&lhs.name)
            .ok_or_else(|| err(lhs.pos, "not declared"))?;
        let pair = match (&eq, rhs) {
            (Equation::TurnedRound(q), _) => self.s.names.kane(q).map(|q| (q, lhs_k.clone())),
            (Equation::AsWritten, Expr::Name(u, 0, _)) if lhs.primes == 1 => {
                self.s.names.kane(u).map(|u| (lhs_k.clone(), u))
            }
            _ => None,
        };
        let (line, used) = match eq {
            Equation::Mixed => {
                return Err(err(
                    lhs.pos,
                    "a speed defined beside rate equations `q' = ...`; `.kane` takes one form",
                ));
            }
            Equation::TurnedRound(q) => {
                let q = self.s.names.kane(&q).ok_or_else(|| err(rhs.pos(), "not declared"))?;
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
        let item = self.put(k, line, Vec::new(), used);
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
            let it = &mut self.items[item];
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
            return self.position(k, &from, &to, v, lhs.pos);
        }
        if let Some((p, f)) = after("V_").and_then(|r| names.split(r, Role::is_point, Role::is_frame)) {
            if names.role(&f) != Some(Role::Newtonian) {
                return Err(err(lhs.pos, "a velocity in a frame other than the Newtonian one"));
            }
            let p = self.s.point(&p, lhs.pos)?;
            self.velocities.push((k, p, v, st.text.clone()));
            return Ok(());
        }
        if let Some((a, b)) = after("W_").and_then(|r| names.split(r, Role::is_frame, Role::is_frame)) {
            let (ua, ub) = (a.to_ascii_uppercase(), b.to_ascii_uppercase());
            let (child, w) = if self.parent.get(&ua) == Some(&ub) {
                (a, v)
            } else if self.parent.get(&ub) == Some(&ua) {
                (b, K::negated(v))
            } else {
                return Err(err(
                    lhs.pos,
                    "an angular velocity between frames neither of which is oriented in the other",
                ));
            };
            let c = self.s.names.kane(&child).expect("a frame");
            let mut used = needs(&[&w]);
            used.push(c.clone());
            self.put(k, format!("angular_velocity {c} = {w}"), Vec::new(), used);
            return Ok(());
        }
        if after("ALF_")
            .and_then(|r| names.split(r, Role::is_frame, Role::is_frame))
            .is_some()
            || after("A_")
                .and_then(|r| names.split(r, Role::is_point, Role::is_frame))
                .is_some()
        {
            return Err(err(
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
        self.line(k, format!("# {}  (substituted where used)", st.text));
        Ok(())
    }

    fn position(&mut self, k: usize, from: &str, to: &str, r: K, pos: Pos) -> Result<(), Located> {
        let (f, t) = (self.s.point(from, pos)?, self.s.point(to, pos)?);
        // A point is free to be placed if it is not, or only at the origin
        // by default, and placing it from the other keeps positions a tree.
        let free = |p: &str, from: &str| {
            (!self.placed.contains(p) || self.at_origin.contains_key(p)) && !self.descends(from, p)
        };
        let (defined, base, offset) = if free(&t, &f) {
            if !self.placed.contains(&f) {
                self.place_at_origin(&f);
            }
            (t, f, r)
        } else if free(&f, &t) {
            (f, t, K::negated(r))
        } else {
            return Err(err(pos, format!("`{t}` and `{from}` are both placed already")));
        };
        let value = K::bin('+', K::Name(base.clone()), offset);
        let mut used = needs(&[&value]);
        used.retain(|n| *n != defined);
        let line = format!("point {defined} = {value}");
        self.placed.insert(defined.clone());
        self.base.insert(defined.clone(), base);
        match self.at_origin.remove(&defined) {
            Some(item) => {
                self.items[item].lines = vec![line];
                self.items[item].needs = used;
            }
            None => {
                self.put(k, line, vec![defined], used);
            }
        }
        Ok(())
    }

    /// Whether `p` is `ancestor` or placed from it, through its bases.
    fn descends(&self, p: &str, ancestor: &str) -> bool {
        let mut at = p;
        // Each point has one base and positions form a tree, so this ends.
        loop {
            if at == ancestor {
                return true;
            }
            match self.base.get(at) {
                Some(b) => at = b,
                None => return false,
            }
        }
    }

    /// Puts a point that has no position of its own at the Newtonian
    /// origin, beside its declaration.
    fn place_at_origin(&mut self, p: &str) {
        let Some(origin) = self.s.names.newtonian.clone().map(|n| format!("{n}o")) else {
            return;
        };
        let key = self.point_keys.get(p).copied().unwrap_or(0);
        self.placed.insert(p.to_owned());
        let item = self.put(
            key,
            format!("point {p} = {origin}  # no position in the AUTOLEV file: at the origin"),
            vec![p.to_owned()],
            vec![origin],
        );
        self.at_origin.insert(p.to_owned(), item);
    }

    fn assign_indexed(&mut self, k: usize, st: &Stmt, lhs: &Lhs, rhs: &Expr) -> Result<(), Located> {
        let up = lhs.name.to_ascii_uppercase();
        if up == "ZERO" {
            self.line(
                k,
                format!("# {}: kane keeps every constraint in its equations", st.text),
            );
            return Ok(());
        }
        let i = match lhs.index.as_slice() {
            [Expr::Num(n, p)] => n.parse::<u32>().map_err(|_| err(*p, "expected a whole-number index"))?,
            _ => return Err(err(lhs.pos, "expected one whole-number index")),
        };
        let kind = match up.as_str() {
            "DEPENDENT" => "dependent",
            "CONFIG" => "config",
            _ => return Err(err(lhs.pos, format!("`{}[...]` is not translated", lhs.name))),
        };
        let v = self.expr(rhs)?;
        let name = self.s.names.fresh(&format!("{kind}{i}"));
        let used = needs(&[&v]);
        let item = self.put(k, format!("constraint {name}: {v} = 0"), vec![name], used);
        if kind == "dependent" {
            self.dependent.insert(i, (item, lhs.pos));
        } else {
            self.config.insert(i, item);
        }
        Ok(())
    }

    fn direction_cosines(&mut self, k: usize, lhs: &Lhs, rows: &[Vec<Expr>], pos: Pos) -> Result<(), Located> {
        let Some((a, b)) = self.s.names.split(&lhs.name, Role::is_frame, Role::is_frame) else {
            return Err(err(
                lhs.pos,
                "a matrix is translated only as direction cosines `N_A = [...]`",
            ));
        };
        if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
            return Err(err(pos, "direction cosines are a 3 by 3 matrix"));
        }
        let a = self.frame(&Expr::Name(a, 0, pos))?;
        let b = self.frame(&Expr::Name(b, 0, pos))?;
        if self.is_oriented(&b.0) {
            return Err(err(lhs.pos, format!("`{}` is oriented already", b.1)));
        }
        let cs: Vec<K> = rows.iter().flatten().map(|e| self.expr(e)).collect::<Result<_, _>>()?;
        let how = format!("dcm({}, {})", a.1, list(&cs));
        let refs: Vec<&K> = cs.iter().collect();
        self.orient(k, b, a, how, &refs);
        Ok(())
    }

    /// What waits for the whole file: frames and points never given a
    /// place, bodies and particles, velocities, and the dependent states.
    fn finish(&mut self) {
        let newtonian = self.s.names.newtonian.clone();
        if newtonian.is_none() {
            self.warn(
                Pos { line: 1, col: 1 },
                "not translated: the file has no NEWTONIAN frame, so its frames and points are left unplaced".into(),
            );
        }
        for (up, key) in self.frames.clone() {
            if !self.is_oriented(&up)
                && let Some(n) = &newtonian
            {
                let f = self.s.names.kane(&up).expect("declared");
                self.put(
                    key,
                    format!("frame {f} = rotate({n}, z, 0)  # not oriented in the AUTOLEV file: fixed in {n}"),
                    vec![f],
                    vec![n.clone()],
                );
            }
        }
        for (up, _) in self.points.clone() {
            let p = self.s.names.kane(&up).expect("declared");
            if !self.placed.contains(&p) {
                self.place_at_origin(&p);
            }
        }
        for (k, p, v, text) in std::mem::take(&mut self.velocities) {
            if v == K::Zero && self.at_origin.contains_key(&p) {
                self.line(
                    k,
                    format!("# {text}: {p} is fixed in the Newtonian frame, as kane derives"),
                );
            } else {
                let mut used = needs(&[&v]);
                used.push(p.clone());
                self.put(k, format!("velocity {p} = {v}"), Vec::new(), used);
            }
        }
        for b in std::mem::take(&mut self.bodies) {
            let f = self.s.names.kane(&b.name).expect("declared");
            let Some((m, mk)) = b.mass else {
                self.warn(b.pos, format!("not translated: body `{f}` has no MASS"));
                continue;
            };
            let (inertia, ik) = b.inertia.unwrap_or_else(|| (vec![K::Num("0".into()); 3], b.key));
            let mut used = needs(&[&m]);
            used.extend(needs(&inertia.iter().collect::<Vec<_>>()));
            used.extend([f.clone(), format!("{f}o")]);
            self.put(
                mk.max(ik),
                format!("body {f} frame {f} center {f}o mass {m} inertia ({})", list(&inertia)),
                Vec::new(),
                used,
            );
        }
        for Particle { name, pos, mass } in std::mem::take(&mut self.particles) {
            let p = self.s.names.kane(&name).expect("declared");
            match mass {
                Some((m, k)) => {
                    let mut used = needs(&[&m]);
                    used.push(p.clone());
                    self.put(k, format!("particle {p} mass {m}"), Vec::new(), used);
                }
                None => self.warn(pos, format!("not translated: particle `{p}` has no MASS")),
            }
        }
        self.default_pairing();
        self.pair_constraints();
        self.dependent_states();
    }

    /// AUTOLEV's dynamics uses `DEPENDENT[i]`, the motion constraint, and
    /// `CONFIG[i]` only to make a start consistent; `.kane` takes the
    /// configuration constraint and differentiates it itself. By AUTOLEV's
    /// habit `DEPENDENT[i]` is `CONFIG[i]`'s derivative; keeping both would
    /// constrain one motion twice.
    fn pair_constraints(&mut self) {
        let mut pairs: Vec<(u32, usize, Pos)> = self
            .config
            .keys()
            .filter_map(|i| self.dependent.get(i).map(|(item, pos)| (*i, *item, *pos)))
            .collect();
        pairs.sort();
        for (i, item, pos) in pairs {
            let it = &mut self.items[item];
            it.lines[0] = format!("# {}  (CONFIG[{i}] stands for it)", it.lines[0]);
            it.defines.clear();
            it.needs.clear();
            self.dependent.remove(&i);
            self.warn(
                pos,
                format!(
                    "DEPENDENT[{i}] is taken to be the time derivative of CONFIG[{i}], \
                     which kane differentiates itself: only CONFIG[{i}] is kept"
                ),
            );
        }
    }

    fn dependent_states(&mut self) {
        let Some((speeds, pos, key)) = self.constrain.take() else {
            return;
        };
        let rows = self.dependent.len() + self.config.len();
        if speeds.len() != rows {
            self.warn(
                pos,
                format!(
                    "not translated: CONSTRAIN names {} dependent speeds for {rows} constraints; \
                     kane chooses the dependent states itself",
                    speeds.len()
                ),
            );
            return;
        }
        // A configuration constraint also fixes a coordinate: the one
        // whose rate is the first dependent speeds.
        let mut states = Vec::new();
        for u in speeds.iter().take(self.config.len()) {
            match self.coordinate_of(u) {
                Some(q) => states.push(q),
                None => {
                    self.warn(
                        pos,
                        format!(
                            "not translated: no coordinate has the rate `{u}`; kane chooses the dependent states itself"
                        ),
                    );
                    return;
                }
            }
        }
        states.extend(speeds);
        // After the constraints, wherever CONSTRAIN stands.
        let mut used: Vec<String> = self
            .dependent
            .values()
            .map(|(i, _)| *i)
            .chain(self.config.values().copied())
            .flat_map(|i| self.items[i].defines.clone())
            .collect();
        used.extend(states.iter().cloned());
        self.put(key, format!("dependent {}", states.join(", ")), Vec::new(), used);
    }

    fn coordinate_of(&self, u: &str) -> Option<String> {
        let own = self.s.rate.iter().find(|(_, s)| *s == u).map(|(q, _)| q.clone());
        let paired = || {
            self.s
                .plan
                .rate_of
                .iter()
                .find(|(_, s)| self.s.names.kane(s).as_deref() == Some(u))
                .map(|(q, _)| q.clone())
        };
        own.or_else(paired).and_then(|q| self.s.names.kane(&q))
    }
}

/// `x`, `y` or `z` for AUTOLEV's axis number.
fn basis(n: &str) -> Option<char> {
    match n {
        "1" => Some('x'),
        "2" => Some('y'),
        "3" => Some('z'),
        _ => None,
    }
}

fn rename_frame(k: K, to: &str) -> K {
    match k {
        K::Axis(_, c) => K::Axis(to.to_owned(), c),
        other => other,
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
