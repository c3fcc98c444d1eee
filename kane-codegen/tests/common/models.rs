//! Models used by more than one test file.

use super::{axis, constant, coordinate, speed};
use kane_codegen::mech::{Dyadic, Equations, FrameId, KanesMethod, Load, Particle, PointId, RigidBody, System, Vector};
use kane_codegen::{Expr, SymKind, Symbol};

/// A particle of mass `m` on a massless rod of length `l`, angle `q` from
/// the downward vertical, `q' = u`, gravity `-g` along N's y axis.
pub struct Pendulum {
    pub sys: System,
    pub bob: PointId,
    pub m: Symbol,
    pub l: Symbol,
    pub g: Symbol,
    pub q: Symbol,
    pub u: Symbol,
}

impl Pendulum {
    pub fn new() -> Pendulum {
        let (m, _) = constant("m");
        let (l, le) = constant("l");
        let (g, _) = constant("g");
        let (q, qe) = coordinate("q");
        let (u, ue) = speed("u");
        let mut sys = System::default();
        sys.set_rate(q, ue);
        let n = sys.newtonian();
        let a = sys.frame_simple("A", n, axis(2), qe);
        let bob = sys.point("P", sys.origin(), Vector::basis(a, 1, -le));
        Pendulum {
            sys,
            bob,
            m,
            l,
            g,
            q,
            u,
        }
    }

    /// Kane's method with the bob and gravity, ready for more loads or
    /// constraints.
    pub fn kane(&self) -> KanesMethod<'_> {
        let mut km = KanesMethod::new(&self.sys, &[self.q], &[self.u]);
        km.particle(Particle {
            name: "P".into(),
            point: self.bob,
            mass: Expr::sym(self.m),
        });
        km.gravity(Vector::basis(self.sys.newtonian(), 1, -Expr::sym(self.g)));
        km
    }
}

/// A cart on a rail (`x`, with the height `y` held at 0 by the configuration
/// constraint `rail`) carrying a pole of length `L` with its mass `mp` at
/// the tip, at angle `theta` from the upward vertical so the bob is at
/// `(x + L sin θ, L cos θ)`. The input `F` pushes the cart along x.
pub struct CartPole {
    pub eq: Equations,
    pub mc: Symbol,
    pub mp: Symbol,
    pub l: Symbol,
    pub g: Symbol,
    pub f: Symbol,
    pub q: [Symbol; 3],
    pub u: [Symbol; 3],
}

impl CartPole {
    pub fn new() -> CartPole {
        let (mc, mce) = constant("M");
        let (mp, mpe) = constant("mp");
        let (l, le) = constant("L");
        let (g, ge) = constant("g");
        let f = Symbol::new("F", SymKind::Input);
        let (x, xe) = coordinate("x");
        let (y, ye) = coordinate("y");
        let (th, the) = coordinate("theta");
        let (ux, uxe) = speed("ux");
        let (uy, uye) = speed("uy");
        let (ut, ute) = speed("ut");
        let mut sys = System::default();
        sys.set_rate(x, uxe);
        sys.set_rate(y, uye);
        sys.set_rate(th, ute);
        let n = sys.newtonian();
        let cart = sys.point(
            "cart",
            sys.origin(),
            &Vector::basis(n, 0, xe) + &Vector::basis(n, 1, ye),
        );
        let pole = sys.frame_simple("P", n, axis(2), -the);
        let bob = sys.point("bob", cart, Vector::basis(pole, 1, le));
        let mut km = KanesMethod::new(&sys, &[x, y, th], &[ux, uy, ut]);
        km.particle(Particle {
            name: "cart".into(),
            point: cart,
            mass: mce,
        });
        km.particle(Particle {
            name: "bob".into(),
            point: bob,
            mass: mpe,
        });
        km.gravity(Vector::basis(n, 1, -ge));
        km.load(Load::Force {
            point: cart,
            force: Vector::basis(n, 0, Expr::sym(f)),
        });
        km.configuration_constraint("rail", ye);
        let eq = km.equations().unwrap();
        CartPole {
            eq,
            mc,
            mp,
            l,
            g,
            f,
            q: [x, y, th],
            u: [ux, uy, ut],
        }
    }
}

/// A uniform disk of mass `m` and radius `r` on the ground plane z = 0:
/// coordinates yaw, lean, spin (simple rotations about z, x, y) and the
/// centre's x, y, z; speeds `u1..u3` the disk's angular velocity in the lean
/// frame L and `u4..u6` the centre's velocity in N. Three motion
/// constraints (multipliers `Fx`, `Fy`, `Fz`: the contact force in N) stop
/// the disk's material point at the contact from slipping.
pub struct RollingDisk {
    pub sys: System,
    pub eq: Equations,
    pub disk: FrameId,
    pub lean_frame: FrameId,
    pub m: Symbol,
    pub r: Symbol,
    pub g: Symbol,
    pub q: Vec<Symbol>,
    pub u: Vec<Symbol>,
}

