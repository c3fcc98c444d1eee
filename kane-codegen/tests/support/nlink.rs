//! A planar chain of `n` identical uniform rods built with the mech API.
//!
//! Link `i` (1-based) turns by `qi` about N's z axis relative to link `i-1`
//! (link 1 relative to N, from the downward vertical: each link's axis is
//! `-y` of its own frame). Link `i` is hinged at the far end of link `i-1`,
//! link 1 at the origin. Every link is a rigid body of mass `m`, length `l`,
//! mass centre at its midpoint and central inertia `diag(m l²/12, 0, m l²/12)`
//! in its frame (a thin rod along its y axis). Gravity is `-g` along N's y.

// Each includer (tests, bench) uses a different subset of these items.
#![allow(dead_code)]

use kane_codegen::mech::{Dyadic, Equations, FrameId, KanesMethod, PointId, RigidBody, System, Vector};
use kane_codegen::{Expr, SymKind, Symbol};

/// The chain's equations and the symbols needed to evaluate them.
pub struct Chain {
    /// The equations of motion from Kane's method.
    pub eq: Equations,
    /// Link mass.
    pub m: Symbol,
    /// Link length.
    pub l: Symbol,
    /// Gravitational acceleration.
    pub g: Symbol,
    /// Relative joint angles `q1..qn`.
    pub q: Vec<Symbol>,
    /// Joint rates `u1..un`, `qi' = ui`.
    pub u: Vec<Symbol>,
}

/// The symbols `m`, `l`, `g`, `q1..qn`, `u1..un` (interned in the calling
/// thread's arena).
pub fn symbols(n: usize) -> (Symbol, Symbol, Symbol, Vec<Symbol>, Vec<Symbol>) {
    let m = Symbol::new("m", SymKind::Constant);
    let l = Symbol::new("l", SymKind::Constant);
    let g = Symbol::new("g", SymKind::Constant);
    let q = (1..=n)
        .map(|i| Symbol::new(&format!("q{i}"), SymKind::Coordinate))
        .collect();
    let u = (1..=n).map(|i| Symbol::new(&format!("u{i}"), SymKind::Speed)).collect();
    (m, l, g, q, u)
}

/// The kinematic model of the chain, before Kane's method.
pub struct Model {
    /// Frames and points, with `qi' = ui` declared.
    pub sys: System,
    /// The frame of each link.
    pub frames: Vec<FrameId>,
    /// The mass centre of each link.
    pub centres: Vec<PointId>,
    /// Link mass.
    pub m: Symbol,
    /// Link length.
    pub l: Symbol,
    /// Gravitational acceleration.
    pub g: Symbol,
    /// Relative joint angles `q1..qn`.
    pub q: Vec<Symbol>,
    /// Joint rates `u1..un`.
    pub u: Vec<Symbol>,
}

/// Builds the frames and points of the `n`-link chain.
pub fn model(n: usize) -> Model {
    assert!(n >= 1, "a chain needs at least one link");
    let (m, l, g, q, u) = symbols(n);
    let le = Expr::sym(l);
    let z_axis = [Expr::zero(), Expr::zero(), Expr::one()];

    let mut sys = System::default();
    for (&qi, &ui) in q.iter().zip(&u) {
        sys.set_rate(qi, Expr::sym(ui));
    }
    let mut frames: Vec<FrameId> = Vec::with_capacity(n);
    let mut centres: Vec<PointId> = Vec::with_capacity(n);
    let mut parent_frame = sys.newtonian();
    let mut joint = sys.origin();
    for (i, &qi) in q.iter().enumerate() {
        let k = i + 1;
        let a = sys.frame_simple(&format!("A{k}"), parent_frame, z_axis, Expr::sym(qi));
        let centre = sys.point(&format!("G{k}"), joint, Vector::basis(a, 1, -le / 2));
        let tip = sys.point(&format!("P{}", k + 1), joint, Vector::basis(a, 1, -le));
        frames.push(a);
        centres.push(centre);
        parent_frame = a;
        joint = tip;
    }
    Model {
        sys,
        frames,
        centres,
        m,
        l,
        g,
        q,
        u,
    }
}

/// Kane's method on the model: one rigid body per link and gravity.
pub fn equations(model: &Model) -> Equations {
    let (me, le, ge) = (Expr::sym(model.m), Expr::sym(model.l), Expr::sym(model.g));
    let i_rod = me * le.powi(2) / 12;
    let mut km = KanesMethod::new(&model.sys, &model.q, &model.u);
    for (k, (&a, &centre)) in model.frames.iter().zip(&model.centres).enumerate() {
        km.body(RigidBody {
            name: format!("A{}", k + 1),
            frame: a,
            mass_center: centre,
            mass: me,
            inertia: Dyadic::inertia(a, [i_rod, Expr::zero(), i_rod], [Expr::zero(); 3]),
        });
    }
    km.gravity(Vector::basis(model.sys.newtonian(), 1, -ge));
    km.equations().expect("the chain is a consistent model")
}

/// Builds the `n`-link chain and forms its equations with Kane's method.
pub fn chain(n: usize) -> Chain {
    let model = model(n);
    let eq = equations(&model);
    let Model { m, l, g, q, u, .. } = model;
    Chain { eq, m, l, g, q, u }
}
