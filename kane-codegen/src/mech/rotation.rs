//! Direction-cosine matrices of simple rotations and rotation sequences.

use crate::Error;
use crate::expr::Expr;

/// A 3×3 matrix of expressions, row-major.
pub type Mat3 = [[Expr; 3]; 3];

/// The identity matrix.
pub fn identity() -> Mat3 {
    let (o, z) = (Expr::one(), Expr::zero());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// `a · b`.
pub fn matmul(a: &Mat3, b: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j]))
}

/// `aᵀ`.
pub fn transpose(a: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

/// `a · v`.
pub fn matvec(a: &Mat3, v: &[Expr; 3]) -> [Expr; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// The matrix `C` with `v_parent = C v_child` for a child frame rotated by
/// `angle` about the unit `axis` (components in the parent), by Rodrigues'
/// formula. For a coordinate axis this is the familiar sparse matrix.
pub fn axis_angle(axis: [Expr; 3], angle: Expr) -> Mat3 {
    let (c, s) = (angle.cos(), angle.sin());
    let k = 1 - c;
    let [x, y, z] = axis;
    [
        [c + x * x * k, x * y * k - z * s, x * z * k + y * s],
        [y * x * k + z * s, c + y * y * k, y * z * k - x * s],
        [z * x * k - y * s, z * y * k + x * s, c + z * z * k],
    ]
}

/// The unit coordinate axis `i` (0, 1, 2 for x, y, z).
pub fn unit_axis(i: usize) -> [Expr; 3] {
    let mut a = [Expr::zero(); 3];
    a[i] = Expr::one();
    a
}

/// Parses a rotation sequence such as `"123"`, `"XYZ"` or `"313"`: three
/// axes, no axis repeated twice in a row. These are the 12 sequences
/// (6 Tait-Bryan, 6 proper Euler).
pub fn parse_sequence(seq: &str) -> Result<[usize; 3], Error> {
    let axes: Vec<usize> = seq
        .chars()
        .map(|c| match c.to_ascii_lowercase() {
            '1' | 'x' => Ok(0),
            '2' | 'y' => Ok(1),
            '3' | 'z' => Ok(2),
            _ => Err(()),
        })
        .collect::<Result<_, _>>()
        .map_err(|_| {
            Error::Model(format!(
                "rotation sequence `{seq}` may only use the axes 1, 2, 3 (or x, y, z)"
            ))
        })?;
    match axes[..] {
        [a, b, c] if a != b && b != c => Ok([a, b, c]),
        _ => Err(Error::Model(format!(
            "rotation sequence `{seq}` must name three axes with no axis twice in a row (like 123 or 313)"
        ))),
    }
}
