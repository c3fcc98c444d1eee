//! Statements: declarations, definitions, loads, constraints.

use super::expr::{LetFacts, constant_only, involves_acceleration, involves_motion};
use super::{Checker, Entity};
use crate::ast::{self, BinOp, InputKind, StmtKind, Target};
use crate::diag::Diagnostic;
use crate::limits::MAX_FAMILY;
use crate::model::*;
use crate::source::Span;
use crate::units::Dim;

const SEQUENCES: &[&str] = &[
    "xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
];

impl Checker {
    pub(super) fn statement(&mut self, s: &ast::Stmt) {
        if self.exhausted {
            return;
        }
        // Energy and momentum are formed from these statements.
        self.whole_forbidden = match &s.kind {
            StmtKind::Kinematics(..) => Some("a kinematical equation"),
            StmtKind::Frame(..) => Some("an orientation"),
            StmtKind::AngularVelocity(..) => Some("an angular velocity"),
            StmtKind::Point(..) => Some("a position"),
            StmtKind::Velocity(..) => Some("a velocity"),
            StmtKind::Body(..) | StmtKind::Particle(..) => Some("a mass or an inertia"),
            StmtKind::Gravity(..) => Some("gravity"),
            StmtKind::Spring(..) => Some("a spring"),
            _ => None,
        };
        match &s.kind {
            StmtKind::Model(id) => {
                if id.span.file == self.root {
                    if let Some((_, first)) = &self.model_name {
                        let first = *first;
                        self.error(
                            Diagnostic::error("duplicate", id.span, "the model is named twice")
                                .label("again here")
                                .also(first, "first here"),
                        );
                    } else {
                        self.model_name = Some((id.text.clone(), id.span));
                    }
                }
            }
            // Top-level includes are spliced in by the loader; one that is
            // still here sits inside a loop.
            StmtKind::Include(_, span) => self.error(
                Diagnostic::error("include-in-loop", *span, "`include` inside a `for` loop")
                    .label("not read")
                    .help("include files at the top level of a file"),
            ),
            StmtKind::Constant(decls) => {
                for d in decls {
                    self.constant(d);
                }
            }
            StmtKind::Coordinate(names) => self.states(names, true),
            StmtKind::Speed(names) => self.states(names, false),
            StmtKind::Kinematics(lhs, rhs) => self.kinematics(lhs, rhs, s.span),
            StmtKind::Input { name, kind, unit } => self.input(name, kind, unit, s.span),
            StmtKind::External {
                name,
                params,
                vector_in,
            } => {
                // With an unknown frame the function is still declared (as
                // a vector in N), so its uses are not reported again.
                let frame = vector_in.as_ref().map(|f| self.frame_ref(f).unwrap_or(0));
                let i = self.model.externals.len();
                if self.define(&name.text, name.span, Entity::External(i)) {
                    self.model.externals.push(External {
                        name: name.text.clone(),
                        params: params.iter().map(|p| p.text.clone()).collect(),
                        vector_in: frame,
                        span: name.span,
                    });
                }
            }
            StmtKind::Newtonian(n, origin) => self.newtonian(n, origin.as_ref()),
            StmtKind::Frame(n, def) => self.frame(n, def),
            StmtKind::AngularVelocity(n, value) => {
                let (Some(f), Some(w)) = (self.frame_ref(n), self.vector(value)) else {
                    return;
                };
                if f == 0 {
                    self.error(
                        Diagnostic::error("wrong-kind", n.span, "the Newtonian frame does not rotate")
                            .label("the Newtonian frame")
                            .help("`angular_velocity A = ...` sets a frame's angular velocity in its parent"),
                    );
                    return;
                }
                self.expect_dim(&w, Some(Dim::TIME.pow(-1)), "an angular velocity");
                self.refuse_inputs(&w, "an angular velocity");
                if self.model.frames[f].angular_velocity.replace(w).is_some() {
                    self.error(
                        Diagnostic::error("duplicate", n.span, "this frame's angular velocity is set twice")
                            .label("again here"),
                    );
                }
            }
            StmtKind::Point(n, def) => self.point(n, def),
            StmtKind::Velocity(n, value) => {
                let (Some(p), Some(v)) = (self.point_ref(n), self.vector(value)) else {
                    return;
                };
                self.expect_dim(&v, Some(Dim::LENGTH.over(Dim::TIME)), "a velocity");
                self.refuse_inputs(&v, "a velocity");
                if self.model.points[p].velocity.replace(v).is_some() {
                    self.error(
                        Diagnostic::error("duplicate", n.span, "this point's velocity is set twice")
                            .label("again here"),
                    );
                }
            }
            StmtKind::Body(n, clauses) => self.body(n, clauses, s.span),
            StmtKind::Particle(n, clauses) => {
                let point = self.point_ref(n);
                let Some(c) = self.clauses("particle", s.span, clauses, &["mass"], &[]) else {
                    return;
                };
                let mass = self.scalar(c["mass"]);
                if let (Some(point), Some(mass)) = (point, mass) {
                    self.expect_dim(&mass, Some(Dim::MASS), "a mass");
                    self.model.particles.push(Particle {
                        point,
                        mass,
                        span: n.span,
                    });
                }
            }
            StmtKind::Force(target, value) => {
                let value = self.vector(value);
                if let (Some((on, reaction)), Some(value)) = (self.target(target, Self::point_ref), value) {
                    self.expect_dim(&value, Some(Dim::FORCE), "a force");
                    self.model.loads.push(Load::Force { on, reaction, value });
                }
            }
            StmtKind::Torque(target, value) => {
                let value = self.vector(value);
                if let (Some((on, reaction)), Some(value)) = (self.target(target, Self::frame_ref), value) {
                    self.expect_dim(&value, Some(Dim::TORQUE), "a torque");
                    self.model.loads.push(Load::Torque { on, reaction, value });
                }
            }
            StmtKind::Gravity(value) => {
                let Some(g) = self.vector(value) else { return };
                self.expect_dim(&g, Some(Dim::LENGTH.over(Dim::TIME.pow(2))), "gravity");
                if self.model.gravity.replace(g).is_some() {
                    self.error(Diagnostic::error("duplicate", s.span, "gravity is set twice").label("again here"));
                }
            }
            StmtKind::Spring(a, b, clauses) => {
                let (pa, pb) = (self.point_ref(a), self.point_ref(b));
                let Some(c) = self.clauses("spring", s.span, clauses, &["stiffness"], &["length"]) else {
                    return;
                };
                let k = self.scalar(c["stiffness"]);
                let l0 = match c.get("length") {
                    Some(e) => self.scalar(e),
                    None => Some(Expr {
                        kind: ExprKind::Num("0".into()),
                        ty: Ty::Scalar,
                        span: s.span,
                    }),
                };
                if let (Some(a), Some(b), Some(stiffness), Some(length)) = (pa, pb, k, l0) {
                    self.expect_dim(&stiffness, Some(Dim::FORCE.over(Dim::LENGTH)), "a stiffness");
                    self.expect_dim(&length, Some(Dim::LENGTH), "a length");
                    self.model.loads.push(Load::Spring {
                        a,
                        b,
                        stiffness,
                        length,
                    });
                }
            }
            StmtKind::Damper(a, b, clauses) => {
                let (pa, pb) = (self.point_ref(a), self.point_ref(b));
                let Some(c) = self.clauses("damper", s.span, clauses, &["coefficient"], &[]) else {
                    return;
                };
                if let (Some(a), Some(b), Some(coefficient)) = (pa, pb, self.scalar(c["coefficient"])) {
                    self.expect_dim(
                        &coefficient,
                        Some(Dim::FORCE.over(Dim::LENGTH.over(Dim::TIME))),
                        "a damping coefficient",
                    );
                    self.model.loads.push(Load::Damper { a, b, coefficient });
                }
            }
            StmtKind::Constraint(n, lhs, rhs) => self.constraint(n, lhs, rhs),
            StmtKind::Prescribe(n, q, value) => {
                let Some(name) = self.concrete(n) else { return };
                let state = self.state_ref(q);
                let value = self.scalar(value);
                let (Some(state), Some(value)) = (state, value) else {
                    return;
                };
                let State::Coordinate(coordinate) = state else {
                    self.error(
                        Diagnostic::error("wrong-kind", q.span, "only a coordinate can be prescribed")
                            .label("this is a speed")
                            .help("prescribe the coordinate; its speed follows"),
                    );
                    return;
                };
                self.expect_dim(&value, self.dims.coordinates[coordinate], "the coordinate");
                if involves_motion(&self.lets, &value) {
                    self.error(
                        Diagnostic::error(
                            "prescribed-motion",
                            value.span,
                            "a prescribed value depends on time and coordinates only",
                        )
                        .label("involves speeds"),
                    );
                    return;
                }
                if self.define(&name, n.span, Entity::Reported) {
                    self.model.prescribed.push(Prescribed {
                        name,
                        coordinate,
                        value,
                        span: n.span,
                    });
                }
            }
            StmtKind::Dependent(names) => {
                for n in names {
                    if let Some(st) = self.state_ref(n) {
                        if self.model.dependent.contains(&st) {
                            self.error(
                                Diagnostic::error("duplicate", n.span, "declared dependent twice").label("again here"),
                            );
                        } else {
                            self.model.dependent.push(st);
                        }
                    }
                }
            }
            StmtKind::Let(n, value) => self.define_let(n, value),
            StmtKind::Output(n, value, frame) => self.output(n, value, frame.as_ref()),
            StmtKind::Initial(n, value) => {
                let (Some(st), Some(v)) = (self.state_ref(n), self.scalar(value)) else {
                    return;
                };
                if !constant_only(&self.lets, &v) {
                    self.error(
                        Diagnostic::error(
                            "initial-not-constant",
                            value.span,
                            "an initial value is computed from constants only",
                        )
                        .label("depends on a state, an input or time"),
                    );
                    return;
                }
                let want = match st {
                    State::Coordinate(i) => self.dims.coordinates[i],
                    State::Speed(i) => self.dims.speeds[i],
                };
                self.expect_dim(&v, want, "the state");
                if self.model.initial.iter().any(|(s, _)| *s == st) {
                    self.error(
                        Diagnostic::error("duplicate", n.span, "this initial value is set twice").label("again here"),
                    );
                    return;
                }
                self.model.initial.push((st, v));
            }
            StmtKind::For { var, from, to, body } => {
                let (Some(a), Some(b)) = (self.integer(from), self.integer(to)) else {
                    return;
                };
                let bounds = from.span.to(to.span);
                if b.saturating_sub(a) >= MAX_FAMILY {
                    self.error(
                        Diagnostic::error("bad-range", bounds, "this loop is too long")
                            .label(format!("{} iterations", i128::from(b) - i128::from(a) + 1))
                            .help(format!("loops run at most {MAX_FAMILY} times")),
                    );
                    return;
                }
                for i in a..=b {
                    if !self.spend_iteration(bounds) {
                        return;
                    }
                    self.loop_vars.push(&var.text, i);
                    for s in body {
                        self.statement(s);
                    }
                    self.loop_vars.pop();
                }
            }
        }
    }

