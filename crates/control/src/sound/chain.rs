//! The chain's constant data, and at one configuration the rigid-body
//! terms the bounds are made of.

use super::search::Quantity;
#[cfg(doc)]
use super::tri;
use mrr_kinematics::Model;
use nalgebra::{Matrix3, Vector3};

/// The chain's constant data.
pub(crate) struct Chain {
    pub(super) n: usize,
    origins: Vec<(Matrix3<f64>, Vector3<f64>)>,
    mass: Vec<f64>,
    com: Vec<Vector3<f64>>,
    inertia: Vec<Matrix3<f64>>,
    tool: Vector3<f64>,
    /// Gravity in joint 0's frame before its rotation: `O_0^T g`.
    gravity0: Vector3<f64>,
}

/// The chain at one configuration, in the frame of the first moving body.
pub(super) struct Frames {
    z: Vec<Vector3<f64>>,
    o: Vec<Vector3<f64>>,
    mass: Vec<f64>,
    com: Vec<Vector3<f64>>,
    inertia: Vec<Matrix3<f64>>,
    /// The joint each body moves with.
    att: Vec<usize>,
    gamma: Vector3<f64>,
}

impl Chain {
    pub fn new(model: &Model, gravity: Vector3<f64>) -> Chain {
        let n = model.dof();
        let origins: Vec<_> = (0..n)
            .map(|i| {
                let p = model.joint_origin(i);
                (p.rot, p.pos)
            })
            .collect();
        Chain {
            n,
            gravity0: origins[0].0.transpose() * gravity,
            origins,
            mass: model.bodies[1..].iter().map(|b| b.mass).collect(),
            com: model.bodies[1..].iter().map(|b| b.com).collect(),
            inertia: model.bodies[1..].iter().map(|b| b.inertia).collect(),
            tool: model.tool_offset().pos,
        }
    }

    pub fn dof(&self) -> usize {
        self.n
    }

    /// The chain at angles `q` with a payload of `payload` kg.
    pub(super) fn frames(&self, q: &[f64], payload: f64) -> Frames {
        let n = self.n;
        let mut f = Frames {
            z: Vec::with_capacity(n),
            o: Vec::with_capacity(n),
            mass: Vec::with_capacity(n + 1),
            com: Vec::with_capacity(n + 1),
            inertia: Vec::with_capacity(n + 1),
            att: Vec::with_capacity(n + 1),
            gamma: Vector3::zeros(),
        };
        let mut rot = Matrix3::identity();
        let mut pos = Vector3::zeros();
        for k in 0..n {
            let a = if k == 0 {
                Matrix3::identity()
            } else {
                pos += rot * self.origins[k].1;
                rot * self.origins[k].0
            };
            f.z.push(a.column(2).into_owned());
            f.o.push(pos);
            rot = if k == 0 {
                Matrix3::identity()
            } else {
                let (s, c) = q[k].sin_cos();
                a * Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
            };
            f.mass.push(self.mass[k]);
            f.com.push(pos + rot * self.com[k]);
            f.inertia.push(rot * self.inertia[k] * rot.transpose());
            f.att.push(k);
        }
        // The payload: a point mass at the tool centre point.
        f.mass.push(payload);
        f.com.push(pos + rot * self.tool);
        f.inertia.push(Matrix3::zeros());
        f.att.push(n - 1);
        // Gravity in joint 0's frame: Rz(q_0)^T O_0^T g.
        let (s, c) = q[0].sin_cos();
        let g = self.gravity0;
        f.gamma = Vector3::new(c * g.x + s * g.y, c * g.y - s * g.x, g.z);
        f
    }
}

impl Frames {
    fn bodies_after(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.att.len()).filter(move |&l| self.att[l] >= j)
    }

    /// `M_ab`.
    fn m(&self, a: usize, b: usize) -> f64 {
        self.bodies_after(a.max(b))
            .map(|l| {
                let ua = self.z[a].cross(&(self.com[l] - self.o[a]));
                let ub = self.z[b].cross(&(self.com[l] - self.o[b]));
                self.mass[l] * ua.dot(&ub) + self.z[a].dot(&(self.inertia[l] * self.z[b]))
            })
            .sum()
    }

    /// `dM_ab / dq_k`: what joint `k` moves turns about its axis (`z_k x x`
    /// for a direction, `z_k x (p - o_k)` for a point, `[z_k] I - I [z_k]`
    /// for an inertia).
    fn dm(&self, a: usize, b: usize, k: usize) -> f64 {
        if k <= a.min(b) {
            return 0.0;
        }
        let (zk, ok) = (self.z[k], self.o[k]);
        let turn = |i: usize| {
            if i > k {
                (zk.cross(&self.z[i]), zk.cross(&(self.o[i] - ok)))
            } else {
                (Vector3::zeros(), Vector3::zeros())
            }
        };
        let ((dza, doa), (dzb, dob)) = (turn(a), turn(b));
        self.bodies_after(a.max(b))
            .map(|l| {
                let moves = self.att[l] >= k;
                let dc = if moves {
                    zk.cross(&(self.com[l] - ok))
                } else {
                    Vector3::zeros()
                };
                let (ra, rb) = (self.com[l] - self.o[a], self.com[l] - self.o[b]);
                let (ua, ub) = (self.z[a].cross(&ra), self.z[b].cross(&rb));
                let dua = dza.cross(&ra) + self.z[a].cross(&(dc - doa));
                let dub = dzb.cross(&rb) + self.z[b].cross(&(dc - dob));
                let inertia = &self.inertia[l];
                let izb = inertia * self.z[b];
                let mut rot = dza.dot(&izb) + self.z[a].dot(&(inertia * dzb));
                if moves {
                    rot += self.z[a].dot(&zk.cross(&izb))
                        - (inertia.transpose() * self.z[a]).dot(&zk.cross(&self.z[b]));
                }
                self.mass[l] * (dua.dot(&ub) + ua.dot(&dub)) + rot
            })
            .sum()
    }

    /// The gravity torque `g_i`, up to sign.
    fn gravity(&self, i: usize) -> f64 {
        let first: Vector3<f64> = self
            .bodies_after(i)
            .map(|l| (self.com[l] - self.o[i]) * self.mass[l])
            .sum();
        self.z[i].dot(&first.cross(&self.gamma))
    }

    /// The terms quantity `q` of joint `i` is made of: `M_ii`; `g_i`; or
    /// `M_ij` for every `j` (0 in place of `M_ii`, which the coupling
    /// leaves out) followed by the Coriolis form `H_jk = Gamma_ijk`, packed
    /// upper triangle ([`tri`]).
    pub(super) fn terms(&self, i: usize, q: Quantity, out: &mut Vec<f64>) {
        out.clear();
        let n = self.z.len();
        match q {
            Quantity::InertiaMax | Quantity::InertiaMin => out.push(self.m(i, i)),
            Quantity::Gravity => out.push(self.gravity(i)),
            Quantity::Coupling => {
                out.extend((0..n).map(|j| if j == i { 0.0 } else { self.m(i, j) }));
                for k in 0..n {
                    for j in 0..=k {
                        out.push(0.5 * (self.dm(i, j, k) + self.dm(i, k, j) - self.dm(j, k, i)));
                    }
                }
            }
        }
    }
}
