//! Vectors as sums of components in several frames, and inertia dyadics.
//!
//! A vector keeps each frame's components separately and is only re-expressed
//! when an operation needs one basis; this is what keeps expressions for long
//! chains compact (the same choice SymPy's `physics.vector` makes).

use super::FrameId;
use crate::expr::Expr;
use std::ops;

/// Three scalar components in one frame's basis.
pub type Components = [Expr; 3];

/// Adds two component triples.
pub fn add3(a: &Components, b: &Components) -> Components {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Scales a component triple.
pub fn scale3(a: &Components, s: Expr) -> Components {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The cross product of two triples in the same basis.
pub fn cross3(a: &Components, b: &Components) -> Components {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The dot product of two triples in the same basis.
pub fn dot3(a: &Components, b: &Components) -> Expr {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A vector: `Σ_F (x_F f1 + y_F f2 + z_F f3)` over frames `F`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Vector {
    /// Components per frame, sorted by frame, no zero triples.
    terms: Vec<(FrameId, Components)>,
}

impl Vector {
    /// The zero vector.
    pub fn zero() -> Vector {
        Vector::default()
    }

    /// `x f1 + y f2 + z f3` in frame `f`.
    pub fn new(f: FrameId, c: Components) -> Vector {
        let mut v = Vector::zero();
        v.push(f, c);
        v
    }

    /// `s` times the `i`-th basis vector of `f` (`i` in 0..3).
    pub fn basis(f: FrameId, i: usize, s: Expr) -> Vector {
        let mut c = [Expr::zero(); 3];
        c[i] = s;
        Vector::new(f, c)
    }

    /// The per-frame components.
    pub fn terms(&self) -> &[(FrameId, Components)] {
        &self.terms
    }

    /// True if every component is zero.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    fn push(&mut self, f: FrameId, c: Components) {
        match self.terms.binary_search_by_key(&f, |t| t.0) {
            Ok(i) => {
                let sum = add3(&self.terms[i].1, &c);
                if sum.iter().all(|e| e.is_zero()) {
                    self.terms.remove(i);
                } else {
                    self.terms[i].1 = sum;
                }
            }
            Err(i) if !c.iter().all(|e| e.is_zero()) => self.terms.insert(i, (f, c)),
            Err(_) => {}
        }
    }

    /// Applies `g` to every component.
    pub fn map(&self, mut g: impl FnMut(Expr) -> Expr) -> Vector {
        let mut v = Vector::zero();
        for (f, c) in &self.terms {
            v.push(*f, [g(c[0]), g(c[1]), g(c[2])]);
        }
        v
    }

    /// Applies a fallible `g` to every component.
    pub fn try_map<E>(&self, mut g: impl FnMut(Expr) -> Result<Expr, E>) -> Result<Vector, E> {
        let mut v = Vector::zero();
        for (f, c) in &self.terms {
            v.push(*f, [g(c[0])?, g(c[1])?, g(c[2])?]);
        }
        Ok(v)
    }

    /// Every scalar in the vector (for dependency checks and evaluation).
    pub fn scalars(&self) -> impl Iterator<Item = Expr> + '_ {
        self.terms.iter().flat_map(|(_, c)| c.iter().copied())
    }
}

impl ops::Add<&Vector> for &Vector {
    type Output = Vector;
    fn add(self, rhs: &Vector) -> Vector {
        let mut v = self.clone();
        for (f, c) in &rhs.terms {
            v.push(*f, *c);
        }
        v
    }
}

impl ops::AddAssign for Vector {
    fn add_assign(&mut self, rhs: Vector) {
        for (f, c) in rhs.terms {
            self.push(f, c);
        }
    }
}

impl ops::Add for Vector {
    type Output = Vector;
    fn add(self, rhs: Vector) -> Vector {
        &self + &rhs
    }
}

impl ops::Sub<&Vector> for &Vector {
    type Output = Vector;
    fn sub(self, rhs: &Vector) -> Vector {
        self + &-rhs
    }
}

impl ops::Sub for Vector {
    type Output = Vector;
    fn sub(self, rhs: Vector) -> Vector {
        &self - &rhs
    }
}

impl ops::Neg for &Vector {
    type Output = Vector;
    fn neg(self) -> Vector {
        self.map(|e| -e)
    }
}

impl ops::Neg for Vector {
    type Output = Vector;
    fn neg(self) -> Vector {
        -&self
    }
}

impl ops::Mul<Expr> for &Vector {
    type Output = Vector;
    fn mul(self, s: Expr) -> Vector {
        self.map(|e| e * s)
    }
}

impl ops::Mul<Expr> for Vector {
    type Output = Vector;
    fn mul(self, s: Expr) -> Vector {
        &self * s
    }
}

impl std::iter::Sum for Vector {
    fn sum<I: Iterator<Item = Vector>>(iter: I) -> Vector {
        iter.fold(Vector::zero(), |a, b| a + b)
    }
}

/// A dyadic given by its matrix in one frame's basis: `Σ_ij D_ij f_i f_j`.
/// Inertia is the case that matters here.
#[derive(Clone, Debug, PartialEq)]
pub struct Dyadic {
    /// The frame whose basis the matrix is written in.
    pub frame: FrameId,
    /// The matrix, row-major.
    pub matrix: [[Expr; 3]; 3],
}

impl Dyadic {
    /// A symmetric inertia dyadic from its moments and products of inertia
    /// (`ixy` etc. are the matrix entries, i.e. already negated products if
    /// the convention demands).
    pub fn inertia(frame: FrameId, [ixx, iyy, izz]: [Expr; 3], [ixy, iyz, izx]: [Expr; 3]) -> Dyadic {
        Dyadic {
            frame,
            matrix: [[ixx, ixy, izx], [ixy, iyy, iyz], [izx, iyz, izz]],
        }
    }

    /// `D · v` for `v` given in the dyadic's frame.
    pub fn dot_components(&self, v: &Components) -> Components {
        let m = &self.matrix;
        [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
    }
}
