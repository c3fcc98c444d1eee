//! From a checked `.kane` model to equations of motion.
//!
//! [`build`] declares the model's symbols, frames, points, bodies, loads
//! and constraints in a [`System`] and forms Kane's equations. The result,
//! [`Built`], can be evaluated at a state or linearized without compiling
//! anything; [`crate::model::operating`] finds consistent states.

mod lets;
mod listing;
mod lower;
pub mod operating;
mod whole;

use crate::expr::{Expr, ExtFn, SymKind, Symbol};
use crate::linearize::Partition;
use crate::mech::{
    Dyadic, Equations, FrameId, KanesMethod, Load, Particle, PointId, RigidBody, Source, System, Vector,
};
use kane_dsl::Diagnostic;
use kane_dsl::model::{self as m, Kinematic, Orientation, State};

/// A named output, lowered: one expression for a scalar, three components
/// for a vector.
#[derive(Clone, Debug)]
pub struct OutputExpr {
    /// The name.
    pub name: String,
    /// The value or components.
    pub values: Vec<Expr>,
    /// For a vector, the name of the frame of its components.
    pub frame: Option<String>,
}

/// A model's equations with everything needed to evaluate them.
pub struct Built {
    /// The model's name.
    pub name: String,
    /// The frames and points.
    pub system: System,
    /// Each declared frame's id in `system`, in declaration order (the
    /// Newtonian frame first).
    pub frames: Vec<FrameId>,
    /// Each declared point's id in `system`, in declaration order (the
    /// origin first).
    pub points: Vec<PointId>,
    /// Constants, in declaration order.
    pub constants: Vec<Symbol>,
    /// Each constant's default, an expression of earlier constants.
    pub defaults: Vec<Option<Expr>>,
    /// Scalar inputs.
    pub inputs: Vec<Symbol>,
    /// Time.
    pub time: Symbol,
    /// External functions: one per scalar function, three (x, y, z
    /// components) per vector function.
    pub externals: Vec<Vec<ExtFn>>,
    /// Kane's equations.
    pub equations: Equations,
    /// Outputs.
    pub outputs: Vec<OutputExpr>,
    /// The states declared dependent.
    pub partition: Partition,
    /// Initial values (operating point) of states, expressions of constants.
    pub initial: Vec<(Symbol, Expr)>,
    /// The potential energy of gravity and of the springs (the equations'
    /// own potential energy is gravity's alone).
    pub potential_energy: Expr,
    /// The checked model it was built from: names, parameter names and
    /// declaration sites, for documenting generated code.
    pub declared: m::Model,
}

struct Builder {
    system: System,
    constants: Vec<Symbol>,
    coordinates: Vec<Symbol>,
    speeds: Vec<Symbol>,
    inputs: Vec<Symbol>,
    time: Symbol,
    externals: Vec<Vec<ExtFn>>,
    /// The frame of each vector external, resolved when it is used (the
    /// frame may be declared after the builder reads the externals).
    external_frames: Vec<Option<m::FrameRef>>,
    frames: Vec<FrameId>,
    points: Vec<PointId>,
    lets: lets::Lets,
    sums: whole::Sums,
    /// The numbers written as decimals, for the listing to print so.
    decimals: std::cell::RefCell<std::collections::BTreeSet<crate::expr::Number>>,
}

fn symbols(named: &[m::Named], kind: SymKind) -> Vec<Symbol> {
    named.iter().map(|n| Symbol::new(&n.name, kind)).collect()
}

