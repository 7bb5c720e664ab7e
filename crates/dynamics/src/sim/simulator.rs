//! The simulator: its state, inputs, sensors and energy.

use super::config::{Reading, SensorConfig, SimConfig};
use super::energy::Energy;
use super::plant::{END_STOP_DAMPING_RATIO, EndStop, Plant, Reciprocals, invert_spring};
use super::rk4::RECOMPUTE_SIN_COS;
#[cfg(doc)]
use super::rk4::turned;
use crate::flex::FlexJoint;
use crate::rigid::{Payload, Rigid};
use mrr_kinematics::Model;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::TAU;

/// The simulator.
#[derive(Debug, Clone)]
pub struct Simulator {
    pub(super) plant: Plant,
    pub(super) n: usize,
    pub(super) dt: f64,
    pub(super) time: f64,
    pub(super) x: Vec<f64>,
    pub(super) k: [Vec<f64>; 4],
    pub(super) tmp: Vec<f64>,
    /// The link angles' sines and cosines at the step's start, and at
    /// the current stage.
    pub(super) sc0: Vec<(f64, f64)>,
    pub(super) sc: Vec<(f64, f64)>,
    /// Steps since `sc0` was last computed by `sin_cos` rather than
    /// carried over from the previous step by [`turned`].
    pub(super) carried: u32,
    sensors: SensorConfig,
    rng: ChaCha8Rng,
    noise: Option<Normal<f64>>,
}

impl Simulator {
    /// A simulator of `model` with one flexible joint per joint, at rest
    /// with every spring relaxed at q = 0.
    ///
    /// # Panics
    /// If `joints` does not have one entry per joint, or the rate is not positive.
    pub fn new(
        model: &Model,
        payload: Option<&Payload>,
        joints: Vec<FlexJoint>,
        config: SimConfig,
    ) -> Self {
        let n = model.dof();
        assert_eq!(joints.len(), n, "one flexible joint per joint");
        assert!(
            config.rate_hz > 0.0 && config.rate_hz.is_finite(),
            "a positive rate"
        );
        let len = 4 * n + 3;
        // Zero, negative or non-finite noise means no noise.
        let noise = (config.sensors.noise_std > 0.0)
            .then(|| Normal::new(0.0, config.sensors.noise_std).ok())
            .flatten();
        Simulator {
            plant: Plant {
                rigid: Rigid::new(model, payload),
                recip: joints.iter().map(Reciprocals::of).collect(),
                joints,
                tau_m: vec![0.0; n],
                tau_d: vec![0.0; n],
                tau_link: vec![0.0; n],
                stops: Vec::new(),
            },
            n,
            dt: 1.0 / config.rate_hz,
            time: 0.0,
            x: vec![0.0; len],
            k: [
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
                vec![0.0; len],
            ],
            tmp: vec![0.0; len],
            sc0: vec![(0.0, 1.0); n],
            sc: vec![(0.0, 1.0); n],
            carried: RECOMPUTE_SIN_COS,
            sensors: config.sensors,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            noise,
        }
    }

    /// End stops at each joint's range `[lo, hi]` (rad), as a stiff,
    /// damped contact: the stiffness of the joint's flexspline (K1), so the
    /// stiffest mode at most doubles in stiffness and [`Self::step_limit`]
    /// covers it; damping [`END_STOP_DAMPING_RATIO`] of critical for the
    /// link inertia at the current pose (`2 zeta sqrt(K1 M_ii)`). A link pushed past its range by a torque
    /// `tau` sits `tau / K1` beyond it. `ranges` has one entry per joint.
    ///
    /// # Panics
    /// If `ranges` does not have one entry per joint.
    pub fn set_end_stops(&mut self, ranges: &[[f64; 2]]) {
        assert_eq!(ranges.len(), self.n, "one range per joint");
        let q = self.x[..self.n].to_vec();
        let m = self.plant.rigid.mass_matrix(&q).clone();
        self.plant.stops = ranges
            .iter()
            .zip(&self.plant.joints)
            .enumerate()
            .map(|(i, (r, j))| EndStop {
                lo: r[0],
                hi: r[1],
                stiffness: j.k1,
                damping: 2.0 * END_STOP_DAMPING_RATIO * (j.k1 * m[(i, i)]).sqrt(),
            })
            .collect();
    }

    /// [`Self::set_end_stops`] at each of `model`'s joint ranges.
    pub fn set_end_stops_at_limits(&mut self, model: &Model) {
        let ranges: Vec<[f64; 2]> = model.limits().map(|(lo, hi)| [lo, hi]).collect();
        self.set_end_stops(&ranges);
    }

    /// The end stops, one per joint (empty: none).
    pub fn end_stops(&self) -> &[EndStop] {
        &self.plant.stops
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The first part of the state that is not finite, if any: `link
    /// angle`, `link velocity`, `motor angle` or `motor velocity`.
    pub fn non_finite(&self) -> Option<&'static str> {
        const WHAT: [&str; 4] = [
            "link angle",
            "link velocity",
            "motor angle",
            "motor velocity",
        ];
        self.x[..4 * self.n]
            .iter()
            .position(|v| !v.is_finite())
            .map(|k| WHAT[k / self.n])
    }

    /// The integration step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The flexible joints.
    pub fn joints(&self) -> &[FlexJoint] {
        &self.plant.joints
    }

