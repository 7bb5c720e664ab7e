//! Rigid-body dynamics of a serial model: RNEA (inverse dynamics with
//! gravity), CRBA (the joint-space mass matrix), gravity and Coriolis terms,
//! and forward dynamics. All scratch is allocated once, in [`Rigid::new`];
//! no call allocates.
//!
//! RNEA runs in body frames (Luh, Walker and Paul): velocities and
//! accelerations forward from the base, with gravity entered as an upward
//! base acceleration, forces backward from the tool. CRBA runs in the root
//! frame: for a unit acceleration of joint i, the composite body i..n turns
//! about joint i's axis, and `M_ji` is the moment about joint j's axis that
//! this needs.

use mrr_kinematics::{JointOrigin, MassProps, Model, Pose};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Standard gravity, m/s^2.
pub const G0: f64 = 9.80665;

/// A payload at the tool centre point: a point mass, optionally with inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// kg.
    pub mass: f64,
    /// Centre of mass in the tool frame, m.
    pub com: Vector3<f64>,
    /// Inertia about its centre of mass, tool-frame axes, kg m^2.
    pub inertia: Matrix3<f64>,
}

impl Payload {
    /// The thesis's end-point wrist: 30 lb (13.6 kg) at the tool centre point
    /// (sections 5.1 and 5.2), as a point mass.
    pub const THESIS_WRIST_KG: f64 = 13.6;

