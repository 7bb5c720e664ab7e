//! A rigid transform as a rotation matrix and a translation: the
//! representation that makes chained products cheap (no quaternion
//! normalisation, no conversion in the hot loop).

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::ops::Mul;

/// `x -> rot * x + pos`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation.
    pub rot: Matrix3<f64>,
    /// Translation, m.
    pub pos: Vector3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

impl Pose {
    /// The identity.
    pub const IDENTITY: Pose = Pose {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    /// From parts.
    #[inline]
    pub fn new(rot: Matrix3<f64>, pos: Vector3<f64>) -> Self {
        Pose { rot, pos }
    }

    /// A pure translation.
    #[inline]
    pub fn translation(x: f64, y: f64, z: f64) -> Self {
        Pose {
            rot: Matrix3::identity(),
            pos: Vector3::new(x, y, z),
        }
    }

    /// Rotation by `angle` about z.
    #[inline]
    pub fn rot_z(angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Pose {
            rot: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            pos: Vector3::zeros(),
        }
    }

    /// Rotation by `angle` about x.
    #[inline]
    pub fn rot_x(angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Pose {
            rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            pos: Vector3::zeros(),
        }
    }

    /// `self * rot_z(angle)`, with `(sin, cos)` given: mixes two columns.
    #[inline(always)]
    pub fn then_rot_z(&self, s: f64, c: f64) -> Pose {
        let c0 = self.rot.column(0).into_owned();
        let c1 = self.rot.column(1).into_owned();
        let mut rot = self.rot;
        rot.set_column(0, &(c0 * c + c1 * s));
        rot.set_column(1, &(c1 * c - c0 * s));
        Pose { rot, pos: self.pos }
    }

    /// The inverse transform.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// Apply to a point.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot * p + self.pos
    }

    /// The z axis of the frame.
    #[inline]
    pub fn z_axis(&self) -> Vector3<f64> {
        self.rot.column(2).into_owned()
    }

    /// As a homogeneous 4x4 matrix.
    #[inline]
    pub fn to_matrix(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.pos);
        m
    }

    /// Row-major nested arrays, for JSON.
    #[inline]
    pub fn to_rows(&self) -> [[f64; 4]; 4] {
        let m = self.to_matrix();
        let mut r = [[0.0; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = m[(i, j)];
            }
        }
        r
    }

    /// From row-major nested arrays (a homogeneous 4x4), with every
    /// problem at once: an entry that is not finite, a last row other
    /// than `[0, 0, 0, 1]`, a rotation block that is not a rotation
    /// (`|R^T R - I| >= 1e-9` or a reflection).
    pub fn try_from_rows(m: &[[f64; 4]; 4]) -> Result<Pose, Vec<String>> {
        let mut problems = Vec::new();
        if m.iter().flatten().any(|x| !x.is_finite()) {
            problems.push("an entry is not finite".to_owned());
        }
        if m[3] != [0.0, 0.0, 0.0, 1.0] {
            problems.push(format!("row 4 is {:?}, not [0, 0, 0, 1]", m[3]));
        }
        let r = Matrix3::from_fn(|i, j| m[i][j]);
        let off = (r.transpose() * r - Matrix3::identity()).abs().max();
        if off.is_nan() || off >= 1e-9 || r.determinant() < 0.0 {
            problems.push(format!(
                "the rotation block is not a rotation (|R^T R - I| = {off:.1e}, det {:.3})",
                r.determinant()
            ));
        }
        if problems.is_empty() {
            Ok(Pose::new(r, Vector3::new(m[0][3], m[1][3], m[2][3])))
        } else {
            Err(problems)
        }
    }

    /// From a position (m) and URDF's roll, pitch, yaw (rad):
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Pose::new(*r.matrix(), Vector3::new(xyz[0], xyz[1], xyz[2]))
    }

    /// From an isometry.
    #[inline]
    pub fn from_isometry(iso: &Isometry3<f64>) -> Pose {
        Pose {
            rot: *iso.rotation.to_rotation_matrix().matrix(),
            pos: iso.translation.vector,
        }
    }

    /// To an isometry (re-orthonormalising the rotation).
    #[inline]
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let r = Rotation3::from_matrix(&self.rot);
        Isometry3::from_parts(
            Translation3::from(self.pos),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }

    /// Largest elementwise difference of rotation and translation.
    #[inline]
    pub fn max_diff(&self, other: &Pose) -> f64 {
        let r = (self.rot - other.rot).abs().max();
        let p = (self.pos - other.pos).abs().max();
        r.max(p)
    }
}