/// Forms the equations of motion of a checked model.
pub fn build(model: &m::Model) -> Result<Built, Box<Diagnostic>> {
    let newtonian = model.frames.first().ok_or_else(|| {
        Diagnostic::error(
            "model",
            kane_dsl::Span::new(kane_dsl::FileId(0), 0..0),
            "the model has no Newtonian frame",
        )
    })?;
    let mut b = Builder {
        system: System::new(&newtonian.name, &model.points[0].name),
        constants: model
            .constants
            .iter()
            .map(|c| Symbol::new(&c.name, SymKind::Constant))
            .collect(),
        coordinates: symbols(&model.coordinates, SymKind::Coordinate),
        speeds: symbols(&model.speeds, SymKind::Speed),
        inputs: symbols(&model.inputs, SymKind::Input),
        time: Symbol::new("t", SymKind::Time),
        externals: Vec::new(),
        external_frames: Vec::new(),
        frames: Vec::new(),
        points: Vec::new(),
        lets: lets::Lets::new(model),
        sums: whole::Sums::new(model),
        decimals: Default::default(),
    };
    b.frames.push(b.system.newtonian());
    b.points.push(b.system.origin());
    for ext in &model.externals {
        b.external(ext)?;
    }
    for f in &model.frames[1..] {
        b.add_frame(f)?;
    }
    // The default pairing q_i' = u_i needs nothing lowered, so it is set
    // before the given angular velocities and velocities: a `dt` in them
    // can then differentiate the coordinates. Explicit kinematics may use
    // `omega` and `vel`, which must see the given ones, so it comes after.
    let paired = model.kinematics.is_empty();
    if paired {
        b.kinematics(model)?;
    }
    for (f, id) in model.frames.iter().zip(b.frames.clone()) {
        if let Some(w) = &f.angular_velocity {
            let w = b.vector(w)?;
            b.system.set_angular_velocity(id, w);
        }
    }
    for p in &model.points[1..] {
        let (from, offset) = p.from.as_ref().expect("only the origin has no base point");
        let r = match offset {
            Some(e) => b.vector(e)?,
            None => Vector::zero(),
        };
        let id = b.system.point(&p.name, b.points[*from], r);
        b.points.push(id);
    }
    for (p, id) in model.points.iter().zip(b.points.clone()) {
        if let Some(v) = &p.velocity {
            let v = b.vector(v)?;
            b.system.set_velocity(id, v);
        }
    }
    if !paired {
        b.kinematics(model)?;
    }
    b.lets.forget();
    let mut equations = b.equations(model)?;
    let outputs = model
        .outputs
        .iter()
        .map(|o| b.output(o))
        .collect::<Result<Vec<_>, _>>()?;
    let state = |s: &State| match *s {
        State::Coordinate(i) => b.coordinates[i],
        State::Speed(i) => b.speeds[i],
    };
    let partition = Partition {
        dependent_coordinates: model
            .dependent
            .iter()
            .filter(|s| matches!(s, State::Coordinate(_)))
            .map(state)
            .collect(),
        dependent_speeds: model
            .dependent
            .iter()
            .filter(|s| matches!(s, State::Speed(_)))
            .map(state)
            .collect(),
    };
    let initial = model
        .initial
        .iter()
        .map(|(s, e)| Ok((state(s), b.scalar(e)?)))
        .collect::<Result<Vec<_>, Box<Diagnostic>>>()?;
    let defaults = model
        .constants
        .iter()
        .map(|c| c.default.as_ref().map(|d| b.scalar(d)).transpose())
        .collect::<Result<Vec<_>, _>>()?;
    let potential_energy = b.potential_energy()?;
    equations.labels = b.let_labels(model)?;
    equations.decimals = b.decimals.take().into_iter().collect();
    Ok(Built {
        name: model.name.clone(),
        system: b.system,
        frames: b.frames,
        points: b.points,
        constants: b.constants,
        defaults,
        inputs: b.inputs,
        time: b.time,
        externals: b.externals,
        equations,
        outputs,
        partition,
        initial,
        potential_energy,
        declared: model.clone(),
    })
}

/// Whether an expression changes with time: it mentions a coordinate, a
/// speed or time.
fn moves(e: Expr) -> bool {
    use crate::expr::Node;
    let node = e.node();
    match &*node {
        Node::Sym(s) => matches!(s.kind(), SymKind::Coordinate | SymKind::Speed | SymKind::Time),
        _ => node.children().iter().any(|&c| moves(c)),
    }
}

impl Builder {
    fn kinematics(&mut self, model: &m::Model) -> Result<(), Box<Diagnostic>> {
        if model.kinematics.is_empty() {
            for (&q, &u) in self.coordinates.clone().iter().zip(&self.speeds.clone()) {
                self.system.set_rate(q, Expr::sym(u));
            }
            return Ok(());
        }
        // Speed definitions may use `omega` and `vel`, which differentiate
        // orientations and positions in time: until `q'` is solved for, each
        // coordinate's rate is its own symbol, so they come out in `q'`.
        for &q in &self.coordinates {
            self.system
                .set_rate(q, Expr::sym(q.rate().expect("coordinates have rates")));
        }
        let mut defs = vec![None; self.speeds.len()];
        for (k, span) in &model.kinematics {
            match k {
                Kinematic::Rate(i, e) => {
                    let rhs = self.scalar(e)?;
                    if self.coordinates.iter().any(|&q| {
                        let rate = q.rate().expect("coordinates have rates");
                        !crate::diff::diff(rhs, rate).is_zero()
                    }) {
                        return Err(Box::new(
                            Diagnostic::error("model", *span, "this rate is defined in terms of coordinate rates")
                                .label("`omega` or `vel` here differentiates the coordinates")
                                .help("write `q' = ...` in speeds, or define the speeds instead: `u = dot(omega(B), B.x)`"),
                        ));
                    }
                    self.system.set_rate(self.coordinates[*i], rhs);
                }
                Kinematic::Speed(i, e) => defs[*i] = Some((self.scalar(e)?, *span)),
            }
        }
        if defs.iter().any(Option::is_some) {
            let span = defs.iter().flatten().next().expect("some").1;
            let exprs: Vec<Expr> = defs.into_iter().map(|d| d.map_or(Expr::zero(), |d| d.0)).collect();
            let (qs, us) = (self.coordinates.clone(), self.speeds.clone());
            self.system
                .speeds_from_rates(&qs, &us, &exprs)
                .map_err(|e| Diagnostic::error("model", span, e.to_string()).label("in these speed definitions"))?;
        }
        Ok(())
    }