    /// A point mass at the tool centre point.
    pub fn point(mass: f64) -> Self {
        Payload {
            mass,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }
}

/// Scratch and constants for the dynamics of one model.
#[derive(Debug, Clone)]
pub struct Rigid {
    n: usize,
    origins: Vec<JointOrigin>,
    sc: Vec<(f64, f64)>,
    mass: Vec<f64>,
    com: Vec<Vector3<f64>>,
    inertia: Vec<Matrix3<f64>>,
    tool: Pose,
    gravity: Vector3<f64>,
    // Scratch, one entry per body (index 0 unused for some).
    rot: Vec<Matrix3<f64>>,
    f: Vec<Vector3<f64>>,
    m: Vec<Vector3<f64>>,
    world: Vec<Pose>,
    /// Per joint, root frame: axis direction z and its moment p x z.
    axis: Vec<(Vector3<f64>, Vector3<f64>)>,
    cm: Vec<f64>,
    cc: Vec<Vector3<f64>>,
    ci: Vec<Matrix3<f64>>,
    mass_matrix: DMatrix<f64>,
    rhs: DVector<f64>,
}

/// `r i r^T` for symmetric `i`, computing the six distinct entries.
fn rotate_symmetric(r: &Matrix3<f64>, i: &Matrix3<f64>) -> Matrix3<f64> {
    let a = r * i;
    let e =
        |k: usize, l: usize| a[(k, 0)] * r[(l, 0)] + a[(k, 1)] * r[(l, 1)] + a[(k, 2)] * r[(l, 2)];
    let (xx, xy, xz, yy, yz, zz) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

fn skew_sq(d: &Vector3<f64>) -> Matrix3<f64> {
    // |d|^2 I - d d^T: the parallel-axis term per unit mass.
    Matrix3::identity() * d.norm_squared() - d * d.transpose()
}

impl Rigid {
    /// The dynamics of `model` with an optional payload, under gravity
    /// `(0, 0, -G0)` in the root frame (the URDF's root link).
    pub fn new(model: &Model, payload: Option<&Payload>) -> Self {
        let n = model.dof();
        let mut bodies: Vec<MassProps> = model.bodies[1..].to_vec();
        let tool = *model.tool_offset();
        if let (Some(p), Some(last)) = (payload, bodies.last_mut()) {
            let in_body = MassProps {
                mass: p.mass,
                com: p.com,
                inertia: p.inertia,
            }
            .transformed(&tool);
            *last = last.combine(&in_body);
        }
        Rigid {
            n,
            origins: model.joint_origins().to_vec(),
            sc: vec![(0.0, 1.0); n],
            mass: bodies.iter().map(|b| b.mass).collect(),
            com: bodies.iter().map(|b| b.com).collect(),
            inertia: bodies.iter().map(|b| b.inertia).collect(),
            tool,
            gravity: Vector3::new(0.0, 0.0, -G0),
            rot: vec![Matrix3::identity(); n],
            f: vec![Vector3::zeros(); n],
            m: vec![Vector3::zeros(); n],
            world: vec![Pose::IDENTITY; n],
            axis: vec![(Vector3::zeros(), Vector3::zeros()); n],
            cm: vec![0.0; n],
            cc: vec![Vector3::zeros(); n],
            ci: vec![Matrix3::zeros(); n],
            mass_matrix: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Gravity in the root frame, m/s^2.
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Set gravity in the root frame (zero for tests of pure inertia).
    pub fn set_gravity(&mut self, g: Vector3<f64>) {
        self.gravity = g;
    }

    /// Mass properties of moving body i (1-based as joints), payload included.
    pub fn body(&self, i: usize) -> MassProps {
        MassProps {
            mass: self.mass[i],
            com: self.com[i],
            inertia: self.inertia[i],
        }
    }

    fn rotations(&mut self, q: &[f64]) {
        for i in 0..self.n {
            let (s, c) = q[i].sin_cos();
            self.sc[i] = (s, c);
            self.rot[i] = self.origins[i].rotation(s, c);
        }
    }

    /// Inverse dynamics: the joint torques for `q, qd, qdd`, gravity included,
    /// into `tau`.
    ///
    /// # Panics
    /// If a slice is not `dof()` long.
    pub fn rnea(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        assert!(
            q.len() == self.n && qd.len() == self.n && qdd.len() == self.n && tau.len() == self.n
        );
        self.rotations(q);
        self.rnea_with_rotations(qd, qdd, true, tau);
    }

    fn rnea_with_rotations(
        &mut self,
        qd: &[f64],
        qdd: &[f64],
        with_gravity: bool,
        tau: &mut [f64],
    ) {
        let z = Vector3::z();
        let (mut w, mut wd) = (Vector3::zeros(), Vector3::zeros());
        let mut a = if with_gravity {
            -self.gravity
        } else {
            Vector3::zeros()
        };
        for i in 0..self.n {
            let rt = self.rot[i].transpose();
            let p = self.origins[i].pose.pos;
            let a_i = rt * (a + wd.cross(&p) + w.cross(&w.cross(&p)));
            let w_in = rt * w;
            let w_i = w_in + z * qd[i];
            let wd_i = rt * wd + w_in.cross(&(z * qd[i])) + z * qdd[i];
            let c = self.com[i];
            let ac = a_i + wd_i.cross(&c) + w_i.cross(&w_i.cross(&c));
            self.f[i] = ac * self.mass[i];
            let iw = self.inertia[i] * w_i;
            self.m[i] = self.inertia[i] * wd_i + w_i.cross(&iw);
            (w, wd, a) = (w_i, wd_i, a_i);
        }
        let (mut f_next, mut n_next) = (Vector3::zeros(), Vector3::zeros());
        for i in (0..self.n).rev() {
            let (fc, nc) = if i + 1 < self.n {
                let r = &self.rot[i + 1];
                let fc = r * f_next;
                (fc, r * n_next + self.origins[i + 1].pose.pos.cross(&fc))
            } else {
                (Vector3::zeros(), Vector3::zeros())
            };
            let f_i = self.f[i] + fc;
            let n_i = self.m[i] + nc + self.com[i].cross(&self.f[i]);
            tau[i] = n_i.z;
            f_next = f_i;
            n_next = n_i;
        }
    }

    /// The gravity torques `g(q)`, into `tau`.
    pub fn gravity_torques(&mut self, q: &[f64], tau: &mut [f64]) {
        assert!(q.len() == self.n && tau.len() == self.n);
        self.rotations(q);
        self.rnea_at_rest_acceleration(None, true, tau);
    }

    /// RNEA with qdd = 0 (and qd = 0 when `qd` is `None`) on the current
    /// rotations: the rhs buffer lends its zeros, so nothing allocates.
    fn rnea_at_rest_acceleration(
        &mut self,
        qd: Option<&[f64]>,
        with_gravity: bool,
        tau: &mut [f64],
    ) {
        let mut zeros = std::mem::take(&mut self.rhs);
        zeros.fill(0.0);
        self.rnea_with_rotations(
            qd.unwrap_or(zeros.as_slice()),
            zeros.as_slice(),
            with_gravity,
            tau,
        );
        self.rhs = zeros;
    }

    /// The Coriolis and centrifugal torques `C(q, qd) qd`, into `tau`.
    pub fn coriolis(&mut self, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        assert!(q.len() == self.n && qd.len() == self.n && tau.len() == self.n);
        self.rotations(q);
        self.rnea_at_rest_acceleration(Some(qd), false, tau);
    }

    /// The bias torques `C(q, qd) qd + g(q)`, into `tau`.
    pub fn bias(&mut self, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        assert!(q.len() == self.n && qd.len() == self.n && tau.len() == self.n);
        self.rotations(q);
        self.rnea_at_rest_acceleration(Some(qd), true, tau);
    }

    /// The joint-space mass matrix `M(q)`, by CRBA; the returned reference
    /// is to internal storage, valid until the next call.
    pub fn mass_matrix(&mut self, q: &[f64]) -> &DMatrix<f64> {
        assert_eq!(q.len(), self.n);
        self.rotations(q);
        self.crba_with_rotations();
        &self.mass_matrix
    }

    fn crba_with_rotations(&mut self) {
        let n = self.n;
        let mut t = Pose::IDENTITY;
        for i in 0..n {
            let (s, c) = self.sc[i];
            t = self.origins[i].step(&t, s, c);
            self.world[i] = t;
        }
        // Composite bodies i..n as spatial inertias at the root origin, from
        // the tip: mass m, first moment h = m c, rotational inertia about
        // the origin J = sum(I_k + m_k (|c_k|^2 1 - c_k c_k^T)).
        let (mut m, mut h, mut j0) = (0.0, Vector3::zeros(), Matrix3::zeros());
        for i in (0..n).rev() {
            let w = &self.world[i];
            let mi = self.mass[i];
            let ci = w.transform_point(&self.com[i]);
            j0 += rotate_symmetric(&w.rot, &self.inertia[i]) + skew_sq(&ci) * mi;
            h += ci * mi;
            m += mi;
            self.cm[i] = m;
            self.cc[i] = h;
            self.ci[i] = j0;
        }
        // Joint i's unit motion: angular z_i, origin velocity u_i = p_i x z_i.
        // The composite's force at the origin is n0 = J z + h x u, f = m u + z x h,
        // and M_ji = z_j . n0 + u_j . f (the power of that force on joint j).
        for i in 0..n {
            let zi = self.world[i].z_axis();
            self.axis[i] = (zi, self.world[i].pos.cross(&zi));
        }
        for i in 0..n {
            let (zi, ui) = self.axis[i];
            let n0 = self.ci[i] * zi + self.cc[i].cross(&ui);
            let f = ui * self.cm[i] + zi.cross(&self.cc[i]);
            for j in 0..=i {
                let (zj, uj) = &self.axis[j];
                let mij = zj.dot(&n0) + uj.dot(&f);
                self.mass_matrix[(j, i)] = mij;
                self.mass_matrix[(i, j)] = mij;
            }
        }
    }

    /// Forward dynamics: `qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))`, into `qdd`.
    /// Returns `false` if `M` is not positive definite (never, for a
    /// physical model).
    pub fn forward(&mut self, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) -> bool {
        assert!(
            q.len() == self.n && qd.len() == self.n && tau.len() == self.n && qdd.len() == self.n
        );
        self.rotations(q);
        self.crba_with_rotations();
        // qdd doubles as the bias buffer.
        self.rnea_at_rest_acceleration(Some(qd), true, qdd);
        for i in 0..self.n {
            self.rhs[i] = tau[i] - qdd[i];
        }
        let ok = cholesky_solve(&mut self.mass_matrix, &mut self.rhs);
        qdd.copy_from_slice(self.rhs.as_slice());
        ok
    }

    /// The root-frame position of every body's centre of mass and the
    /// potential energy `-sum m_i g . c_i` at `q`.
    pub fn potential_energy(&mut self, q: &[f64]) -> f64 {
        self.rotations(q);
        let mut t = Pose::IDENTITY;
        let mut e = 0.0;
        for i in 0..self.n {
            t = Pose {
                rot: t.rot * self.rot[i],
                pos: t.rot * self.origins[i].pose.pos + t.pos,
            };
            e -= self.mass[i] * self.gravity.dot(&t.transform_point(&self.com[i]));
        }
        e
    }

    /// Kinetic energy `qd^T M(q) qd / 2`.
    pub fn kinetic_energy(&mut self, q: &[f64], qd: &[f64]) -> f64 {
        let m = self.mass_matrix(q);
        let mut e = 0.0;
        for i in 0..qd.len() {
            for j in 0..qd.len() {
                e += qd[i] * m[(i, j)] * qd[j];
            }
        }
        e / 2.0
    }

    /// The tool centre point in the last body's frame.
    pub fn tool(&self) -> &Pose {
        &self.tool
    }
}

/// Solve `a x = b` in place for symmetric positive definite `a` (overwritten
/// by its Cholesky factor), `b` becoming `x`. No allocation.
pub fn cholesky_solve(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let n = b.len();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}