    /// Declares coordinates or speeds (families included).
    fn states(&mut self, names: &[(ast::Name, Option<(String, Span)>)], coordinates: bool) {
        for (n, unit) in names {
            if let Some(ast::Index::One(i)) = &n.index
                && let ast::ExprKind::Num(k) = &i.kind
                && let Ok(k @ 2..) = k.parse::<i64>()
            {
                self.family_of_one.get_or_insert_with(|| (n.base.text.clone(), k));
            }
            let what = if coordinates { "coordinate" } else { "speed" };
            let dim = self.si_unit(unit, what);
            for (name, span) in self.declared(n) {
                let entity = if coordinates {
                    Entity::Coordinate(self.model.coordinates.len())
                } else {
                    Entity::Speed(self.model.speeds.len())
                };
                if self.define(&name, span, entity) {
                    let unit = unit.as_ref().map(|u| u.0.clone());
                    let named = Named { name, unit, span };
                    if coordinates {
                        self.model.coordinates.push(named);
                        self.dims.coordinates.push(dim);
                    } else {
                        self.model.speeds.push(named);
                        self.dims.speeds.push(dim);
                    }
                } else {
                    self.states_refused = true;
                }
            }
        }
    }

    /// What a load acts on, and its reaction for `between A and B` (the
    /// load acts on B, its negative on A).
    fn target(
        &mut self,
        t: &Target,
        resolve: impl Fn(&mut Self, &ast::Name) -> Option<usize>,
    ) -> Option<(usize, Option<usize>)> {
        match t {
            Target::On(x) => Some((resolve(self, x)?, None)),
            Target::Between(a, b) => {
                let (ra, rb) = (resolve(self, a), resolve(self, b));
                Some((rb?, Some(ra?)))
            }
        }
    }

