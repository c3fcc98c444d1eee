//! Polynomials in one and two variables, with their partial derivatives.

/// The number of coefficients of a two-variable polynomial of total degree `degree`.
pub fn terms2(degree: usize) -> usize {
    (degree + 1) * (degree + 2) / 2
}

/// The exponents `(i, j)` of `u^i w^j` in coefficient order: by total degree, and
/// within a degree from the highest power of `u` down, so `1, u, w, u², u w, w², u³, ...`.
pub fn exponents2(degree: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..=degree).flat_map(|k| (0..=k).rev().map(move |i| (i, k - i)))
}

/// `d^n/dx^n x^i` divided by nothing: the falling factorial `i (i-1) ... (i-n+1)`.
fn falling(i: usize, n: usize) -> f64 {
    if n > i {
        return 0.0;
    }
    ((i - n + 1)..=i).map(|k| k as f64).product()
}

/// `d^n/dx^n x^i` at `x`.
fn dpow(x: f64, i: usize, n: usize) -> f64 {
    if n > i {
        0.0
    } else {
        falling(i, n) * x.powi((i - n) as i32)
    }
}

/// A polynomial `Σ c_k x^k` in one variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly1 {
    /// `c_0, c_1, ...`: the constant first.
    pub coefficients: Vec<f64>,
}

impl Poly1 {
    /// The `n`-th derivative at `x`.
    pub fn eval(&self, x: f64, n: usize) -> f64 {
        // Horner's scheme on the differentiated coefficients keeps high degrees accurate.
        self.coefficients
            .iter()
            .enumerate()
            .skip(n)
            .rev()
            .fold(0.0, |acc, (k, c)| acc * x + c * falling(k, n))
    }

    /// The value and the first two derivatives at `x`, in one Horner pass
    /// that carries the derivatives along (a path's contact needs all three
    /// at every right-hand side).
    pub fn jet(&self, x: f64) -> [f64; 3] {
        let (mut v, mut d, mut half_dd) = (0.0, 0.0, 0.0);
        for c in self.coefficients.iter().rev() {
            half_dd = half_dd * x + d;
            d = d * x + v;
            v = v * x + c;
        }
        [v, d, 2.0 * half_dd]
    }

    /// The degree (the number of coefficients less one).
    pub fn degree(&self) -> usize {
        self.coefficients.len().saturating_sub(1)
    }
}

/// A polynomial `Σ c_ij u^i w^j` in two variables of a given total degree.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly2 {
    degree: usize,
    coefficients: Vec<f64>,
    /// The coefficient of `u^i w^j` at `[i][j]` (zero past the degree),
    /// for [`Poly2::partials`]'s nested Horner scheme (boxed: surfaces
    /// hold several polynomials by value).
    grid: Box<[[f64; 6]; 6]>,
}

impl Poly2 {
    /// A polynomial from its coefficients in the order of [`exponents2`]; `None` if
    /// their number is not [`terms2`]`(degree)` or the degree is above 5.
    pub fn new(degree: usize, coefficients: Vec<f64>) -> Option<Self> {
        (degree <= 5 && coefficients.len() == terms2(degree)).then(|| {
            let mut grid = Box::new([[0.0; 6]; 6]);
            for ((i, j), c) in exponents2(degree).zip(&coefficients) {
                grid[i][j] = *c;
            }
            Self {
                degree,
                coefficients,
                grid,
            }
        })
    }

    /// The total degree.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The coefficients in the order of [`exponents2`].
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// `∂^(nu+nw) / ∂u^nu ∂w^nw` at `(u, w)`.
    pub fn eval(&self, u: f64, w: f64, nu: usize, nw: usize) -> f64 {
        exponents2(self.degree)
            .zip(&self.coefficients)
            .map(|((i, j), c)| c * dpow(u, i, nu) * dpow(w, j, nw))
            .sum()
    }

    /// Every partial `∂^(a+b) / ∂u^a ∂w^b` with `a + b < N` at `(u, w)`, as
    /// `table[a][b]` (zero where `a + b ≥ N`): a contact's gap needs the jet
    /// at every right-hand side, and a levelled polar surface its partials
    /// to third order at the span's edge.
    ///
    /// Horner's scheme in `w` for each power of `u`, carrying the Taylor
    /// coefficients `P_i^(b)(w) / b!`, then in `u` over those, carrying
    /// `∂^a_u / a!`; the factorials go back on at the end.
    pub fn partials<const N: usize>(&self, u: f64, w: f64) -> [[f64; N]; N] {
        let d = self.degree;
        let mut taylor = [[0.0; N]; N];
        for (i, row) in self.grid[..=d].iter().enumerate().rev() {
            let mut in_w = [0.0; N];
            for c in row[..=d - i].iter().rev() {
                for m in (1..N).rev() {
                    in_w[m] = in_w[m] * w + in_w[m - 1];
                }
                in_w[0] = in_w[0] * w + c;
            }
            for (b, p) in in_w.iter().enumerate() {
                for a in (1..N - b).rev() {
                    taylor[a][b] = taylor[a][b] * u + taylor[a - 1][b];
                }
                taylor[0][b] = taylor[0][b] * u + p;
            }
        }
        let factorial = |n: usize| (1..=n).map(|k| k as f64).product::<f64>();
        std::array::from_fn(|a| std::array::from_fn(|b| taylor[a][b] * factorial(a) * factorial(b)))
    }

    /// The value and the first and second partial derivatives at `(u, w)`.
    pub fn jet(&self, u: f64, w: f64) -> Jet2 {
        let t = self.partials::<3>(u, w);
        Jet2 {
            v: t[0][0],
            u: t[1][0],
            w: t[0][1],
            uu: t[2][0],
            uw: t[1][1],
            ww: t[0][2],
        }
    }
}

/// A scalar function of `(u, w)` with its first and second partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Jet2 {
    /// The value.
    pub v: f64,
    /// `∂/∂u`.
    pub u: f64,
    /// `∂/∂w`.
    pub w: f64,
    /// `∂²/∂u²`.
    pub uu: f64,
    /// `∂²/∂u∂w`.
    pub uw: f64,
    /// `∂²/∂w²`.
    pub ww: f64,
}

impl Jet2 {
    /// The first derivative in argument `a` (0 = u, 1 = w).
    pub fn d(&self, a: usize) -> f64 {
        if a == 0 { self.u } else { self.w }
    }

    /// The second derivative in arguments `a` and `b`.
    pub fn dd(&self, a: usize, b: usize) -> f64 {
        match (a, b) {
            (0, 0) => self.uu,
            (1, 1) => self.ww,
            _ => self.uw,
        }
    }
}
