//! Reference implementation of the linearized Whipple bicycle benchmark.
//!
//! Meijaard, Papadopoulos, Ruina & Schwab (2007), "Linearized dynamics equations for the balance and steer of a
//! bicycle: a benchmark and review", Proc. R. Soc. A 463, 1955–1982. The equations of motion are
//!
//! ```text
//! M q'' + v C1 q' + (g K0 + v² K2) q = f,   q = [lean φ, steer δ]
//! ```
//!
//! and the coefficient matrices follow from the Table 1 parameters through the closed-form expressions of the
//! paper's Section 3 / Appendix A (the same route as BicycleParameters' `benchmark_par_to_canonical`). The code is
//! deliberately hand-written and independent of the crate under test so that it can serve as an oracle.

use nalgebra::{Complex, Matrix2, Matrix4};

/// Table 1 parameters of the benchmark bicycle (SI units; x forward, z down, origin at the rear contact point).
///
/// The wheels are assumed rotationally symmetric, so `I_Rzz = I_Rxx` and `I_Fzz = I_Fxx` as in the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Wheel base `w`.
    pub w: f64,
    /// Trail `c`.
    pub c: f64,
    /// Steer axis tilt `λ` (from vertical), in radians.
    pub lambda: f64,
    /// Gravitational acceleration `g`.
    pub g: f64,
    /// Rear wheel radius `r_R`.
    pub r_r: f64,
    /// Rear wheel mass `m_R`.
    pub m_r: f64,
    /// Rear wheel inertia `I_Rxx` (= `I_Rzz`).
    pub i_rxx: f64,
    /// Rear wheel spin inertia `I_Ryy`.
    pub i_ryy: f64,
    /// Rear body and frame mass-centre x coordinate `x_B`.
    pub x_b: f64,
    /// Rear body and frame mass-centre z coordinate `z_B`.
    pub z_b: f64,
    /// Rear body and frame mass `m_B`.
    pub m_b: f64,
    /// Rear body inertia `I_Bxx`.
    pub i_bxx: f64,
    /// Rear body inertia product `I_Bxz`.
    pub i_bxz: f64,
    /// Rear body inertia `I_Byy`.
    pub i_byy: f64,
    /// Rear body inertia `I_Bzz`.
    pub i_bzz: f64,
    /// Front frame (handlebar and fork) mass-centre x coordinate `x_H`.
    pub x_h: f64,
    /// Front frame mass-centre z coordinate `z_H`.
    pub z_h: f64,
    /// Front frame mass `m_H`.
    pub m_h: f64,
    /// Front frame inertia `I_Hxx`.
    pub i_hxx: f64,
    /// Front frame inertia product `I_Hxz`.
    pub i_hxz: f64,
    /// Front frame inertia `I_Hyy`.
    pub i_hyy: f64,
    /// Front frame inertia `I_Hzz`.
    pub i_hzz: f64,
    /// Front wheel radius `r_F`.
    pub r_f: f64,
    /// Front wheel mass `m_F`.
    pub m_f: f64,
    /// Front wheel inertia `I_Fxx` (= `I_Fzz`).
    pub i_fxx: f64,
    /// Front wheel spin inertia `I_Fyy`.
    pub i_fyy: f64,
}

impl Params {
    /// The exact Table 1 values of the benchmark bicycle.
    pub fn benchmark() -> Params {
        Params {
            w: 1.02,
            c: 0.08,
            lambda: std::f64::consts::PI / 10.0,
            g: 9.81,
            r_r: 0.3,
            m_r: 2.0,
            i_rxx: 0.0603,
            i_ryy: 0.12,
            x_b: 0.3,
            z_b: -0.9,
            m_b: 85.0,
            i_bxx: 9.2,
            i_bxz: 2.4,
            i_byy: 11.0,
            i_bzz: 2.8,
            x_h: 0.9,
            z_h: -0.7,
            m_h: 4.0,
            i_hxx: 0.05892,
            i_hxz: -0.00756,
            i_hyy: 0.06,
            i_hzz: 0.00708,
            r_f: 0.35,
            m_f: 3.0,
            i_fxx: 0.1405,
            i_fyy: 0.28,
        }
    }
}

/// Coefficient matrices of `M q'' + v C1 q' + (g K0 + v² K2) q = f`, rows/columns ordered `[lean, steer]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matrices {
    /// Mass matrix `M`.
    pub m: Matrix2<f64>,
    /// Velocity-proportional "damping" matrix `C1` (multiplied by `v`).
    pub c1: Matrix2<f64>,
    /// Gravity-proportional stiffness matrix `K0` (multiplied by `g`).
    pub k0: Matrix2<f64>,
    /// Velocity-squared stiffness matrix `K2` (multiplied by `v²`).
    pub k2: Matrix2<f64>,
}