    fn external(&mut self, ext: &m::External) -> Result<(), Box<Diagnostic>> {
        let err = |e: crate::Error| Box::new(Diagnostic::error("model", ext.span, e.to_string()));
        let n = ext.params.len();
        let (fns, frame) = match ext.vector_in {
            None => (vec![ExtFn::new(&ext.name, n).map_err(err)?], None),
            Some(f) => (
                ["x", "y", "z"]
                    .iter()
                    .map(|c| ExtFn::new(&format!("{}_{c}", ext.name), n).map_err(err))
                    .collect::<Result<_, _>>()?,
                Some(f),
            ),
        };
        self.externals.push(fns);
        self.external_frames.push(frame);
        Ok(())
    }

    fn add_frame(&mut self, f: &m::Frame) -> Result<(), Box<Diagnostic>> {
        let err = |e: crate::Error| Box::new(Diagnostic::error("model", f.span, e.to_string()));
        let id = match &f.orientation {
            Orientation::Newtonian => {
                return Err(Box::new(Diagnostic::error("model", f.span, "a second Newtonian frame")));
            }
            Orientation::Simple { parent, axis, angle } => {
                let p = self.frames[*parent];
                let mut a = self.vector(axis)?;
                if !self.system.magnitude(&a).is_one() {
                    a = self.system.unit(&a);
                }
                let comps = self.system.express(&a, p);
                // The rotation's angular velocity is `angle' axis` only for an
                // axis fixed in the parent.
                if comps.iter().any(|&c| moves(c)) {
                    return Err(Box::new(
                        Diagnostic::error("model", axis.span, "the rotation axis moves in the parent frame")
                            .label("its components in the parent depend on the state or on time")
                            .help("give the axis in the parent frame's basis, or rotate an intermediate frame first"),
                    ));
                }
                let angle = self.scalar(angle)?;
                self.system.frame_simple(&f.name, p, comps, angle)
            }
            Orientation::Sequence {
                parent,
                body_fixed,
                axes,
                angles,
            } => {
                let p = self.frames[*parent];
                let ang = [
                    self.scalar(&angles[0])?,
                    self.scalar(&angles[1])?,
                    self.scalar(&angles[2])?,
                ];
                if *body_fixed {
                    self.system.frame_body_fixed(&f.name, p, axes, ang).map_err(err)?
                } else {
                    self.system.frame_space_fixed(&f.name, p, axes, ang).map_err(err)?
                }
            }
            Orientation::Dcm { parent, dcm } => {
                let p = self.frames[*parent];
                let mut c = [[Expr::zero(); 3]; 3];
                for (k, e) in dcm.iter().enumerate() {
                    c[k / 3][k % 3] = self.scalar(e)?;
                }
                self.system.frame_dcm(&f.name, p, c)
            }
        };
        self.frames.push(id);
        Ok(())
    }

    fn equations(&self, model: &m::Model) -> Result<Equations, Box<Diagnostic>> {
        let mut km = KanesMethod::new(&self.system, &self.coordinates, &self.speeds);
        for body in &model.bodies {
            km.body(self.rigid_body(body)?);
        }
        for p in &model.particles {
            let point = self.points[p.point];
            km.particle(Particle {
                name: self.system.point_name(point).to_owned(),
                point,
                mass: self.scalar(&p.mass)?,
            });
        }
        // Which of the model's loads each of Kane's loads is (a spring is
        // two forces, one on each end).
        let mut load_of = Vec::new();
        for (k, load) in model.loads.iter().enumerate() {
            for l in self.load(load)? {
                km.load(l);
                load_of.push(k);
            }
        }
        if let Some(g) = &model.gravity {
            km.gravity(self.vector(g)?);
        }
        for c in &model.constraints {
            let e = self.scalar(&c.expr)?;
            match c.kind {
                m::ConstraintKind::Motion => km.motion_constraint(&c.name, e),
                m::ConstraintKind::Configuration => km.configuration_constraint(&c.name, e),
            };
        }
        for p in &model.prescribed {
            let h = self.scalar(&p.value)?;
            km.prescribe(&p.name, self.coordinates[p.coordinate], h);
        }
        // The Newtonian frame's declaration stands for the whole model.
        let span = model.frames[0].span;
        let mut eq = km.equations().map_err(|e| {
            Box::new(
                Diagnostic::error("model", span, e.to_string())
                    .label("while forming the equations of motion")
                    .help("check the kinematical equations and the constraints"),
            )
        })?;
        let entries = eq.sources.mass.iter_mut().flatten().chain(&mut eq.sources.forcing);
        for sources in entries {
            for s in sources.iter_mut() {
                if let Source::Load(k) = s {
                    *k = load_of[*k];
                }
            }
            sources.dedup();
        }
        Ok(eq)
    }