impl RollingDisk {
    pub fn new() -> RollingDisk {
        let (m, me) = constant("m");
        let (r, re) = constant("r");
        let (g, ge) = constant("g");
        let q: Vec<Symbol> = ["yaw", "lean", "spin", "x", "y", "z"]
            .iter()
            .map(|s| coordinate(s).0)
            .collect();
        let u: Vec<Symbol> = (1..=6).map(|k| speed(&format!("u{k}")).0).collect();
        let (qe, ue): (Vec<Expr>, Vec<Expr>) = (
            q.iter().map(|&s| Expr::sym(s)).collect(),
            u.iter().map(|&s| Expr::sym(s)).collect(),
        );
        let rate = |k: usize| Expr::sym(q[k].rate().unwrap());
        let mut sys = System::default();
        let n = sys.newtonian();
        for &qk in &q {
            sys.set_rate(qk, Expr::sym(qk.rate().unwrap()));
        }
        let yaw = sys.frame_simple("Y", n, axis(2), qe[0]);
        let lean_frame = sys.frame_simple("L", yaw, axis(0), qe[1]);
        let disk = sys.frame_simple("D", lean_frame, axis(1), qe[2]);
        let w = sys.express(&sys.omega(disk).unwrap(), lean_frame);
        sys.speeds_from_rates(&q, &u, &[w[0], w[1], w[2], rate(3), rate(4), rate(5)])
            .unwrap();
        let center = sys.point("Dmc", sys.origin(), Vector::new(n, [qe[3], qe[4], qe[5]]));
        let contact = sys.point("C", center, Vector::basis(lean_frame, 2, -re));
        sys.set_velocity(center, Vector::new(n, [ue[3], ue[4], ue[5]]));
        let (axial, diametral) = (me * re.powi(2) / 2, me * re.powi(2) / 4);
        let inertia = Dyadic::inertia(disk, [diametral, axial, diametral], [Expr::zero(); 3]);
        let eq = {
            let mut km = KanesMethod::new(&sys, &q, &u);
            km.body(RigidBody {
                name: "D".into(),
                frame: disk,
                mass_center: center,
                mass: me,
                inertia,
            });
            km.gravity(Vector::basis(n, 2, -ge));
            // The material point of the disk at the contact (fixed in D), not
            // the geometric contact point that travels round the rim.
            let vc = sys.v2pts(disk, center, contact).unwrap();
            for (k, name) in ["Fx", "Fy", "Fz"].iter().enumerate() {
                km.motion_constraint(name, sys.dot(&vc, &Vector::basis(n, k, Expr::one())));
            }
            km.equations().unwrap()
        };
        RollingDisk {
            sys,
            eq,
            disk,
            lean_frame,
            m,
            r,
            g,
            q,
            u,
        }
    }
}

/// A point mass `m` free in the vertical plane: coordinates `x`, `y` in N,
/// speeds `ux`, `uy`, gravity `-g` along y. Tests add the constraint that
/// makes it a pendulum or a bead on a wire.
pub struct PlanarPoint {
    pub sys: System,
    pub point: PointId,
    pub m: Symbol,
    pub g: Symbol,
    pub q: [Symbol; 2],
    pub u: [Symbol; 2],
}

impl PlanarPoint {
    pub fn new() -> PlanarPoint {
        let (m, _) = constant("m");
        let (g, _) = constant("g");
        let (x, xe) = coordinate("x");
        let (y, ye) = coordinate("y");
        let (ux, uxe) = speed("ux");
        let (uy, uye) = speed("uy");
        let mut sys = System::default();
        sys.set_rate(x, uxe);
        sys.set_rate(y, uye);
        let n = sys.newtonian();
        let point = sys.point("P", sys.origin(), &Vector::basis(n, 0, xe) + &Vector::basis(n, 1, ye));
        PlanarPoint {
            sys,
            point,
            m,
            g,
            q: [x, y],
            u: [ux, uy],
        }
    }

    /// Kane's method with the mass and gravity.
    pub fn kane(&self) -> KanesMethod<'_> {
        let mut km = KanesMethod::new(&self.sys, &self.q, &self.u);
        km.particle(Particle {
            name: "P".into(),
            point: self.point,
            mass: Expr::sym(self.m),
        });
        km.gravity(Vector::basis(self.sys.newtonian(), 1, -Expr::sym(self.g)));
        km
    }
}
