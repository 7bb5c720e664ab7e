//! The step RK4 can take: the plant linearized about its state.

use super::simulator::Simulator;

/// RK4's stability region holds the closed left half-disc of this radius
/// in the `h lambda` plane: its boundary comes closest to the origin, at
/// 2.616, between the real axis (2.785) and the imaginary axis (2.828);
/// found numerically from `|1 + z + z^2/2 + z^3/6 + z^4/24| = 1`.
pub const RK4_RADIUS: f64 = 2.6;

/// The plant linearized about a state, for the step RK4 can take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLimit {
    /// The stiffest undamped mode, rad/s (springs against link and motor
    /// inertias, the cubic spring at its current deflection).
    pub omega_max: f64,
    /// The largest friction slope over inertia, 1/s (viscous plus the
    /// smoothed Coulomb law's slope at rest, `F_c / v_s`).
    pub damping_max: f64,
    /// The largest stable step, s: `RK4_RADIUS / (damping_max + omega_max)`.
    pub max_step: f64,
}

impl StepLimit {
    /// The lowest integration rate that is stable, Hz.
    pub fn min_rate(&self) -> f64 {
        1.0 / self.max_step
    }
}

/// The largest symmetric eigenvalue of `L^-1 S L^-T`.
fn scaled_max_eigen(l: &nalgebra::DMatrix<f64>, sym: &nalgebra::DMatrix<f64>) -> f64 {
    let li = l
        .clone()
        .try_inverse()
        .unwrap_or_else(|| nalgebra::DMatrix::zeros(l.nrows(), l.ncols()));
    let a = &li * sym * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    a.symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(0.0, f64::max)
}

impl Simulator {
    /// RK4's step limit for the plant linearized about its current state.
    ///
    /// Coordinates `y = (theta / N, q)`: mass `diag(N^2 J_m) + M(q)`,
    /// stiffness `k = K1 + 3 K3 delta^2` between each motor and its link,
    /// friction slopes `N^2 (F_v + F_c / v_s)` on the motor side and
    /// `F_v + F_c / v_s` on the link side. With `A` and `B` the stiffness
    /// and damping scaled by the mass's Cholesky factor, every eigenvalue
    /// of the linear system has `|lambda| <= ||B|| + sqrt(||A||)` (from
    /// `lambda^2 + lambda v'Bv + v'Av = 0` for a unit eigenvector), so a step
    /// with `h (||B|| + sqrt(||A||)) <= RK4_RADIUS` keeps every mode inside
    /// RK4's stability region. End stops ([`Self::set_end_stops`]) add
    /// their stiffness and damping on the link whether in contact or not,
    /// so the limit holds when a run reaches one. Gravity's stiffness is left out (it is small
    /// beside the flexsplines'); the limit is about this state, so a run
    /// that moves far is still checked for finiteness as it goes.
    pub fn step_limit(&mut self) -> StepLimit {
        use nalgebra::DMatrix;
        let n = self.n;
        let q = self.x[..n].to_vec();
        let m = self.plant.rigid.mass_matrix(&q).clone();
        let (mut mass, mut k, mut d) = (
            DMatrix::zeros(2 * n, 2 * n),
            DMatrix::zeros(2 * n, 2 * n),
            DMatrix::zeros(2 * n, 2 * n),
        );
        for i in 0..n {
            let j = &self.plant.joints[i];
            let n2 = j.ratio * j.ratio;
            mass[(i, i)] = n2 * j.motor_inertia;
            for c in 0..n {
                mass[(n + i, n + c)] = m[(i, c)];
            }
            let delta = self.x[2 * n + i] / j.ratio - q[i];
            let ki = j.k1 + 3.0 * j.k3 * delta * delta;
            k[(i, i)] = ki;
            k[(n + i, n + i)] = ki;
            k[(i, n + i)] = -ki;
            k[(n + i, i)] = -ki;
            let slope = |f: &crate::Friction| f.viscous + f.breakaway() / f.v_smooth;
            d[(i, i)] = n2 * slope(&j.motor_friction);
            d[(n + i, n + i)] = slope(&j.link_friction);
            // An end stop counts wherever the link is: a run may reach it.
            if let Some(s) = self.plant.stops.get(i) {
                k[(n + i, n + i)] += s.stiffness;
                d[(n + i, n + i)] += s.damping;
            }
        }
        let l = mass
            .clone()
            .cholesky()
            .map(|c| c.l())
            .unwrap_or_else(|| DMatrix::identity(2 * n, 2 * n));
        let omega_max = scaled_max_eigen(&l, &k).max(0.0).sqrt();
        let damping_max = scaled_max_eigen(&l, &d).max(0.0);
        StepLimit {
            omega_max,
            damping_max,
            max_step: RK4_RADIUS / (damping_max + omega_max),
        }
    }
}