    fn constant(&mut self, d: &ast::ConstDecl) {
        let unit = d.unit.as_ref().and_then(|(text, span)| self.unit(text, *span));
        let default = match &d.value {
            Some(v) => match self.scalar(v) {
                Some(e) if constant_only(&self.lets, &e) => {
                    self.expect_dim(&e, unit.map(|u| u.dim), "the constant's unit");
                    // The default is written in the unit: SI from here on.
                    match &unit {
                        Some(u) if !u.is_si() && !super::dims::numbers_only(&e) => {
                            let at = d.unit.as_ref().map_or(e.span, |u| u.1);
                            self.error(
                                Diagnostic::error(
                                    "unit-not-si",
                                    at,
                                    "a default computed from other constants is in SI already",
                                )
                                .label("not 1 in SI units")
                                .help("give the constant an SI unit, or write its default as a number in this unit"),
                            );
                            None
                        }
                        Some(u) => Some(super::dims::scaled(e, u)),
                        None => Some(e),
                    }
                }
                Some(e) => {
                    self.error(
                        Diagnostic::error(
                            "initial-not-constant",
                            e.span,
                            "a constant's default is computed from constants only",
                        )
                        .label("depends on a state, an input or time"),
                    );
                    None
                }
                None => None,
            },
            None => None,
        };
        for (name, span) in self.declared(&d.name) {
            let i = self.model.constants.len();
            if self.define(&name, span, Entity::Constant(i)) {
                self.dims.constants.push(unit.map(|u| u.dim));
                self.model.constants.push(Constant {
                    name,
                    default: default.clone(),
                    unit: d.unit.as_ref().map(|u| u.0.clone()),
                    span,
                });
            }
        }
    }

