//! Small fixed-size vectors and tensors of the plane problem.
//!
//! Tensors are stored as `[xx, yy, xy]` (tensor components, not engineering shear) and 2×2
//! matrices row-major as `[[a00, a01], [a10, a11]]`.

/// A 2-vector.
pub type Vec2 = [f64; 2];
/// A 2×2 matrix, row-major.
pub type Mat2 = [[f64; 2]; 2];
/// A symmetric tensor `[xx, yy, xy]`.
pub type Sym2 = [f64; 3];

#[inline]
pub fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub fn add(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] + b[0], a[1] + b[1]]
}
#[inline]
pub fn scale(a: Vec2, s: f64) -> Vec2 {
    [a[0] * s, a[1] * s]
}
#[inline]
pub fn dot(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
#[inline]
pub fn norm(a: Vec2) -> f64 {
    dot(a, a).sqrt()
}
/// Rotation by +90°: J a = (−a_y, a_x).
#[inline]
pub fn perp(a: Vec2) -> Vec2 {
    [-a[1], a[0]]
}
#[inline]
pub fn mat_vec(m: &Mat2, v: Vec2) -> Vec2 {
    [m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1]]
}
#[inline]
pub fn mat_mul(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [a[0][0] * b[0][0] + a[0][1] * b[1][0], a[0][0] * b[0][1] + a[0][1] * b[1][1]],
        [a[1][0] * b[0][0] + a[1][1] * b[1][0], a[1][0] * b[0][1] + a[1][1] * b[1][1]],
    ]
}
#[inline]
pub fn transpose(a: &Mat2) -> Mat2 {
    [[a[0][0], a[1][0]], [a[0][1], a[1][1]]]
}
#[inline]
pub fn det(a: &Mat2) -> f64 {
    a[0][0] * a[1][1] - a[0][1] * a[1][0]
}
/// Inverse, or `None` when the matrix is singular relative to its size.
#[inline]
pub fn inverse(a: &Mat2) -> Option<Mat2> {
    let d = det(a);
    let scale = a[0][0].abs().max(a[1][1].abs()).max(a[0][1].abs()).max(a[1][0].abs());
    if !(d.abs() > 1e-12 * scale * scale) || !d.is_finite() {
        return None;
    }
    Some([[a[1][1] / d, -a[0][1] / d], [-a[1][0] / d, a[0][0] / d]])
}
/// Outer product a bᵀ.
#[inline]
pub fn outer(a: Vec2, b: Vec2) -> Mat2 {
    [[a[0] * b[0], a[0] * b[1]], [a[1] * b[0], a[1] * b[1]]]
}
pub const IDENTITY: Mat2 = [[1.0, 0.0], [0.0, 1.0]];
pub const ZERO: Mat2 = [[0.0, 0.0], [0.0, 0.0]];

#[inline]
pub fn mat_add(a: &Mat2, b: &Mat2) -> Mat2 {
    [[a[0][0] + b[0][0], a[0][1] + b[0][1]], [a[1][0] + b[1][0], a[1][1] + b[1][1]]]
}
#[inline]
pub fn mat_scale(a: &Mat2, s: f64) -> Mat2 {
    [[a[0][0] * s, a[0][1] * s], [a[1][0] * s, a[1][1] * s]]
}
/// Symmetric part of a gradient as a tensor `[xx, yy, xy]`.
#[inline]
pub fn sym(g: &Mat2) -> Sym2 {
    [g[0][0], g[1][1], 0.5 * (g[0][1] + g[1][0])]
}
/// A symmetric tensor as a full matrix.
#[inline]
pub fn sym_to_mat(s: Sym2) -> Mat2 {
    [[s[0], s[2]], [s[2], s[1]]]
}
/// `S · A · Sᵀ` for a symmetric tensor (used to mirror tensors across symmetry planes).
#[inline]
pub fn sym_transform(s: &Mat2, a: Sym2) -> Sym2 {
    let m = mat_mul(&mat_mul(s, &sym_to_mat(a)), &transpose(s));
    [m[0][0], m[1][1], 0.5 * (m[0][1] + m[1][0])]
}
/// The reflection across a line with unit normal n: S = I − 2 n nᵀ.
#[inline]
pub fn reflection(n: Vec2) -> Mat2 {
    [[1.0 - 2.0 * n[0] * n[0], -2.0 * n[0] * n[1]], [-2.0 * n[1] * n[0], 1.0 - 2.0 * n[1] * n[1]]]
}

/// a − b for symmetric tensors.
#[inline]
pub fn sub3(a: Sym2, b: Sym2) -> Sym2 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
