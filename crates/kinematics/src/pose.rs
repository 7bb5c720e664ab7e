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

/// A constant joint origin with the fast path that modular assemblies earn:
/// key twists are quarter turns, so most joint origins rotate by a signed
/// permutation of the axes, and composing with one is a column shuffle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointOrigin {
    /// The constant transform.
    pub pose: Pose,
    /// `rot` column j is `sign[j] * e_{perm[j]}`, when it is.
    perm: Option<([usize; 3], [f64; 3])>,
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
        // Snap the rotation to the exact permutation it is.
        let mut rot = Matrix3::zeros();
        for j in 0..3 {
            rot[(perm[j], j)] = sign[j];
        }
        JointOrigin {
            pose: Pose { rot, pos: pose.pos },
            perm: Some((perm, sign)),
        }
    }

    /// `t * self.pose * Rz(q)`, with `(s, c) = q.sin_cos()`.
    #[inline(always)]
    pub fn step(&self, t: &Pose, s: f64, c: f64) -> Pose {
        match self.perm {
            Some((p, g)) => {
                let a = t.rot.column(p[0]);
                let b = t.rot.column(p[1]);
                let (ac, as_, bc, bs) = (g[0] * c, g[0] * s, g[1] * c, g[1] * s);
                let rot = Matrix3::from_columns(&[
                    a * ac + b * bs,
                    b * bc - a * as_,
                    t.rot.column(p[2]) * g[2],
                ]);
                Pose {
                    rot,
                    pos: t.rot * self.pose.pos + t.pos,
                }
            }
            None => (*t * self.pose).then_rot_z(s, c),
        }
    }

    /// `self.pose.rot * Rz(q)`: the rotation of the joint's body in its
    /// parent's frame.
    #[inline(always)]
    pub fn rotation(&self, s: f64, c: f64) -> Matrix3<f64> {
        match self.perm {
            Some((p, g)) => {
                let mut r = Matrix3::zeros();
                // Column j of the permutation is g[j] e_{p[j]}.
                r[(p[0], 0)] = g[0] * c;
                r[(p[1], 0)] = g[1] * s;
                r[(p[0], 1)] = -g[0] * s;
                r[(p[1], 1)] = g[1] * c;
                r[(p[2], 2)] = g[2];
                r
            }
            None => self.pose.then_rot_z(s, c).rot,
        }
    }
}