    fn kinematics(&mut self, lhs: &ast::Expr, rhs: &ast::Expr, span: Span) {
        self.allow_rates = true;
        let left = match &lhs.kind {
            ast::ExprKind::Rate(n) => self.concrete(n).and_then(|name| match self.lookup(&name, n.span)? {
                Entity::Coordinate(i) => Some(State::Coordinate(i)),
                other => {
                    self.mismatch(n.span, "a coordinate", &name, other);
                    None
                }
            }),
            ast::ExprKind::Name(n) => self.concrete(n).and_then(|name| match self.lookup(&name, n.span)? {
                Entity::Speed(i) => Some(State::Speed(i)),
                other => {
                    self.mismatch(n.span, "a speed", &name, other);
                    None
                }
            }),
            _ => {
                self.error(
                    Diagnostic::error("bad-kinematics", lhs.span, "expected `q' = ...` or `u = ...`")
                        .label("the left side is a coordinate's rate or a speed")
                        .help("write `kinematics q' = u`, or define a speed: `kinematics u = q1' + q2'`"),
                );
                None
            }
        };
        let right = self.scalar(rhs);
        self.allow_rates = false;
        let (Some(left), Some(right)) = (left, right) else {
            return;
        };
        let want = match left {
            State::Coordinate(i) => self.dims.coordinates[i].map(|d| d.over(Dim::TIME)),
            State::Speed(i) => self.dims.speeds[i],
        };
        self.expect_dim(&right, want, "the left side");
        self.refuse_inputs(&right, "a kinematical equation");
        let k = match left {
            State::Coordinate(i) => {
                if involves_rates(&right) {
                    self.error(
                        Diagnostic::error(
                            "bad-kinematics",
                            rhs.span,
                            "`q' = ...` is given in terms of speeds, not rates",
                        )
                        .label("contains a coordinate rate"),
                    );
                    return;
                }
                Kinematic::Rate(i, right)
            }
            State::Speed(i) => Kinematic::Speed(i, right),
        };
        self.model.kinematics.push((k, span));
    }

    fn input(&mut self, name: &ast::Name, kind: &InputKind, unit: &Option<(String, Span)>, span: Span) {
        let dim = self.si_unit(unit, "input");
        let unit = unit.as_ref().map(|u| u.0.clone());
        match kind {
            InputKind::Scalar => {
                for (n, s) in self.declared(name) {
                    let i = self.model.inputs.len();
                    if self.define(&n, s, Entity::Input(i)) {
                        self.dims.inputs.push(dim);
                        self.model.inputs.push(Named {
                            name: n,
                            unit: unit.clone(),
                            span: s,
                        });
                    }
                }
            }
            InputKind::Force { at, frame } | InputKind::Torque { on: at, frame } => {
                let Some(base) = self.concrete(name) else { return };
                let f = self.frame_ref(frame);
                let is_force = matches!(kind, InputKind::Force { .. });
                let target = if is_force {
                    self.point_ref(at).map(Ok)
                } else {
                    self.frame_ref(at).map(Err)
                };
                let (Some(f), Some(target)) = (f, target) else { return };
                let mut terms = Vec::new();
                for (axis, suffix) in ["x", "y", "z"].iter().enumerate() {
                    let n = format!("{base}_{suffix}");
                    let i = self.model.inputs.len();
                    if !self.define(&n, name.span, Entity::Input(i)) {
                        return;
                    }
                    // The components are always "used": the load uses them.
                    self.names.get_mut(&n).expect("just defined").used = true;
                    self.dims.inputs.push(dim);
                    self.model.inputs.push(Named {
                        name: n,
                        unit: unit.clone(),
                        span: name.span,
                    });
                    let component = Expr {
                        kind: ExprKind::Quantity(Quantity::Input(i)),
                        ty: Ty::Scalar,
                        span,
                    };
                    let basis = Expr {
                        kind: ExprKind::Basis(f, axis),
                        ty: Ty::Vector,
                        span,
                    };
                    terms.push((
                        BinOp::Add,
                        Expr {
                            kind: ExprKind::Chain(Box::new(component), vec![(BinOp::Mul, basis)]),
                            ty: Ty::Vector,
                            span,
                        },
                    ));
                }
                let first = terms.remove(0).1;
                let value = Expr {
                    kind: ExprKind::Chain(Box::new(first), terms),
                    ty: Ty::Vector,
                    span,
                };
                self.model.loads.push(match target {
                    Ok(on) => Load::Force {
                        on,
                        reaction: None,
                        value,
                    },
                    Err(on) => Load::Torque {
                        on,
                        reaction: None,
                        value,
                    },
                });
            }
        }
    }

