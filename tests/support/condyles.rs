//! Circular femoral condyles for the planar knee: contact points and
//! normals as exact functions of flexion, with every derivative, for both
//! the interpreter (`Env`) and the generated code's `Host`.

use kane::codegen::eval::Env;
use kane::codegen::{ExtFn, Symbol};

/// One femoral condyle: a circle of radius `r` about `centre`, touched at
/// the angle `rate * flexion` (the lateral condyle rolls back at its own
/// rate). Its contact point is `centre + r n` with normal
/// `n = (sin(k φ), -cos(k φ), 0)`, so `n · dc/dφ = 0`.
#[derive(Clone, Copy)]
pub struct Condyle {
    /// The circle's centre in N.
    pub centre: [f64; 2],
    /// The radius.
    pub r: f64,
    /// How fast the contact angle turns with flexion.
    pub rate: f64,
}

impl Condyle {
    /// The `d`-th derivative in φ of the normal's component `axis`.
    pub fn normal(&self, axis: usize, d: usize, phi: f64) -> f64 {
        let k = self.rate;
        let a = k * phi;
        // Derivatives of sin cycle through cos, -sin, -cos; of -cos through sin, cos, -sin.
        let (s, c) = (a.sin(), a.cos());
        let kd = k.powi(d as i32);
        match (axis, d % 4) {
            (0, 0) => s,
            (0, 1) => kd * c,
            (0, 2) => -kd * s,
            (0, _) => -kd * c,
            (1, 0) => -c,
            (1, 1) => kd * s,
            (1, 2) => kd * c,
            (1, _) => -kd * s,
            _ => 0.0,
        }
    }

    /// The `d`-th derivative in φ of the contact point's component `axis`.
    pub fn point(&self, axis: usize, d: usize, phi: f64) -> f64 {
        let base = if d == 0 && axis < 2 { self.centre[axis] } else { 0.0 };
        base + self.r * self.normal(axis, d, phi)
    }
}

/// The two condyles of the planar knee.
pub struct Host {
    /// The medial condyle.
    pub medial: Condyle,
    /// The lateral condyle.
    pub lateral: Condyle,
}

impl Host {
    /// Component `axis` of the `d`-th derivative of the function `name`.
    pub fn component(&self, name: &str, axis: usize, d: usize, phi: f64) -> Option<f64> {
        Some(match name {
            "medial_point" => self.medial.point(axis, d, phi),
            "medial_normal" => self.medial.normal(axis, d, phi),
            "lateral_point" => self.lateral.point(axis, d, phi),
            "lateral_normal" => self.lateral.normal(axis, d, phi),
            _ => return None,
        })
    }

    /// The vector function `name` and its first two derivatives in φ.
    pub fn jet(&self, name: &str, phi: f64) -> [[f64; 3]; 3] {
        std::array::from_fn(|d| {
            std::array::from_fn(|axis| self.component(name, axis, d, phi).expect("a condyle function"))
        })
    }
}

impl Env for Host {
    fn symbol(&self, _: Symbol) -> Option<f64> {
        None
    }

    fn external(&self, f: ExtFn, partials: &[u8], args: &[f64]) -> Option<f64> {
        let name = f.name();
        let (fun, axis) = name.rsplit_once('_')?;
        let axis = ["x", "y", "z"].iter().position(|a| *a == axis)?;
        self.component(fun, axis, partials.len(), args[0])
    }
}