/// Computes `M`, `C1`, `K0` and `K2` from the Table 1 parameters with the paper's closed-form expressions.
///
/// `Params::g` is not used here: the paper factors `g` out of `K0`, and `state_matrix` takes it separately.
pub fn matrices(p: &Params) -> Matrices {
    let (sin_l, cos_l) = p.lambda.sin_cos();
    // The paper takes the wheels as rotationally symmetric about their spin axes.
    let i_rzz = p.i_rxx;
    let i_fzz = p.i_fxx;
    // The wheel mass centres sit at the hubs, z = -r above each contact point.
    let (x_r, z_r) = (0.0, -p.r_r);
    let (x_f, z_f) = (p.w, -p.r_f);

    // Whole bicycle: total mass, mass centre and inertia about the rear contact point. Pitch is held fixed by the
    // two ground contacts, so no y-axis body inertia (I_Byy, I_Hyy) enters the linearized equations; the wheels'
    // spin inertias appear only through the gyroscopic coefficients S_R and S_F below.
    let m_t = p.m_r + p.m_b + p.m_h + p.m_f;
    let x_t = (x_r * p.m_r + p.x_b * p.m_b + p.x_h * p.m_h + x_f * p.m_f) / m_t;
    let z_t = (z_r * p.m_r + p.z_b * p.m_b + p.z_h * p.m_h + z_f * p.m_f) / m_t;
    let i_txx = p.i_rxx
        + p.i_bxx
        + p.i_hxx
        + p.i_fxx
        + p.m_r * z_r * z_r
        + p.m_b * p.z_b * p.z_b
        + p.m_h * p.z_h * p.z_h
        + p.m_f * z_f * z_f;
    // The wheels' products of inertia vanish by symmetry, so only B and H contribute their own I_xz.
    let i_txz =
        p.i_bxz + p.i_hxz - p.m_r * x_r * z_r - p.m_b * p.x_b * p.z_b - p.m_h * p.x_h * p.z_h - p.m_f * x_f * z_f;
    let i_tzz = i_rzz
        + p.i_bzz
        + p.i_hzz
        + i_fzz
        + p.m_r * x_r * x_r
        + p.m_b * p.x_b * p.x_b
        + p.m_h * p.x_h * p.x_h
        + p.m_f * x_f * x_f;

    // Front assembly A = front frame H + front wheel F: mass, mass centre and inertia about its own mass centre.
    let m_a = p.m_h + p.m_f;
    let x_a = (p.x_h * p.m_h + x_f * p.m_f) / m_a;
    let z_a = (p.z_h * p.m_h + z_f * p.m_f) / m_a;
    let (dx_h, dz_h) = (p.x_h - x_a, p.z_h - z_a);
    let (dx_f, dz_f) = (x_f - x_a, z_f - z_a);
    let i_axx = p.i_hxx + p.i_fxx + p.m_h * dz_h * dz_h + p.m_f * dz_f * dz_f;
    let i_axz = p.i_hxz - p.m_h * dx_h * dz_h - p.m_f * dx_f * dz_f;
    let i_azz = p.i_hzz + i_fzz + p.m_h * dx_h * dx_h + p.m_f * dx_f * dx_f;

    // Steer-axis quantities: u_A is the perpendicular distance of A's mass centre in front of the
    // steer axis; I_λλ, I_λx, I_λz are A's inertias about the steer axis and its couplings to the x and z axes.
    let u_a = (x_a - p.w - p.c) * cos_l - z_a * sin_l;
    let i_ll = m_a * u_a * u_a + i_axx * sin_l * sin_l + 2.0 * i_axz * sin_l * cos_l + i_azz * cos_l * cos_l;
    let i_lx = -m_a * u_a * z_a + i_axx * sin_l + i_axz * cos_l;
    let i_lz = m_a * u_a * x_a + i_axz * sin_l + i_azz * cos_l;

    // μ: ratio of the front-frame yaw rate to the steer rate induced by trail; S_R, S_F, S_T: gyroscopic
    // coefficients of the wheels; S_A: static moment of the front assembly about the steer axis.
    let mu = p.c / p.w * cos_l;
    let s_r = p.i_ryy / p.r_r;
    let s_f = p.i_fyy / p.r_f;
    let s_t = s_r + s_f;
    let s_a = m_a * u_a + mu * m_t * x_t;

    // Coefficient matrices, in the paper's lean/steer ("pd" = φδ) index convention.
    let m_pd = i_lx + mu * i_txz;
    let m = Matrix2::new(i_txx, m_pd, m_pd, i_ll + 2.0 * mu * i_lz + mu * mu * i_tzz);
    let k0 = Matrix2::new(m_t * z_t, -s_a, -s_a, -s_a * sin_l);
    let k2 = Matrix2::new(
        0.0,
        (s_t - m_t * z_t) / p.w * cos_l,
        0.0,
        (s_a + s_f * sin_l) / p.w * cos_l,
    );
    let c1 = Matrix2::new(
        0.0,
        mu * s_t + s_f * cos_l + i_txz / p.w * cos_l - mu * m_t * z_t,
        -(mu * s_t + s_f * cos_l),
        i_lz / p.w * cos_l + mu * (s_a + i_tzz / p.w * cos_l),
    );
    Matrices { m, c1, k0, k2 }
}