    fn newtonian(&mut self, n: &ast::Name, origin: Option<&ast::Name>) {
        let Some(name) = self.concrete(n) else { return };
        if let Some(first) = self.model.frames.first() {
            let first = first.span;
            self.error(
                Diagnostic::error("duplicate", n.span, "a model has one Newtonian frame")
                    .label("a second one")
                    .also(first, "the Newtonian frame is declared here"),
            );
            return;
        }
        let (oname, ospan) = match origin {
            Some(o) => match self.concrete(o) {
                Some(s) => (s, o.span),
                None => return,
            },
            None => (format!("{name}o"), n.span),
        };
        if !self.define(&name, n.span, Entity::Frame(0)) || !self.define(&oname, ospan, Entity::Point(0)) {
            return;
        }
        // The Newtonian frame and origin are used by definition.
        for k in [&name, &oname] {
            self.names.get_mut(k).expect("just defined").used = true;
        }
        self.model.frames.push(Frame {
            name,
            orientation: Orientation::Newtonian,
            angular_velocity: None,
            span: n.span,
        });
        self.model.points.push(Point {
            name: oname,
            from: None,
            velocity: None,
            span: ospan,
        });
    }

    fn need_newtonian(&mut self, span: Span) -> bool {
        if self.model.frames.is_empty() {
            self.error(
                Diagnostic::error("no-newtonian", span, "no Newtonian frame yet")
                    .label("frames and points are built from the Newtonian frame")
                    .help("start the model with `newtonian N`"),
            );
            return false;
        }
        true
    }

    fn frame(&mut self, n: &ast::Name, def: &ast::Expr) {
        let Some(name) = self.defined(n, "frame") else { return };
        if !self.need_newtonian(n.span) {
            return self.poison(&name, n.span);
        }
        let Some(orientation) = self.orientation(def) else {
            return self.poison(&name, n.span);
        };
        if !self.configuration_of(&orientation, &format!("the orientation of `{name}`")) {
            return self.poison(&name, n.span);
        }
        match &orientation {
            Orientation::Simple { axis, angle, .. } => {
                self.dim(axis);
                self.expect_dim(angle, Some(Dim::NONE), "an angle");
            }
            Orientation::Sequence { angles, .. } => {
                for a in angles {
                    self.expect_dim(a, Some(Dim::NONE), "an angle");
                }
            }
            Orientation::Dcm { dcm, .. } => {
                for c in dcm {
                    self.expect_dim(c, Some(Dim::NONE), "a direction cosine");
                }
            }
            Orientation::Newtonian => {}
        }
        let i = self.model.frames.len();
        if self.define(&name, n.span, Entity::Frame(i)) {
            self.model.frames.push(Frame {
                name,
                orientation,
                angular_velocity: None,
                span: n.span,
            });
        }
    }