impl Mul for Pose {
    type Output = Pose;
    #[inline(always)]
    fn mul(self, o: Pose) -> Pose {
        Pose {
            rot: self.rot * o.rot,
            pos: self.rot * o.pos + self.pos,
        }
    }
}

impl Mul<&Pose> for &Pose {
    type Output = Pose;
    #[inline(always)]
    fn mul(self, o: &Pose) -> Pose {
        Pose {
            rot: self.rot * o.rot,
            pos: self.rot * o.pos + self.pos,
        }
    }
}

/// A rotation that is a signed permutation: column j is `col_sign[j]
/// e_{col[j]}`, equivalently row k is `row_sign[k] e_{row[k]}^T`. Every
/// product with it gathers (each result entry reads the one entry it
/// needs) rather than scatters, and the gather's indices are constants in
/// the code: [`Order::with`] picks one of six paths. Gathering at
/// run-time indices instead needs the values in memory first, a store and
/// a load per entry (and scattering stalls the CPU's store forwarding,
/// which once cost CRBA a third of its time).
#[derive(Debug, Clone, Copy, PartialEq)]
struct SignedPerm {
    col: Order,
    col_sign: [f64; 3],
    row: Order,
    row_sign: [f64; 3],
    /// `row_sign[r] row_sign[k]`: the sign of entry (r, k) of `R0 b R0^T`.
    tensor_sign: [[f64; 3]; 3],
}

/// One of the six orders of three axes: `p[k]` is the axis that entry k
/// reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Order {
    Xyz,
    Xzy,
    Yxz,
    Yzx,
    Zxy,
    Zyx,
}

impl Order {
    fn of(p: [usize; 3]) -> Order {
        match p {
            [0, 1, 2] => Order::Xyz,
            [0, 2, 1] => Order::Xzy,
            [1, 0, 2] => Order::Yxz,
            [1, 2, 0] => Order::Yzx,
            [2, 0, 1] => Order::Zxy,
            _ => Order::Zyx,
        }
    }

    /// `f(p)` with this order's indices, one call per order written out:
    /// inlined, each call's indices are constants, so its gathers are
    /// register moves and need no bounds checks.
    #[inline(always)]
    fn with<R>(self, f: impl Fn([usize; 3]) -> R) -> R {
        match self {
            Order::Xyz => f([0, 1, 2]),
            Order::Xzy => f([0, 2, 1]),
            Order::Yxz => f([1, 0, 2]),
            Order::Yzx => f([1, 2, 0]),
            Order::Zxy => f([2, 0, 1]),
            Order::Zyx => f([2, 1, 0]),
        }
    }
}

/// A vector's entries as an array (nalgebra's storage, no copy).
#[inline(always)]
fn entries(v: &Vector3<f64>) -> &[f64; 3] {
    &v.data.0[0]
}

/// A constant joint origin with the fast path that modular assemblies earn:
/// key twists are quarter turns, so most joint origins rotate by a signed
/// permutation of the axes, and composing with one is a column shuffle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOrigin {
    /// The constant transform.
    pub pose: Pose,
    /// The rotation as a signed permutation, when it is one.
    perm: Option<SignedPerm>,
}

