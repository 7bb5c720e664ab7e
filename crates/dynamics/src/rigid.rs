//! Rigid-body dynamics of a serial model: RNEA (inverse dynamics with
//! gravity), CRBA (the joint-space mass matrix), gravity and Coriolis terms,
//! and forward dynamics. All scratch is allocated once, in [`Rigid::new`];
//! no call allocates.
//!
//! RNEA runs in body frames (Luh, Walker and Paul): velocities and
//! accelerations forward from the base, with gravity entered as an upward
//! base acceleration, forces backward from the tool. CRBA runs in body
//! frames too: the composite body i..n moves from frame to frame as ten
//! numbers; for a unit acceleration of joint i, `M_ji` is the moment about
//! joint j's axis that it needs. ABA (forward dynamics) runs in body frames.

use mrr_kinematics::{JointOrigin, MassProps, Model, Pose, sin_cos};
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

/// One body's scratch for the articulated-body pass, in its own frame:
/// its bias force `v x* I v`, the velocity-product acceleration, and the
/// joint's `U = I^A S`, `1 / D` with `D = S^T U`, and `u = tau - S^T p^A`. The
/// articulated inertia itself is not stored: on a serial chain each body
/// has one child, so the backward pass carries it from body to body.
#[derive(Debug, Clone, Copy)]
struct Articulated {
    pn: Vector3<f64>,
    pf: Vector3<f64>,
    cw: Vector3<f64>,
    cv: Vector3<f64>,
    un: Vector3<f64>,
    uf: Vector3<f64>,
    /// `1 / D`.
    inv_d: f64,
    u: f64,
}

impl Articulated {
    const ZERO: Articulated = Articulated {
        pn: Vector3::new(0.0, 0.0, 0.0),
        pf: Vector3::new(0.0, 0.0, 0.0),
        cw: Vector3::new(0.0, 0.0, 0.0),
        cv: Vector3::new(0.0, 0.0, 0.0),
        un: Vector3::new(0.0, 0.0, 0.0),
        uf: Vector3::new(0.0, 0.0, 0.0),
        inv_d: 0.0,
        u: 0.0,
    };
}