    fn orientation(&mut self, def: &ast::Expr) -> Option<Orientation> {
        let help = "a frame is `rotate(P, axis, angle)`, `body_xyz(P, a, b, c)`, `space_zxz(P, a, b, c)` \
                    (any of the 12 sequences) or `dcm(P, c11, c12, ..., c33)`, for a parent frame P";
        let ast::ExprKind::Call(f, args) = &def.kind else {
            self.error(
                Diagnostic::error("bad-frame", def.span, "expected a rotation from a parent frame")
                    .label("not a rotation")
                    .help(help),
            );
            return None;
        };
        let fname = f.base.text.as_str();
        let bad_arity = |c: &mut Checker, usage: &str| {
            c.error(
                Diagnostic::error(
                    "arity",
                    def.span,
                    format!("`{fname}` called with {} arguments", args.len()),
                )
                .label("wrong number of arguments")
                .help(format!("it is used as `{usage}`")),
            );
        };
        let parent = |c: &mut Checker| -> Option<FrameRef> {
            match &args.first()?.kind {
                ast::ExprKind::Name(n) => c.frame_ref(n),
                _ => {
                    c.error(
                        Diagnostic::error("wrong-kind", args[0].span, "expected the parent frame's name")
                            .label("not a name"),
                    );
                    None
                }
            }
        };
        if fname == "rotate" {
            if args.len() != 3 {
                bad_arity(self, "rotate(parent, axis, angle)");
                return None;
            }
            let p = parent(self)?;
            let axis = match &args[1].kind {
                ast::ExprKind::Name(a) if a.index.is_none() && matches!(a.base.text.as_str(), "x" | "y" | "z") => {
                    let k = ["x", "y", "z"].iter().position(|s| *s == a.base.text).expect("matched");
                    Some(Expr {
                        kind: ExprKind::Basis(p, k),
                        ty: Ty::Vector,
                        span: args[1].span,
                    })
                }
                ast::ExprKind::Num(text) => {
                    let parent_name = match &args[0].kind {
                        ast::ExprKind::Name(n) => n.base.text.clone(),
                        _ => "N".to_owned(),
                    };
                    let mut d = Diagnostic::error("scalar-as-vector", args[1].span, "expected an axis, found a number")
                        .label("this is a scalar");
                    d = match crate::autolev::axis_number(text, &parent_name) {
                        Some(hint) => d.help(hint),
                        None => d.help("the axis is a vector, such as `N.z`"),
                    };
                    self.error(d);
                    None
                }
                _ => self.vector(&args[1]),
            };
            let angle = self.scalar(&args[2]);
            return Some(Orientation::Simple {
                parent: p,
                axis: axis?,
                angle: angle?,
            });
        }
        if fname == "dcm" {
            if args.len() != 10 {
                bad_arity(self, "dcm(parent, c11, c12, c13, c21, c22, c23, c31, c32, c33)");
                return None;
            }
            let p = parent(self)?;
            let xs: Vec<Option<Expr>> = args[1..].iter().map(|a| self.scalar(a)).collect();
            return Some(Orientation::Dcm {
                parent: p,
                dcm: xs.into_iter().collect::<Option<_>>()?,
            });
        }
        let seq = fname
            .strip_prefix("body_")
            .map(|s| (true, s))
            .or_else(|| fname.strip_prefix("space_").map(|s| (false, s)));
        match seq {
            Some((body_fixed, axes)) if SEQUENCES.contains(&axes) => {
                if args.len() != 4 {
                    bad_arity(self, &format!("{fname}(parent, a, b, c)"));
                    return None;
                }
                let p = parent(self)?;
                let (a, b, c) = (self.scalar(&args[1]), self.scalar(&args[2]), self.scalar(&args[3]));
                Some(Orientation::Sequence {
                    parent: p,
                    body_fixed,
                    axes: axes.to_owned(),
                    angles: [a?, b?, c?],
                })
            }
            _ => {
                let mut candidates = vec!["rotate".to_owned(), "dcm".to_owned()];
                for s in SEQUENCES {
                    candidates.push(format!("body_{s}"));
                    candidates.push(format!("space_{s}"));
                }
                let mut d = Diagnostic::error("bad-frame", f.span, format!("`{fname}` is not a rotation"))
                    .label("unknown rotation");
                d = match crate::suggest::closest(fname, candidates.iter().map(String::as_str)) {
                    Some(s) => d.help(format!("did you mean `{s}`? ({help})")),
                    None => d.help(help),
                };
                self.error(d);
                None
            }
        }
    }

    fn point(&mut self, n: &ast::Name, def: &ast::Expr) {
        let Some(name) = self.defined(n, "point") else { return };
        if !self.need_newtonian(n.span) {
            return self.poison(&name, n.span);
        }
        let Some((base, offset)) = self.position(def) else {
            return self.poison(&name, n.span);
        };
        if let Some(o) = &offset {
            if !self.configuration(o, &format!("the position of `{name}`")) {
                return self.poison(&name, n.span);
            }
            self.expect_dim(o, Some(Dim::LENGTH), "a position");
        }
        let i = self.model.points.len();
        if self.define(&name, n.span, Entity::Point(i)) {
            self.model.points.push(Point {
                name,
                from: Some((base, offset)),
                velocity: None,
                span: n.span,
            });
        }
    }