    fn rigid_body(&self, body: &m::Body) -> Result<RigidBody, Box<Diagnostic>> {
        let i: Vec<Expr> = body.inertia.iter().map(|e| self.scalar(e)).collect::<Result<_, _>>()?;
        let frame = self.frames[body.frame];
        Ok(RigidBody {
            name: body.name.clone(),
            frame,
            mass_center: self.points[body.center],
            mass: self.scalar(&body.mass)?,
            inertia: Dyadic::inertia(frame, [i[0], i[1], i[2]], [i[3], i[4], i[5]]),
        })
    }

    fn load(&self, load: &m::Load) -> Result<Vec<Load>, Box<Diagnostic>> {
        Ok(match load {
            m::Load::Force { on, reaction, value } => {
                let f = self.vector(value)?;
                match reaction {
                    None => vec![Load::Force {
                        point: self.points[*on],
                        force: f,
                    }],
                    Some(r) => Load::force_pair(self.points[*on], self.points[*r], f).to_vec(),
                }
            }
            m::Load::Torque { on, reaction, value } => {
                let t = self.vector(value)?;
                match reaction {
                    None => vec![Load::Torque {
                        frame: self.frames[*on],
                        torque: t,
                    }],
                    Some(r) => Load::torque_pair(self.frames[*on], self.frames[*r], t).to_vec(),
                }
            }
            m::Load::Spring {
                a,
                b,
                stiffness,
                length,
            } => {
                let (pa, pb) = (self.points[*a], self.points[*b]);
                let r = self.system.position(pb, pa);
                let len = self.system.magnitude(&r);
                let tension = self.scalar(stiffness)? * (len - self.scalar(length)?);
                // Tension pulls b towards a.
                Load::force_pair(pb, pa, &r * (-tension / len)).to_vec()
            }
            m::Load::Damper { a, b, coefficient } => {
                let (pa, pb) = (self.points[*a], self.points[*b]);
                let r = self.system.position(pb, pa);
                let len = self.system.magnitude(&r);
                let va = self.system.velocity(pa).map_err(|e| self.fail(coefficient, e))?;
                let vb = self.system.velocity(pb).map_err(|e| self.fail(coefficient, e))?;
                let rate = self.system.dot(&(vb - va), &r) / len;
                let force = self.scalar(coefficient)? * rate;
                Load::force_pair(pb, pa, &r * (-force / len)).to_vec()
            }
        })
    }

    fn output(&self, o: &m::Output) -> Result<OutputExpr, Box<Diagnostic>> {
        Ok(match o.frame {
            None => OutputExpr {
                name: o.name.clone(),
                values: vec![self.scalar(&o.value)?],
                frame: None,
            },
            Some(f) => {
                let v = self.vector(&o.value)?;
                let id = self.frames[f];
                OutputExpr {
                    name: o.name.clone(),
                    values: self.system.express(&v, id).to_vec(),
                    frame: Some(self.system.frame_name(id).to_owned()),
                }
            }
        })
    }
}

impl Built {
    /// A diagnostic at the model's source for an evaluation error that a
    /// statement of the model causes, if it is one: a singular block of the
    /// speeds' definitions points at their `kinematics` lines.
    pub fn locate(&self, e: &crate::Error) -> Option<Diagnostic> {
        let crate::Error::SingularKinematics { speeds, .. } = e else {
            return None;
        };
        let index = |name: &String| self.declared.speeds.iter().position(|s| s.name == *name);
        let mut spans = self.declared.kinematics.iter().filter_map(|(k, span)| match k {
            Kinematic::Speed(i, _) if speeds.iter().any(|n| index(n) == Some(*i)) => Some(*span),
            _ => None,
        });
        let first = spans.next()?;
        let d = Diagnostic::error("singular-kinematics", first, e.to_string())
            .label("W is singular at the evaluated state in these definitions");
        Some(
            spans
                .fold(d, |d, s| d.also(s, "and this one"))
                .help("the coordinates' rates are not determined here (a gimbal lock of the angles, say): evaluate at another state or choose other speeds"),
        )
    }
}