impl JointOrigin {
    /// Wrap a pose, detecting a signed-permutation rotation.
    #[inline]
    pub fn new(pose: Pose) -> Self {
        let mut perm = [0usize; 3];
        let mut sign = [0.0; 3];
        for j in 0..3 {
            let col = pose.rot.column(j);
            let Some(k) = (0..3).find(|&k| (col[k].abs() - 1.0).abs() < 1e-12) else {
                return JointOrigin { pose, perm: None };
            };
            if (0..3).any(|m| m != k && col[m].abs() > 1e-12) {
                return JointOrigin { pose, perm: None };
            }
            perm[j] = k;
            sign[j] = col[k].signum();
        }
        let mut row = [0usize; 3];
        let mut row_sign = [0.0; 3];
        for j in 0..3 {
            row[perm[j]] = j;
            row_sign[perm[j]] = sign[j];
        }
        if (0..3).any(|k| !perm.contains(&k)) {
            // Two columns on one axis: not a rotation; the general path.
            return JointOrigin { pose, perm: None };
        }
        // Snap the rotation to the exact permutation it is.
        let mut rot = Matrix3::zeros();
        for j in 0..3 {
            rot[(perm[j], j)] = sign[j];
        }
        JointOrigin {
            pose: Pose { rot, pos: pose.pos },
            perm: Some(SignedPerm {
                col: Order::of(perm),
                col_sign: sign,
                row: Order::of(row),
                row_sign,
                tensor_sign: row_sign.map(|a| row_sign.map(|b| a * b)),
            }),
        }
    }

    /// `t * self.pose * Rz(q)`, with `(s, c) = q.sin_cos()`.
    #[inline(always)]
    pub fn step(&self, t: &Pose, s: f64, c: f64) -> Pose {
        match self.perm {
            Some(sp) => {
                let g = sp.col_sign;
                let cols = &t.rot.data.0;
                let (ac, as_, bc, bs) = (g[0] * c, g[0] * s, g[1] * c, g[1] * s);
                let rot = sp.col.with(|p| {
                    let a = Vector3::from(cols[p[0]]);
                    let b = Vector3::from(cols[p[1]]);
                    Matrix3::from_columns(&[
                        a * ac + b * bs,
                        b * bc - a * as_,
                        Vector3::from(cols[p[2]]) * g[2],
                    ])
                });
                Pose {
                    rot,
                    pos: t.rot * self.pose.pos + t.pos,
                }
            }
            None => (*t * self.pose).then_rot_z(s, c),
        }
    }

