//! Forward kinematics and the geometric Jacobian. No allocation: callers
//! hand in the output buffers.

use crate::model::Model;
use crate::pose::Pose;
use nalgebra::{Matrix6xX, Vector3};

impl Model {
    /// The tool centre point's pose in the root frame.
    ///
    /// # Panics
    /// If `q.len()` is not [`Model::dof`].
    #[inline]
    pub fn tool_pose(&self, q: &[f64]) -> Pose {
        assert_eq!(q.len(), self.origins.len(), "one joint value per joint");
        let mut t = Pose::IDENTITY;
        for (x, &qi) in self.origins.iter().zip(q) {
            let (s, c) = crate::trig::sin_cos(qi);
            t = x.step(&t, s, c);
        }
        t * self.tool
    }

    /// Frames of bodies 1..=n (joint frames turned by q) in the root frame,
    /// into `frames[0..n]`; returns the tool pose.
    ///
    /// # Panics
    /// If `q.len()` is not [`Model::dof`] or `frames` is shorter.
    pub fn body_frames(&self, q: &[f64], frames: &mut [Pose]) -> Pose {
        assert_eq!(q.len(), self.origins.len(), "one joint value per joint");
        let mut t = Pose::IDENTITY;
        for ((x, &qi), f) in self.origins.iter().zip(q).zip(frames.iter_mut()) {
            let (s, c) = crate::trig::sin_cos(qi);
            t = x.step(&t, s, c);
            *f = t;
        }
        t * self.tool
    }

    /// The root-frame pose of every part (URDF link), into `out`, using
    /// `frames` (at least n long) as scratch.
    ///
    /// # Panics
    /// If a buffer is too short or `q` has the wrong length.
    pub fn part_poses(&self, q: &[f64], frames: &mut [Pose], out: &mut [Pose]) {
        self.body_frames(q, frames);
        for (p, o) in self.parts.iter().zip(out.iter_mut()) {
            *o = if p.body == 0 {
                p.offset
            } else {
                frames[p.body - 1] * p.offset
            };
        }
    }

    /// The 6 x n geometric Jacobian of the tool centre point in the root
    /// frame, linear rows first, into `j`; returns the tool pose.
    ///
    /// Column i is `[z_i x (p_tool - p_i); z_i]`, with z_i and p_i the axis
    /// and origin of joint i.
    ///
    /// # Panics
    /// If `q` or `j` has the wrong size.
    #[inline]
    pub fn jacobian(&self, q: &[f64], j: &mut Matrix6xX<f64>) -> Pose {
        let n = self.origins.len();
        assert_eq!(q.len(), n, "one joint value per joint");
        assert_eq!(j.ncols(), n, "the Jacobian has one column per joint");
        let mut t = Pose::IDENTITY;
        for (i, (x, &qi)) in self.origins.iter().zip(q).enumerate() {
            let (s, c) = crate::trig::sin_cos(qi);
            t = x.step(&t, s, c);
            let z = t.rot.column(2);
            let mut col = j.column_mut(i);
            col[0] = t.pos.x;
            col[1] = t.pos.y;
            col[2] = t.pos.z;
            col[3] = z[0];
            col[4] = z[1];
            col[5] = z[2];
        }
        let tool = t * self.tool;
        for i in 0..n {
            let mut col = j.column_mut(i);
            let d = tool.pos - Vector3::new(col[0], col[1], col[2]);
            let z = Vector3::new(col[3], col[4], col[5]);
            let v = z.cross(&d);
            col[0] = v.x;
            col[1] = v.y;
            col[2] = v.z;
        }
        tool
    }

    /// Axis lines of all joints at configuration `q`: `(point, direction)` in
    /// the root frame, into `out`.
    pub fn axes(&self, q: &[f64], out: &mut [(Vector3<f64>, Vector3<f64>)]) {
        let mut t = Pose::IDENTITY;
        for ((x, &qi), o) in self.origins.iter().zip(q).zip(out.iter_mut()) {
            let (s, c) = crate::trig::sin_cos(qi);
            t = x.step(&t, s, c);
            *o = (t.pos, t.z_axis());
        }
    }
}