    /// `Q`, `Q + r`, `Q - r + s`: the base point and the offset vector.
    fn position(&mut self, e: &ast::Expr) -> Option<(PointRef, Option<Expr>)> {
        match &e.kind {
            ast::ExprKind::Name(n) => Some((self.point_ref(n)?, None)),
            ast::ExprKind::Chain(a, rest) if matches!(rest[0].0, BinOp::Add | BinOp::Sub) => {
                // `(Q + r) + s` nests; `Q + r + s` is one chain.
                let (base, off) = self.position(a)?;
                let mut terms = Vec::with_capacity(rest.len());
                for (op, b) in rest {
                    terms.push((*op, self.vector(b)?));
                }
                let (first, rest) = match off {
                    Some(o) => (o, terms),
                    None => {
                        let (op, r) = terms.remove(0);
                        let r = if op == BinOp::Sub {
                            Expr {
                                span: r.span,
                                ty: Ty::Vector,
                                kind: ExprKind::Neg(Box::new(r)),
                            }
                        } else {
                            r
                        };
                        (r, terms)
                    }
                };
                let Some((_, last)) = rest.last() else {
                    return Some((base, Some(first)));
                };
                let sum = Expr {
                    span: first.span.to(last.span),
                    ty: Ty::Vector,
                    kind: ExprKind::Chain(Box::new(first), rest),
                };
                Some((base, Some(sum)))
            }
            _ => {
                self.error(
                    Diagnostic::error("bad-point", e.span, "expected a point plus or minus vectors")
                        .label("a position starts from a known point")
                        .help("write `point P = O + l*A.x`, where `O` is a point"),
                );
                None
            }
        }
    }

    fn body(&mut self, n: &ast::Name, clauses: &[ast::Clause], span: Span) {
        let Some(name) = self.defined(n, "body") else { return };
        let Some(c) = self.clauses("body", span, clauses, &["frame", "center", "mass", "inertia"], &[]) else {
            return self.poison(&name, n.span);
        };
        let frame = self.name_clause(c["frame"], "a frame").and_then(|f| self.frame_ref(f));
        let center = self.name_clause(c["center"], "a point").and_then(|p| self.point_ref(p));
        let mass = self.scalar(c["mass"]);
        let inertia = self.inertia(c["inertia"]);
        let (Some(frame), Some(center), Some(mass), Some(inertia)) = (frame, center, mass, inertia) else {
            return self.poison(&name, n.span);
        };
        self.expect_dim(&mass, Some(Dim::MASS), "a mass");
        for i in &inertia {
            self.expect_dim(i, Some(Dim::MASS.times(Dim::LENGTH.pow(2))), "an inertia");
        }
        let i = self.model.bodies.len();
        // AUTOLEV names a body and its frame alike (`BODIES A`); allow
        // `body A frame A`, where the name already means the frame.
        let same_as_frame = self.model.frames[frame].name == name;
        if same_as_frame || self.define(&name, n.span, Entity::Body(i)) {
            if let Some(d) = self.names.get_mut(&name) {
                d.used = true;
            }
            self.model.bodies.push(Body {
                name,
                frame,
                center,
                mass,
                inertia,
                span: n.span,
            });
        }
    }