    /// `rotation(s, c) * v`: a vector of the joint's body in its parent's
    /// axes, without forming the rotation (a signed permutation costs
    /// nothing but the z turn).
    #[inline(always)]
    pub fn rotate(&self, v: &Vector3<f64>, s: f64, c: f64) -> Vector3<f64> {
        self.origin_vector(&Vector3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z))
    }

    /// `rotation(s, c)^T * v`: a vector of the parent's axes in the joint's
    /// body.
    #[inline(always)]
    pub fn unrotate(&self, v: &Vector3<f64>, s: f64, c: f64) -> Vector3<f64> {
        let w = match self.perm {
            Some(sp) => {
                let (g, v) = (sp.col_sign, entries(v));
                sp.col
                    .with(|p| Vector3::new(g[0] * v[p[0]], g[1] * v[p[1]], g[2] * v[p[2]]))
            }
            None => self.pose.rot.tr_mul(v),
        };
        Vector3::new(c * w.x + s * w.y, c * w.y - s * w.x, w.z)
    }

    /// `R a R^T` with `R = rotation(s, c)`, for any `a`: a body-frame
    /// tensor in the parent's axes. Exact in `a`'s symmetry: a symmetric
    /// `a` gives a symmetric result bit for bit when the origin's rotation
    /// is a signed permutation.
    #[inline(always)]
    pub fn rotate_tensor(&self, a: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
        // Rz a Rz^T first: it mixes x and y only.
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let (xx, xy, yx, yy) = (a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]);
        let b = Matrix3::new(
            cc * xx - cs * (xy + yx) + ss * yy,
            cs * (xx - yy) + cc * xy - ss * yx,
            c * a[(0, 2)] - s * a[(1, 2)],
            cs * (xx - yy) + cc * yx - ss * xy,
            ss * xx + cs * (xy + yx) + cc * yy,
            s * a[(0, 2)] + c * a[(1, 2)],
            c * a[(2, 0)] - s * a[(2, 1)],
            s * a[(2, 0)] + c * a[(2, 1)],
            a[(2, 2)],
        );
        self.origin_tensor(&b)
    }

    /// `R0 v` for the origin's constant rotation `R0` (the joint's turn
    /// left out): for a signed permutation, the entries moved and signed.
    #[inline(always)]
    pub fn origin_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match self.perm {
            Some(sp) => {
                let (g, v) = (sp.row_sign, entries(v));
                sp.row
                    .with(|q| Vector3::new(g[0] * v[q[0]], g[1] * v[q[1]], g[2] * v[q[2]]))
            }
            None => self.pose.rot * v,
        }
    }

    /// `R0 b R0^T` for the origin's constant rotation `R0` (the joint's
    /// turn left out): for a signed permutation, the entries moved and
    /// signed, no arithmetic.
    #[inline(always)]
    pub fn origin_tensor(&self, b: &Matrix3<f64>) -> Matrix3<f64> {
        match self.perm {
            Some(sp) => {
                // Column-major storage: entry (r, k) is cols[k][r].
                let (g, cols) = (&sp.tensor_sign, &b.data.0);
                sp.row
                    .with(|q| Matrix3::from_fn(|r, k| g[r][k] * cols[q[k]][q[r]]))
            }
            None => self.pose.rot * b * self.pose.rot.transpose(),
        }
    }

    /// [`Self::rotate_tensor`] for a symmetric `a`: six entries computed,
    /// the result exactly symmetric.
    #[inline(always)]
    pub fn rotate_symmetric(&self, a: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
        self.origin_symmetric(&JointOrigin::turn_symmetric(a, s, c))
    }

    /// `Rz(q) a Rz(q)^T` for a symmetric `a` (upper entries read), with
    /// `(s, c) = q.sin_cos()`: the joint's own turn alone, six entries
    /// formed, the result exactly symmetric.
    #[inline(always)]
    pub fn turn_symmetric(a: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let (xx, xy, yy) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
        let (xz, yz) = (a[(0, 2)], a[(1, 2)]);
        let bxx = cc * xx - 2.0 * cs * xy + ss * yy;
        let byy = ss * xx + 2.0 * cs * xy + cc * yy;
        let bxy = cs * (xx - yy) + (cc - ss) * xy;
        let bxz = c * xz - s * yz;
        let byz = s * xz + c * yz;
        Matrix3::new(bxx, bxy, bxz, bxy, byy, byz, bxz, byz, a[(2, 2)])
    }

    /// [`Self::origin_tensor`] for a symmetric `b`: six entries formed
    /// (for a signed permutation, gathered and mirrored), the result
    /// exactly symmetric.
    #[inline(always)]
    pub fn origin_symmetric(&self, b: &Matrix3<f64>) -> Matrix3<f64> {
        match self.perm {
            Some(sp) => {
                let (g, cols) = (&sp.tensor_sign, &b.data.0);
                sp.row.with(|q| {
                    let e = |r: usize, k: usize| g[r][k] * cols[q[k]][q[r]];
                    let (xy, xz, yz) = (e(0, 1), e(0, 2), e(1, 2));
                    Matrix3::new(e(0, 0), xy, xz, xy, e(1, 1), yz, xz, yz, e(2, 2))
                })
            }
            None => {
                let r = self.pose.rot * b * self.pose.rot.transpose();
                (r + r.transpose()) * 0.5
            }
        }
    }

    /// `self.pose.rot * Rz(q)`: the rotation of the joint's body in its
    /// parent's frame.
    #[inline(always)]
    pub fn rotation(&self, s: f64, c: f64) -> Matrix3<f64> {
        match self.perm {
            // Row k is row_sign[k] times row row[k] of Rz(q).
            Some(sp) => {
                let g = sp.row_sign;
                let rz = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
                sp.row.with(|q| Matrix3::from_fn(|r, k| g[r] * rz[q[r]][k]))
            }
            None => self.pose.then_rot_z(s, c).rot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The turns without a rotation matrix equal the products with one
    /// (`pose.rot * Rz(q)` by matrix multiplication), for every one of the
    /// 24 quarter-turn rotations (the catalog's ports: six axis orders,
    /// four sign patterns each) and for a general origin.
    #[test]
    fn joint_origin_turns_equal_the_rotation_products() {
        use std::f64::consts::FRAC_PI_2;
        let general = Pose::rot_x(0.3) * Pose::rot_z(-1.1) * Pose::translation(0.1, -0.2, 0.3);
        let mut origins = vec![(JointOrigin::new(general), false)];
        let mut seen: Vec<Matrix3<f64>> = Vec::new();
        for (i, j, k) in
            (0..4).flat_map(|i| (0..4).flat_map(move |j| (0..4).map(move |k| (i, j, k))))
        {
            let turn = |n: i32| n as f64 * FRAC_PI_2;
            let pose = Pose::rot_z(turn(i))
                * Pose::rot_x(turn(j))
                * Pose::rot_z(turn(k))
                * Pose::translation(0.1, 0.05, 0.2);
            let o = JointOrigin::new(pose);
            if !seen.iter().any(|r| (r - o.pose.rot).abs().max() < 1e-9) {
                seen.push(o.pose.rot);
                origins.push((o, true));
            }
        }
        assert_eq!(seen.len(), 24, "the quarter-turn rotations");
        let v = Vector3::new(0.3, -1.7, 2.2);
        let a = Matrix3::new(1.0, 0.2, -0.3, 0.4, 2.0, 0.5, -0.6, 0.7, 3.0);
        let t = Pose::rot_z(0.4) * Pose::rot_x(-0.8) * Pose::translation(0.3, -0.1, 0.7);
        for (origin, is_perm) in origins {
            assert_eq!(origin.perm.is_some(), is_perm);
            assert!((origin.pose.rot.determinant() - 1.0).abs() < 1e-12);
            for q in [0.0, 0.7, -2.9] {
                let (s, c) = f64::sin_cos(q);
                let r = origin.pose.rot * Pose::rot_z(q).rot;
                assert!((origin.rotation(s, c) - r).abs().max() < 1e-15);
                assert!((origin.rotate(&v, s, c) - r * v).abs().max() < 1e-15);
                assert!((origin.unrotate(&v, s, c) - r.transpose() * v).abs().max() < 1e-15);
                let r0 = origin.pose.rot;
                assert!((origin.origin_vector(&v) - r0 * v).abs().max() < 1e-15);
                assert!(
                    (origin.origin_tensor(&a) - r0 * a * r0.transpose())
                        .abs()
                        .max()
                        < 1e-14
                );
                let want = r * a * r.transpose();
                assert!((origin.rotate_tensor(&a, s, c) - want).abs().max() < 1e-14);
                let sym = a + a.transpose();
                let want = r * sym * r.transpose();
                let got = origin.rotate_symmetric(&sym, s, c);
                assert!((got - want).abs().max() < 1e-14);
                assert_eq!(got, got.transpose());
                let rz = Pose::rot_z(q).rot;
                let got = JointOrigin::turn_symmetric(&sym, s, c);
                assert!((got - rz * sym * rz.transpose()).abs().max() < 1e-14);
                assert_eq!(got, got.transpose());
                let got = origin.origin_symmetric(&sym);
                assert!((got - r0 * sym * r0.transpose()).abs().max() < 1e-14);
                assert_eq!(got, got.transpose());
                let want = t * origin.pose * Pose::rot_z(q);
                let got = origin.step(&t, s, c);
                assert!((got.rot - want.rot).abs().max() < 1e-15);
                assert!((got.pos - want.pos).abs().max() < 1e-15);
            }
        }
    }
}