/// `[p]x m`: each column of `m` crossed with `p`.
#[inline(always)]
fn skew_mul(p: &Vector3<f64>, m: &Matrix3<f64>) -> Matrix3<f64> {
    let col = |k: usize| Vector3::new(m[(0, k)], m[(1, k)], m[(2, k)]);
    Matrix3::from_columns(&[p.cross(&col(0)), p.cross(&col(1)), p.cross(&col(2))])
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
    /// Per body, its own frame: first moment `m c` and the rotational
    /// inertia about its origin, `I + m (|c|^2 1 - c c^T)`.
    h_body: Vec<Vector3<f64>>,
    j_body: Vec<Matrix3<f64>>,
    // Scratch, one entry per body.
    rot: Vec<Matrix3<f64>>,
    /// CRBA's column forces, per joint: moment and force.
    force: Vec<(Vector3<f64>, Vector3<f64>)>,
    f: Vec<Vector3<f64>>,
    m: Vec<Vector3<f64>>,
    aba: Vec<Articulated>,
    /// Per joint, its origin's offset in the axes of the joint's turned
    /// frame, `R0^T p`: where ABA shifts a child's inertia.
    shift: Vec<Vector3<f64>>,
    mass_matrix: DMatrix<f64>,
    rhs: DVector<f64>,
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
            h_body: bodies.iter().map(|b| b.com * b.mass).collect(),
            j_body: bodies
                .iter()
                .map(|b| b.inertia + skew_sq(&b.com) * b.mass)
                .collect(),
            force: vec![(Vector3::zeros(), Vector3::zeros()); n],
            aba: vec![Articulated::ZERO; n],
            shift: model
                .joint_origins()
                .iter()
                .map(|o| o.pose.rot.tr_mul(&o.pose.pos))
                .collect(),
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
            let (s, c) = sin_cos(q[i]);
            self.sc[i] = (s, c);
            self.rot[i] = self.origins[i].rotation(s, c);
        }
    }

    /// The joint angles' sines and cosines alone: the body-frame passes
    /// (CRBA, ABA) turn vectors and tensors without forming rotations.
    fn angles(&mut self, q: &[f64]) {
        for (sc, q) in self.sc.iter_mut().zip(q) {
            *sc = sin_cos(*q);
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

    /// The gravity torques `g(q)`, into `tau`: the torque each joint
    /// holds against the weight of the bodies beyond it.
    ///
    /// Not RNEA at rest but its statics alone: gravity in each body's
    /// frame (forward, one vector turn per joint), then the composite
    /// body i..n's mass and first moment `h` about body i's origin
    /// (backward, as CRBA carries them); joint i holds `-(h x g_i)_z`.
    /// About a third of RNEA's work; equal to it to rounding (a test).
    pub fn gravity_torques(&mut self, q: &[f64], tau: &mut [f64]) {
        assert!(q.len() == self.n && tau.len() == self.n);
        self.angles(q);
        let n = self.n;
        let (origins, sc, g) = (&self.origins[..n], &self.sc[..n], &mut self.f[..n]);
        let mut gi = self.gravity;
        for i in 0..n {
            gi = origins[i].unrotate(&gi, sc[i].0, sc[i].1);
            g[i] = gi;
        }
        let (mut m, mut h) = (self.mass[n - 1], self.h_body[n - 1]);
        for i in (0..n).rev() {
            tau[i] = h.y * g[i].x - h.x * g[i].y;
            if i > 0 {
                let o = &origins[i];
                let (s, c) = sc[i];
                h = o.pose.pos * m + o.rotate(&h, s, c) + self.h_body[i - 1];
                m += self.mass[i - 1];
            }
        }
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
        self.angles(q);
        self.crba_with_rotations();
        &self.mass_matrix
    }

    /// CRBA: the composite body i..n as a rigid-body inertia about body
    /// i's origin in its own frame (mass, first moment, rotational inertia
    /// about the origin: ten numbers) moves to its parent by the joint's
    /// rotation (a z turn and, for the catalog's ports, a signed
    /// permutation, which costs nothing) and a parallel-axis shift, as
    /// pinocchio does it. Column i is the force a unit acceleration of
    /// joint i needs; it is carried link by link towards the root
    /// (Featherstone's CRBA), and in joint k's frame `M_ki` is its
    /// moment's z. That is n (n - 1) / 2 force transforms, each two
    /// vector turns and a cross product, and no pass forming poses:
    /// against taking each column once to the root frame and dotting it
    /// with every earlier axis there (n poses, n^2 / 2 dot products), it
    /// cut `puma`'s instructions by a fifth and left `puma6`'s even
    /// (`scripts/instructions.sh`, docs/benchmarks.md).
    fn crba_with_rotations(&mut self) {
        let mut mm = std::mem::take(&mut self.mass_matrix);
        let zero = (Vector3::zeros(), Vector3::zeros());
        match self.n {
            3 => self.crba_in(&mut [zero; 3], mm.as_mut_slice()),
            6 => self.crba_in(&mut [zero; 6], mm.as_mut_slice()),
            _ => {
                let mut force = std::mem::take(&mut self.force);
                self.crba_in(&mut force, mm.as_mut_slice());
                self.force = force;
            }
        }
        self.mass_matrix = mm;
    }

    /// CRBA with `force.len()` joints, into the column-major `mm`; inlined
    /// into each caller so that a fixed length is known to the compiler
    /// (it unrolls the passes and keeps their scratch in registers).
    #[inline(always)]
    fn crba_in(&self, force: &mut [(Vector3<f64>, Vector3<f64>)], mm: &mut [f64]) {
        let n = force.len();
        let (origins, sc) = (&self.origins[..n], &self.sc[..n]);
        let (mass, h_body, j_body) = (&self.mass[..n], &self.h_body[..n], &self.j_body[..n]);
        let mm = &mut mm[..n * n];
        let (mut m, mut h, mut j) = (mass[n - 1], h_body[n - 1], j_body[n - 1]);
        for i in (0..n).rev() {
            // The diagonal in body i's own frame, where joint i's motion
            // is (z, 0): the composite's power on it is J_zz.
            mm[i * n + i] = j[(2, 2)];
            if i == 0 {
                break;
            }
            // Column i: the force a unit acceleration about z at body i's
            // origin needs, n = J z, f = z x h. It and the columns after
            // it move to the parent's frame, where the parent's joint
            // moves as (z, 0): M_{i-1,k} is the moment's z.
            force[i] = (
                Vector3::new(j[(0, 2)], j[(1, 2)], j[(2, 2)]),
                Vector3::new(-h.y, h.x, 0.0),
            );
            let o = &origins[i];
            let (s, c) = sc[i];
            let p = o.pose.pos;
            for k in i..n {
                let (nk, fk) = &force[k];
                let f = o.rotate(fk, s, c);
                let nm = o.rotate(nk, s, c) + p.cross(&f);
                mm[(i - 1) * n + k] = nm.z;
                mm[k * n + i - 1] = nm.z;
                force[k] = (nm, f);
            }
            let hr = o.rotate(&h, s, c);
            // About the parent's origin: R J R^T + m (|p|^2 1 - p p^T)
            // + 2 (p . h) 1 - h p^T - p h^T, with h = R h; with
            // u = m p + h the shift is (p . (u + h)) 1 - u p^T - p h^T,
            // symmetric, so six entries are formed.
            let mut jp = o.rotate_symmetric(&j, s, c);
            let u = p * m + hr;
            let d = p.dot(&(u + hr));
            for r in 0..3 {
                jp[(r, r)] += d - (u[r] + hr[r]) * p[r];
                for q in r + 1..3 {
                    let e = jp[(r, q)] - u[r] * p[q] - p[r] * hr[q];
                    jp[(r, q)] = e;
                    jp[(q, r)] = e;
                }
            }
            h = u + h_body[i - 1];
            j = jp + j_body[i - 1];
            m += mass[i - 1];
        }
    }

    /// Forward dynamics: `qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))`, into
    /// `qdd`, by the articulated-body algorithm (Featherstone's ABA) in
    /// body frames. Returns `false` if a joint's articulated inertia about
    /// its axis is not positive or the result is not finite (never, for a
    /// physical model). [`Rigid::forward_crba`] gives the same accelerations
    /// by the mass matrix.
    pub fn forward(&mut self, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) -> bool {
        assert!(
            q.len() == self.n && qd.len() == self.n && tau.len() == self.n && qdd.len() == self.n
        );
        self.angles(q);
        let sc = std::mem::take(&mut self.sc);
        let ok = self.aba(&sc, qd, tau, qdd);
        self.sc = sc;
        ok
    }

    /// [`Rigid::forward`] at joint angles given by their sines and cosines,
    /// `sin_cos[i] = q[i].sin_cos()`: for a caller that has them already,
    /// as the simulator does between RK4's stages.
    ///
    /// # Panics
    /// If a slice is not `dof()` long.
    pub fn forward_sin_cos(
        &mut self,
        sin_cos: &[(f64, f64)],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> bool {
        assert!(
            sin_cos.len() == self.n
                && qd.len() == self.n
                && tau.len() == self.n
                && qdd.len() == self.n
        );
        self.aba(sin_cos, qd, tau, qdd)
    }

    /// ABA at the angles whose sines and cosines are `sc`.
    fn aba(&mut self, sc: &[(f64, f64)], qd: &[f64], tau: &[f64], qdd: &mut [f64]) -> bool {
        match self.n {
            3 => self.aba_in(sc, &mut [Articulated::ZERO; 3], qd, tau, qdd),
            6 => self.aba_in(sc, &mut [Articulated::ZERO; 6], qd, tau, qdd),
            _ => {
                let mut scratch = std::mem::take(&mut self.aba);
                let ok = self.aba_in(sc, &mut scratch, qd, tau, qdd);
                self.aba = scratch;
                ok
            }
        }
    }

    /// The ABA passes with `scratch.len()` bodies, inlined into each caller
    /// so that a fixed length is known to the compiler.
    #[inline(always)]
    // Kept whole: a numeric kernel, the three ABA passes unrolled together per fixed length.
    fn aba_in(
        &self,
        sc: &[(f64, f64)],
        scratch: &mut [Articulated],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> bool {
        let n = scratch.len();
        let (origins, sc, shift) = (&self.origins[..n], &sc[..n], &self.shift[..n]);
        let (mass, h_body, j_body) = (&self.mass[..n], &self.h_body[..n], &self.j_body[..n]);
        let (qd, tau, qdd) = (&qd[..n], &tau[..n], &mut qdd[..n]);
        // Velocities, the velocity-product accelerations c = v x S qd and
        // the bias forces v x* I v, each body in its own frame. Body 0
        // turns on the fixed root: w = qd_0 z, v = 0 and c = 0 (spelled
        // out, since the compiler may not drop products with zero).
        let w0 = qd[0];
        let (h0, j0) = (h_body[0], &j_body[0]);
        let nb = Vector3::new(j0[(0, 2)], j0[(1, 2)], j0[(2, 2)]) * w0;
        let fb = Vector3::new(-h0.y * w0, h0.x * w0, 0.0);
        scratch[0].pn = Vector3::new(-w0 * nb.y, w0 * nb.x, 0.0);
        scratch[0].pf = Vector3::new(-w0 * fb.y, w0 * fb.x, 0.0);
        let (mut w, mut v) = (Vector3::new(0.0, 0.0, w0), Vector3::zeros());
        for i in 1..n {
            let o = &origins[i];
            let (s, c) = sc[i];
            let vp = v + w.cross(&o.pose.pos);
            w = o.unrotate(&w, s, c);
            v = o.unrotate(&vp, s, c);
            w.z += qd[i];
            let (m, h, j) = (mass[i], h_body[i], &j_body[i]);
            let b = &mut scratch[i];
            b.cw = Vector3::new(w.y * qd[i], -w.x * qd[i], 0.0);
            b.cv = Vector3::new(v.y * qd[i], -v.x * qd[i], 0.0);
            let nb = j * w + h.cross(&v);
            let fb = v * m - h.cross(&w);
            b.pn = w.cross(&nb) + v.cross(&fb);
            b.pf = w.cross(&fb);
        }
        // Articulated inertias and bias forces from the tool back. Body
        // i's articulated inertia, as blocks (n = a w + b v, f = b^T w +
        // c v; a and c symmetric, their upper entries read), is its own
        // rigid inertia (J, [h]x, m 1) plus what its child passes on,
        // already in body i's frame: (ca, cb, cc) and the bias (cpn, cpf).
        // The tool body has no child: its share starts at -0.0, since
        // x + -0.0 is x for every x (+0.0 is not: -0.0 + 0.0 = 0.0), so
        // the compiler drops the additions from the unrolled first body.
        let (mut ca, mut cb, mut cc) = (
            Matrix3::<f64>::from_element(-0.0),
            Matrix3::from_element(-0.0),
            Matrix3::from_element(-0.0),
        );
        let (mut cpn, mut cpf) = (
            Vector3::<f64>::from_element(-0.0),
            Vector3::from_element(-0.0),
        );
        for i in (0..n).rev() {
            let (m, h, j) = (mass[i], h_body[i], &j_body[i]);
            let b = &mut scratch[i];
            let (a_xx, a_xy, a_yy) = (
                j[(0, 0)] + ca[(0, 0)],
                j[(0, 1)] + ca[(0, 1)],
                j[(1, 1)] + ca[(1, 1)],
            );
            // U = I^A S: a's z column and b's z row.
            let un = Vector3::new(
                j[(0, 2)] + ca[(0, 2)],
                j[(1, 2)] + ca[(1, 2)],
                j[(2, 2)] + ca[(2, 2)],
            );
            let bx = Vector3::new(cb[(0, 0)], cb[(0, 1)] - h.z, cb[(0, 2)] + h.y);
            let by = Vector3::new(cb[(1, 0)] + h.z, cb[(1, 1)], cb[(1, 2)] - h.x);
            let uf = Vector3::new(cb[(2, 0)] - h.y, cb[(2, 1)] + h.x, cb[(2, 2)]);
            let pn = b.pn + cpn;
            let pf = b.pf + cpf;
            let d = un.z;
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            let u = tau[i] - pn.z;
            let kd = 1.0 / d;
            (b.un, b.uf, b.inv_d, b.u) = (un, uf, kd, u);
            if i == 0 {
                break;
            }
            // The articulated inertia seen through the joint,
            // I^a = I^A - U U^T / D: since U = I^A S and D = S^T U, its
            // z row and column vanish (S^T I^a = 0) and are not formed.
            // The bias moment's z entry S^T p^a needs no arithmetic
            // either: it is tau (see below).
            let (kx, ky) = (un.x * kd, un.y * kd);
            let (axx, axy, ayy) = (a_xx - kx * un.x, a_xy - kx * un.y, a_yy - ky * un.y);
            // b's x and y rows (its z row is S^T of I^a).
            let bx = bx - uf * kx;
            let by = by - uf * ky;
            let kf = uf * kd;
            let (cxx, cxy, cxz) = (
                cc[(0, 0)] + m - kf.x * uf.x,
                cc[(0, 1)] - kf.x * uf.y,
                cc[(0, 2)] - kf.x * uf.z,
            );
            let (cyy, cyz, czz) = (
                cc[(1, 1)] + m - kf.y * uf.y,
                cc[(1, 2)] - kf.y * uf.z,
                cc[(2, 2)] + m - kf.z * uf.z,
            );
            // p^a = p^A + I^a c + U D^-1 u, with c = (cw, cv) free of z;
            // its moment's z entry is p_z + u = tau.
            let ud = u * kd;
            let (cwx, cwy, cvx, cvy) = (b.cw.x, b.cw.y, b.cv.x, b.cv.y);
            let pnx = pn.x + axx * cwx + axy * cwy + bx.x * cvx + bx.y * cvy + un.x * ud;
            let pny = pn.y + axy * cwx + ayy * cwy + by.x * cvx + by.y * cvy + un.y * ud;
            let pf = pf
                + bx * cwx
                + by * cwy
                + Vector3::new(
                    cxx * cvx + cxy * cvy,
                    cxy * cvx + cyy * cvy,
                    cxz * cvx + cyz * cvy,
                )
                + uf * ud;
            // The joint's turn Rz(q), on the reduced blocks: R a R^T
            // mixes a's x-y block alone; R b R^T its two rows, then its
            // x and y columns; R c R^T all of c's x and y entries.
            let (s, c) = sc[i];
            let (c2, s2, cs) = (c * c, s * s, c * s);
            let zaxx = c2 * axx - 2.0 * cs * axy + s2 * ayy;
            let zaxy = cs * (axx - ayy) + (c2 - s2) * axy;
            let zayy = s2 * axx + 2.0 * cs * axy + c2 * ayy;
            let (rx, ry) = (bx * c - by * s, bx * s + by * c);
            let zb0 = Vector3::new(c * rx.x - s * rx.y, s * rx.x + c * rx.y, rx.z);
            let zb1 = Vector3::new(c * ry.x - s * ry.y, s * ry.x + c * ry.y, ry.z);
            let zc = JointOrigin::turn_symmetric(
                &Matrix3::new(cxx, cxy, cxz, cxy, cyy, cyz, cxz, cyz, czz),
                s,
                c,
            );
            let zn = Vector3::new(c * pnx - s * pny, s * pnx + c * pny, tau[i]);
            let zf = Vector3::new(c * pf.x - s * pf.y, s * pf.x + c * pf.y, pf.z);
            // The shift to the parent's origin, still in the turned axes
            // (the offset there is R0^T p; R0 (x cross y) = R0 x cross R0 y,
            // so shifting before the origin's fixed rotation R0 is the
            // same as after), where b's z row is known to vanish: with
            // P = [p]x, c' = c, b' = b + P c, a' = a - E - E^T - P c P for
            // E = b P (its z row zero too).
            let p = shift[i];
            let pc = skew_mul(&p, &zc);
            let (e0, e1) = (zb0.cross(&p), zb1.cross(&p));
            let pcp = |r: usize| Vector3::new(pc[(r, 0)], pc[(r, 1)], pc[(r, 2)]).cross(&p);
            let (pcp0, pcp1) = (pcp(0), pcp(1));
            let pcp22 = pc[(2, 0)] * p.y - pc[(2, 1)] * p.x;
            let axy_ = zaxy - e0.y - e1.x - pcp0.y;
            let axz_ = -e0.z - pcp0.z;
            let ayz_ = -e1.z - pcp1.z;
            let a_shift = Matrix3::new(
                zaxx - 2.0 * e0.x - pcp0.x,
                axy_,
                axz_,
                axy_,
                zayy - 2.0 * e1.y - pcp1.y,
                ayz_,
                axz_,
                ayz_,
                -pcp22,
            );
            let b_shift = Matrix3::new(
                zb0.x + pc[(0, 0)],
                zb0.y + pc[(0, 1)],
                zb0.z + pc[(0, 2)],
                zb1.x + pc[(1, 0)],
                zb1.y + pc[(1, 1)],
                zb1.z + pc[(1, 2)],
                pc[(2, 0)],
                pc[(2, 1)],
                pc[(2, 2)],
            );
            // Then the origin's fixed rotation, into the parent's frame.
            let o = &origins[i];
            ca = o.origin_symmetric(&a_shift);
            cb = o.origin_tensor(&b_shift);
            cc = o.origin_symmetric(&zc);
            cpf = o.origin_vector(&zf);
            cpn = o.origin_vector(&(zn + p.cross(&zf)));
        }
        // Accelerations from the base, gravity as an upward acceleration;
        // body 0's angular one is its joint's alone.
        let av0 = origins[0].unrotate(&-self.gravity, sc[0].0, sc[0].1);
        let b = &scratch[0];
        qdd[0] = (b.u - b.uf.dot(&av0)) * b.inv_d;
        let (mut aw, mut av) = (Vector3::new(0.0, 0.0, qdd[0]), av0);
        for i in 1..n {
            let o = &origins[i];
            let (s, c) = sc[i];
            let b = &scratch[i];
            let ap = av + aw.cross(&o.pose.pos);
            aw = o.unrotate(&aw, s, c) + b.cw;
            av = o.unrotate(&ap, s, c) + b.cv;
            qdd[i] = (b.u - b.un.dot(&aw) - b.uf.dot(&av)) * b.inv_d;
            aw.z += qdd[i];
        }
        qdd.iter().all(|x| x.is_finite())
    }

    /// Forward dynamics by the mass matrix: CRBA, the bias torques by RNEA
    /// and a Cholesky solve. The same accelerations as [`Rigid::forward`]
    /// (a property test holds them to 1e-12), for a caller that wants `M`
    /// anyway. Returns `false` if `M` is not positive definite.
    pub fn forward_crba(&mut self, q: &[f64], qd: &[f64], tau: &[f64], qdd: &mut [f64]) -> bool {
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