    fn name_clause<'a>(&mut self, e: &'a ast::Expr, what: &str) -> Option<&'a ast::Name> {
        match &e.kind {
            ast::ExprKind::Name(n) => Some(n),
            _ => {
                self.error(
                    Diagnostic::error("wrong-kind", e.span, format!("expected {what}'s name")).label("not a name"),
                );
                None
            }
        }
    }

    fn inertia(&mut self, e: &ast::Expr) -> Option<[Expr; 6]> {
        let ast::ExprKind::Tuple(items) = &e.kind else {
            self.error(
                Diagnostic::error(
                    "bad-inertia",
                    e.span,
                    "expected `(ixx, iyy, izz)` or `(ixx, iyy, izz, ixy, iyz, izx)`",
                )
                .label("central inertia in the body's frame"),
            );
            return None;
        };
        if items.len() != 3 && items.len() != 6 {
            self.error(
                Diagnostic::error(
                    "bad-inertia",
                    e.span,
                    format!("an inertia has 3 or 6 entries, not {}", items.len()),
                )
                .label("(ixx, iyy, izz) or (ixx, iyy, izz, ixy, iyz, izx)"),
            );
            return None;
        }
        let xs: Vec<Option<Expr>> = items.iter().map(|x| self.scalar(x)).collect();
        let mut xs: Vec<Expr> = xs.into_iter().collect::<Option<_>>()?;
        while xs.len() < 6 {
            xs.push(Expr {
                kind: ExprKind::Num("0".into()),
                ty: Ty::Scalar,
                span: e.span,
            });
        }
        xs.try_into().ok()
    }

    fn constraint(&mut self, n: &ast::Name, lhs: &ast::Expr, rhs: &ast::Expr) {
        let Some(name) = self.defined(n, "constraint") else {
            return;
        };
        let (l, r) = (self.scalar(lhs), self.scalar(rhs));
        let (Some(l), Some(r)) = (l, r) else { return };
        self.same_dims(&l, &r);
        let expr = if matches!(&r.kind, ExprKind::Num(s) if s.parse::<f64>() == Ok(0.0)) {
            l
        } else {
            Expr {
                span: l.span.to(r.span),
                ty: Ty::Scalar,
                kind: ExprKind::Chain(Box::new(l), vec![(BinOp::Sub, r)]),
            }
        };
        if involves_acceleration(&self.lets, &expr) {
            self.error(
                Diagnostic::error(
                    "acceleration-constraint",
                    expr.span,
                    "constraints are on positions or velocities",
                )
                .label("involves accelerations")
                .help("write the constraint on positions (holonomic) or on velocities (nonholonomic)"),
            );
            return;
        }
        self.refuse_inputs(&expr, "a constraint");
        let kind = if involves_motion(&self.lets, &expr) {
            ConstraintKind::Motion
        } else {
            ConstraintKind::Configuration
        };
        if self.define(&name, n.span, Entity::Reported) {
            self.model.constraints.push(Constraint {
                name,
                kind,
                expr,
                span: n.span,
            });
        }
    }

    fn define_let(&mut self, n: &ast::Name, value: &ast::Expr) {
        let Some(name) = self.concrete(n) else { return };
        let Some(v) = self.expr(value) else {
            return self.poison(&name, n.span);
        };
        let facts = LetFacts {
            motion: involves_motion(&self.lets, &v),
            acceleration: involves_acceleration(&self.lets, &v),
            constant: constant_only(&self.lets, &v),
            moving: super::configuration::motion(self, &v).map(|(_, why)| why),
            input: super::differentiated::input(self, &v).map(|(_, why)| why),
            whole: whole_used(&self.lets, &v),
        };
        let i = self.model.lets.len();
        if self.define(&name, n.span, Entity::Let(i)) {
            let d = self.dim(&v);
            self.dims.lets.push(d);
            self.lets.push(facts);
            self.model.lets.push(Let {
                name,
                value: v,
                span: n.span,
            });
        }
    }

    fn output(&mut self, n: &ast::Name, value: &ast::Expr, frame: Option<&ast::Name>) {
        let Some(name) = self.defined(n, "output") else { return };
        let v = self.expr(value);
        let f = match frame {
            Some(f) => match self.frame_ref(f) {
                Some(f) => Some(f),
                None => return,
            },
            None => None,
        };
        let Some(v) = v else { return };
        self.dim(&v);
        match (v.ty, f) {
            (Ty::Vector, None) => {
                self.error(
                    Diagnostic::error(
                        "output-frame",
                        value.span,
                        "a vector output needs a frame for its components",
                    )
                    .label("a vector")
                    .help(format!("add the frame: `output {name} = ... in N`")),
                );
                return;
            }
            (Ty::Scalar, Some(_)) => {
                self.error(
                    Diagnostic::error("output-frame", value.span, "a scalar output has no frame")
                        .label("a scalar")
                        .help("remove `in ...`"),
                );
                return;
            }
            _ => {}
        }
        if self.define(&name, n.span, Entity::Reported) {
            self.model.outputs.push(Output {
                name,
                value: v,
                frame: f,
                span: n.span,
            });
        }
    }
}

/// The first energy or momentum an expression uses, if any.
fn whole_used(lets: &[LetFacts], e: &Expr) -> Option<Whole> {
    let go = |x: &Expr| whole_used(lets, x);
    match &e.kind {
        ExprKind::Whole(w) => Some(*w),
        ExprKind::Let(i) => lets[*i].whole,
        ExprKind::Neg(a) | ExprKind::Mag(a) | ExprKind::Unit(a) | ExprKind::Dt(a, _) | ExprKind::Dimensioned(a, _) => {
            go(a)
        }
        ExprKind::Chain(a, rest) => go(a).or_else(|| rest.iter().find_map(|(_, x)| go(x))),
        ExprKind::Pow(a, b) | ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => go(a).or_else(|| go(b)),
        ExprKind::Builtin(_, xs) | ExprKind::External(_, xs) => xs.iter().find_map(go),
        _ => None,
    }
}

/// Whether an expression has a coordinate's rate; an intermediate variable
/// never does, as rates are only allowed in `kinematics`.
fn involves_rates(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Rate(_) => true,
        ExprKind::Neg(a) | ExprKind::Mag(a) | ExprKind::Unit(a) | ExprKind::Dt(a, _) => involves_rates(a),
        ExprKind::Chain(a, rest) => involves_rates(a) || rest.iter().any(|(_, x)| involves_rates(x)),
        ExprKind::Pow(a, b) | ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => involves_rates(a) || involves_rates(b),
        ExprKind::Builtin(_, xs) | ExprKind::External(_, xs) => xs.iter().any(involves_rates),
        _ => false,
    }
}