    /// The rigid-body dynamics (for gravity changes or queries).
    pub fn rigid_mut(&mut self) -> &mut Rigid {
        &mut self.plant.rigid
    }

    /// Set the state; velocities zero unless given. Resets energy flows.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64], theta: &[f64], theta_d: &[f64]) {
        let n = self.n;
        self.x[..n].copy_from_slice(q);
        self.x[n..2 * n].copy_from_slice(qd);
        self.x[2 * n..3 * n].copy_from_slice(theta);
        self.x[3 * n..4 * n].copy_from_slice(theta_d);
        self.x[4 * n..].fill(0.0);
        self.carried = RECOMPUTE_SIN_COS;
    }

    /// Rest at link angles `q` with the motors where the springs carry
    /// gravity (motors held, link static): `theta = N (q + delta_g)`.
    pub fn set_rest(&mut self, q: &[f64]) {
        let n = self.n;
        let mut g = vec![0.0; n];
        self.plant.rigid.gravity_torques(q, &mut g);
        let theta: Vec<f64> = (0..n)
            .map(|i| {
                let j = &self.plant.joints[i];
                j.ratio * (q[i] + invert_spring(j, g[i]))
            })
            .collect();
        self.set_state(q, &vec![0.0; n], &theta, &vec![0.0; n]);
    }

    /// Command motor torques (N m, motor side); each is saturated at its
    /// joint's peak torque. Held until the next call.
    pub fn set_motor_torque(&mut self, tau: &[f64]) {
        for ((t, cmd), j) in self.plant.tau_m.iter_mut().zip(tau).zip(&self.plant.joints) {
            *t = cmd.clamp(-j.peak_torque, j.peak_torque);
        }
    }

    /// The motor torques being applied (after saturation).
    pub fn motor_torque(&self) -> &[f64] {
        &self.plant.tau_m
    }

    /// Set disturbance torques on the links (N m); held until the next call.
    pub fn set_disturbance(&mut self, tau_d: &[f64]) {
        self.plant.tau_d.copy_from_slice(tau_d);
    }

    /// Link angles.
    pub fn q(&self) -> &[f64] {
        &self.x[..self.n]
    }
    /// Link velocities.
    pub fn qd(&self) -> &[f64] {
        &self.x[self.n..2 * self.n]
    }
    /// Motor angles (motor side).
    pub fn theta(&self) -> &[f64] {
        &self.x[2 * self.n..3 * self.n]
    }
    /// Motor velocities (motor side).
    pub fn theta_d(&self) -> &[f64] {
        &self.x[3 * self.n..4 * self.n]
    }

    /// Flexspline deflection of joint i, `theta_m / N - q`.
    pub fn deflection(&self, i: usize) -> f64 {
        self.theta()[i] / self.plant.joints[i].ratio - self.q()[i]
    }

    /// Flexspline torque of joint i.
    pub fn spring_torque(&self, i: usize) -> f64 {
        self.plant.joints[i].spring_torque(self.deflection(i))
    }

    /// Steps until `duration` more seconds have passed (rounded to steps).
    pub fn run(&mut self, duration: f64) {
        let steps = (duration / self.dt).round().max(0.0) as u64;
        for _ in 0..steps {
            self.step();
        }
    }

    /// Read the encoders (with seeded noise, then quantised), into `out`.
    pub fn read(&mut self, out: &mut Reading) {
        out.time = self.time;
        let n = self.n;
        let cpr = f64::from(self.sensors.motor_counts_per_rev);
        for i in 0..n {
            let e = self.noise.map_or(0.0, |d| d.sample(&mut self.rng));
            out.motor_counts[i] = ((self.x[2 * n + i] + e) / TAU * cpr).floor() as i64;
        }
        out.link_counts.clear();
        if let Some(lc) = self.sensors.link_counts_per_rev {
            let cpr = f64::from(lc);
            for i in 0..n {
                let e = self.noise.map_or(0.0, |d| d.sample(&mut self.rng));
                out.link_counts
                    .push(((self.x[i] + e) / TAU * cpr).floor() as i64);
            }
        }
    }

    /// Motor angle of encoder counts (the centre of the count's interval).
    pub fn motor_angle_of(&self, counts: i64) -> f64 {
        (counts as f64 + 0.5) * TAU / f64::from(self.sensors.motor_counts_per_rev)
    }

    /// Energy now, and the flows since the last `set_state`.
    pub fn energy(&mut self) -> Energy {
        let n = self.n;
        let q: Vec<f64> = self.q().to_vec();
        let qd: Vec<f64> = self.qd().to_vec();
        let link_kinetic = self.plant.rigid.kinetic_energy(&q, &qd);
        let potential = self.plant.rigid.potential_energy(&q);
        let motor_kinetic = (0..n)
            .map(|i| 0.5 * self.plant.joints[i].motor_inertia * self.theta_d()[i].powi(2))
            .sum();
        let spring = (0..n)
            .map(|i| self.plant.joints[i].spring_energy(self.deflection(i)))
            .sum();
        let end_stop = (self.plant.stops.iter().zip(&q))
            .map(|(s, q)| s.energy(*q))
            .sum();
        Energy {
            link_kinetic,
            motor_kinetic,
            potential,
            spring,
            end_stop,
            motor_work: self.x[4 * n],
            dissipated: self.x[4 * n + 1],
            disturbance_work: self.x[4 * n + 2],
        }
    }
}