/// First-order state matrix `A(v)` for `x = [lean, steer, lean rate, steer rate]`, so that `x' = A x` when `f = 0`.
///
/// # Panics
///
/// If `mats.m` is singular, which it never is for physical parameters.
pub fn state_matrix(mats: &Matrices, g: f64, v: f64) -> Matrix4<f64> {
    let m_inv = mats.m.try_inverse().expect("benchmark mass matrix must be invertible");
    let stiffness = -m_inv * (mats.k0 * g + mats.k2 * (v * v));
    let damping = -m_inv * mats.c1 * v;
    let mut a = Matrix4::zeros();
    a.fixed_view_mut::<2, 2>(0, 2).copy_from(&Matrix2::identity());
    a.fixed_view_mut::<2, 2>(2, 0).copy_from(&stiffness);
    a.fixed_view_mut::<2, 2>(2, 2).copy_from(&damping);
    a
}

/// Eigenvalues of `A(v)` for the parameters `p` at forward speed `v`, as `(re, im)` pairs sorted ascending by
/// real part, then imaginary part.
///
/// Uses nalgebra's real Schur decomposition, which iterates until convergence; for a 4×4 matrix that takes a
/// handful of sweeps and reproduces the published eigenvalues to about 1e-14.
pub fn eigenvalues(p: &Params, v: f64) -> Vec<(f64, f64)> {
    let a = state_matrix(&matrices(p), p.g, v);
    let mut eig: Vec<(f64, f64)> = a
        .complex_eigenvalues()
        .iter()
        .map(|z: &Complex<f64>| (z.re, z.im))
        .collect();
    eig.sort_by(|l, r| l.0.total_cmp(&r.0).then(l.1.total_cmp(&r.1)));
    eig
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coefficient matrices as published in the paper (14 significant digits), row-major.
    const M: [[f64; 2]; 2] = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]];
    const C1: [[f64; 2]; 2] = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]];
    const K0: [[f64; 2]; 2] = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]];
    const K2: [[f64; 2]; 2] = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]];

    /// Published eigenvalues at v = 0, sorted ascending: two pairs of real roots ±(inverted pendulum).
    const EIG_V0: [(f64, f64); 4] = [
        (-5.53094371765393, 0.0),
        (-3.13164324790656, 0.0),
        (3.13164324790656, 0.0),
        (5.53094371765393, 0.0),
    ];
    /// Published eigenvalues at v = 5 m/s, sorted ascending: castor, weave pair, capsize.
    const EIG_V5: [(f64, f64); 4] = [
        (-14.07838969279822, 0.0),
        (-0.77534188219585, -4.46486771378823),
        (-0.77534188219585, 4.46486771378823),
        (-0.32286642900409, 0.0),
    ];

    fn max_matrix_deviation(actual: &Matrix2<f64>, expected: &[[f64; 2]; 2]) -> f64 {
        let mut worst = 0.0_f64;
        for (i, row) in expected.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                worst = worst.max((actual[(i, j)] - e).abs());
            }
        }
        worst
    }

    fn max_eig_deviation(actual: &[(f64, f64)], expected: &[(f64, f64); 4]) -> f64 {
        assert_eq!(actual.len(), expected.len());
        actual
            .iter()
            .zip(expected)
            .map(|(a, e)| (a.0 - e.0).abs().max((a.1 - e.1).abs()))
            .fold(0.0, f64::max)
    }

    #[test]
    fn benchmark_matrices_match_published_values() {
        let mats = matrices(&Params::benchmark());
        for (name, actual, expected) in [
            ("M", &mats.m, &M),
            ("C1", &mats.c1, &C1),
            ("K0", &mats.k0, &K0),
            ("K2", &mats.k2, &K2),
        ] {
            let dev = max_matrix_deviation(actual, expected);
            assert!(dev <= 1e-12, "{name}: max deviation {dev:e}\n{actual}");
        }
    }

    #[test]
    fn benchmark_eigenvalues_at_rest_match_published_values() {
        let eig = eigenvalues(&Params::benchmark(), 0.0);
        let dev = max_eig_deviation(&eig, &EIG_V0);
        assert!(dev <= 1e-11, "v = 0: max deviation {dev:e}, got {eig:?}");
    }

    #[test]
    fn benchmark_eigenvalues_at_5_m_per_s_match_published_values() {
        let eig = eigenvalues(&Params::benchmark(), 5.0);
        let dev = max_eig_deviation(&eig, &EIG_V5);
        assert!(dev <= 1e-11, "v = 5: max deviation {dev:e}, got {eig:?}");
    }

    #[test]
    fn state_matrix_has_kinematic_upper_rows() {
        // The top half of A must only copy the rates; a transposed block would still give the right spectrum.
        let a = state_matrix(&matrices(&Params::benchmark()), 9.81, 3.0);
        let top = a.fixed_view::<2, 4>(0, 0);
        assert_eq!(top, nalgebra::Matrix2x4::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0));
    }
}
