//! A simulator of the whole robot with flexible joints: the coupled rigid
//! multibody on the link side, one motor per joint, fixed-step RK4.
//!
//! State per joint: link angle and velocity `q, q'`, motor angle and
//! velocity `theta_m, theta_m'` (motor side). Three more states integrate
//! the energy flows: work of the motors, energy dissipated by friction, and
//! work of the disturbance; so `E(t) - E(0) = W_motor - W_friction - W_dist`
//! is an identity that the integration error alone can break.
//!
//! Inputs (motor torques, disturbance torques) are held between calls, as a
//! zero-order hold between control updates. Motor torques are saturated at
//! each joint's peak torque when set.

use crate::flex::FlexJoint;
use crate::rigid::{Payload, Rigid};
use mrr_kinematics::{Model, sin_cos};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::TAU;

/// Encoders and their noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Motor encoder counts per motor revolution.
    pub motor_counts_per_rev: u32,
    /// Link encoder counts per link revolution, if the joint has one.
    pub link_counts_per_rev: Option<u32>,
    /// Standard deviation of the noise added to each angle before it is
    /// quantised, rad.
    pub noise_std: f64,
}

impl SensorConfig {
    /// The default motor encoder's counts per revolution (20 bits).
    pub const DEFAULT_MOTOR_COUNTS_PER_REV: u32 = 1 << 20;
}

impl Default for SensorConfig {
    /// assumed: a 20-bit motor encoder (AKM motors ship with high-resolution
    /// feedback; the thesis does not say which), no link encoder, no noise.
    fn default() -> Self {
        SensorConfig {
            motor_counts_per_rev: Self::DEFAULT_MOTOR_COUNTS_PER_REV,
            link_counts_per_rev: None,
            noise_std: 0.0,
        }
    }
}

/// Simulator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Integration rate, Hz (RK4 step = 1 / rate).
    pub rate_hz: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Sensors.
    pub sensors: SensorConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            rate_hz: 10_000.0,
            seed: 0,
            sensors: SensorConfig::default(),
        }
    }
}

/// One sensor reading, preallocated by [`Reading::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// Simulation time, s.
    pub time: f64,
    /// Motor encoder counts, per joint.
    pub motor_counts: Vec<i64>,
    /// Link encoder counts, per joint (empty without link encoders).
    pub link_counts: Vec<i64>,
}

impl Reading {
    /// A reading for `n` joints.
    pub fn new(n: usize) -> Self {
        Reading {
            time: 0.0,
            motor_counts: vec![0; n],
            link_counts: Vec::with_capacity(n),
        }
    }
}

/// Energy of the plant and its flows since the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Link kinetic energy `q'^T M q' / 2`.
    pub link_kinetic: f64,
    /// Motor kinetic energy `sum J_m theta_m'^2 / 2`.
    pub motor_kinetic: f64,
    /// Gravity potential energy.
    pub potential: f64,
    /// Spring energy of the flexsplines.
    pub spring: f64,
    /// Energy stored in end-stop contacts.
    pub end_stop: f64,
    /// Work done by the motors.
    pub motor_work: f64,
    /// Energy dissipated by friction.
    pub dissipated: f64,
    /// Work done against the disturbance torques.
    pub disturbance_work: f64,
}

impl Energy {
    /// Stored energy.
    pub fn stored(&self) -> f64 {
        self.link_kinetic + self.motor_kinetic + self.potential + self.spring + self.end_stop
    }

    /// How far the run from `start` to `self` misses the energy balance
    /// `E(t) - E(0) = W_motor - W_friction - W_disturbance`, J: zero up to
    /// the integrator's error.
    pub fn balance_error(&self, start: &Energy) -> f64 {
        self.stored() - start.stored() - (self.motor_work - self.dissipated - self.disturbance_work)
    }
}

/// A joint's constants that the derivative divides by, as reciprocals:
/// a product takes a fraction of a division's time, and the derivative
/// runs four times a step.
#[derive(Debug, Clone, Copy)]
struct Reciprocals {
    ratio: f64,
    motor_inertia: f64,
    motor_v_smooth: f64,
    link_v_smooth: f64,
}

impl Reciprocals {
    fn of(j: &FlexJoint) -> Self {
        Reciprocals {
            ratio: 1.0 / j.ratio,
            motor_inertia: 1.0 / j.motor_inertia,
            motor_v_smooth: 1.0 / j.motor_friction.v_smooth,
            link_v_smooth: 1.0 / j.link_friction.v_smooth,
        }
    }
}

/// Right-hand side of the plant: dynamics plus held inputs and scratch.
#[derive(Debug, Clone)]
struct Plant {
    rigid: Rigid,
    joints: Vec<FlexJoint>,
    recip: Vec<Reciprocals>,
    tau_m: Vec<f64>,
    tau_d: Vec<f64>,
    tau_link: Vec<f64>,
    stops: Vec<EndStop>,
}

/// The end stops' damping ratio: a contact that rings down within a few
/// bounces (restitution about 0.37) without a damping slope that would
/// outgrow the flexspline mode in RK4's step limit (critical damping adds
/// twice the contact's frequency to it).
pub const END_STOP_DAMPING_RATIO: f64 = 0.3;

/// A joint's mechanical end stops: a stiff, damped contact at each end of
/// its range that pushes back (never pulls) once the link passes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndStop {
    /// The range, rad: contact below `lo` and above `hi`.
    pub lo: f64,
    /// See `lo`.
    pub hi: f64,
    /// Contact stiffness, N m/rad.
    pub stiffness: f64,
    /// Contact damping, N m s/rad.
    pub damping: f64,
}

impl EndStop {
    /// How far `q` is past the range (signed: negative below `lo`), rad.
    fn penetration(&self, q: f64) -> f64 {
        if q > self.hi {
            q - self.hi
        } else if q < self.lo {
            q - self.lo
        } else {
            0.0
        }
    }

    /// The contact's torque on the link at `(q, qd)`: spring and damper,
    /// clipped so the stop only pushes.
    fn torque(&self, q: f64, qd: f64) -> f64 {
        let p = self.penetration(q);
        let t = -self.stiffness * p - self.damping * qd;
        if p > 0.0 {
            t.min(0.0)
        } else if p < 0.0 {
            t.max(0.0)
        } else {
            0.0
        }
    }

    /// Energy stored in the contact, J.
    fn energy(&self, q: f64) -> f64 {
        0.5 * self.stiffness * self.penetration(q).powi(2)
    }
}

impl Plant {
    /// `dx = f(x)`, state layout `[q, q', theta, theta', W_m, W_f, W_d]`.
    /// `sin_cos` holds the sines and cosines of `x`'s link angles.
    #[inline(always)]
    fn deriv(&mut self, n: usize, x: &[f64], sin_cos: &[(f64, f64)], dx: &mut [f64]) {
        let (x, dx) = (&x[..4 * n + 3], &mut dx[..4 * n + 3]);
        let (joints, recip) = (&self.joints[..n], &self.recip[..n]);
        let (q, rest) = x.split_at(n);
        let (qd, rest) = rest.split_at(n);
        let (th, rest) = rest.split_at(n);
        let thd = &rest[..n];
        let (dq, rest) = dx.split_at_mut(n);
        let (dqd, rest) = rest.split_at_mut(n);
        let (dth, rest) = rest.split_at_mut(n);
        let (dthd, flows) = rest.split_at_mut(n);
        let (tau_m, tau_d, tau_link) =
            (&self.tau_m[..n], &self.tau_d[..n], &mut self.tau_link[..n]);
        let (mut pw, mut pf, mut pd) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (j, r) = (&joints[i], &recip[i]);
            let tau_f = j.spring_torque(th[i] * r.ratio - q[i]);
            let fl = j.link_friction.torque_by(qd[i], r.link_v_smooth);
            let fm = j.motor_friction.torque_by(thd[i], r.motor_v_smooth);
            // The end stop, if any: its damper and the clip dissipate
            // -(tau_stop + k p) q' (its spring stores k p^2 / 2).
            let stop = self.stops.get(i).map_or(0.0, |s| {
                let t = s.torque(q[i], qd[i]);
                pf -= (t + s.stiffness * s.penetration(q[i])) * qd[i];
                t
            });
            tau_link[i] = tau_f - fl - tau_d[i] + stop;
            dthd[i] = (tau_m[i] - fm - tau_f * r.ratio) * r.motor_inertia;
            pw += tau_m[i] * thd[i];
            pf += fm * thd[i] + fl * qd[i];
            pd += tau_d[i] * qd[i];
        }
        dth.copy_from_slice(thd);
        dq.copy_from_slice(qd);
        if !self.rigid.forward_sin_cos(&sin_cos[..n], qd, tau_link, dqd) {
            // No physical model gets here; a state that does is not
            // integrated on as if it had accelerations: the step's
            // finiteness check reports it.
            dqd.fill(f64::NAN);
        }
        flows[..3].copy_from_slice(&[pw, pf, pd]);
    }
}

/// The simulator.
#[derive(Debug, Clone)]
pub struct Simulator {
    plant: Plant,
    n: usize,
    dt: f64,
    time: f64,
    x: Vec<f64>,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    /// The link angles' sines and cosines at the step's start, and at
    /// the current stage.
    sc0: Vec<(f64, f64)>,
    sc: Vec<(f64, f64)>,
    /// Steps since `sc0` was last computed by `sin_cos` rather than
    /// carried over from the previous step by [`turned`].
    carried: u32,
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

    /// One RK4 step of `dt()`.
    ///
    /// The link angles' sines and cosines at the step's start are the
    /// previous step's end turned by its small angle increment (a short
    /// series), computed by `sin_cos` afresh every 32 steps and after
    /// `set_state`; each later stage turns them the same way.
    pub fn step(&mut self) {
        // The step inlined per chain length: with the length a constant
        // the compiler unrolls the joint loops and drops the bounds checks.
        match self.n {
            3 => self.step_n(3),
            6 => self.step_n(6),
            n => self.step_n(n),
        }
    }

    /// [`Self::step`] for `n` joints.
    #[inline(always)]
    fn step_n(&mut self, n: usize) {
        let (h, hh, h6) = (self.dt, 0.5 * self.dt, self.dt / 6.0);
        let len = 4 * n + 3;
        let Simulator {
            plant,
            x,
            k,
            tmp,
            sc0,
            sc,
            carried,
            ..
        } = self;
        let [k1, k2, k3, k4] = k;
        let (k1, k2, k3, k4) = (
            &mut k1[..len],
            &mut k2[..len],
            &mut k3[..len],
            &mut k4[..len],
        );
        let (x, tmp, sc0, sc) = (&mut x[..len], &mut tmp[..len], &mut sc0[..n], &mut sc[..n]);
        if *carried >= RECOMPUTE_SIN_COS {
            for (sc, q) in sc0.iter_mut().zip(&x[..n]) {
                *sc = sin_cos(*q);
            }
            *carried = 0;
        }
        let sc0_now = &*sc0;
        plant.deriv(n, x, sc0_now, k1);
        rk4_stage(tmp, sc, x, sc0_now, k1, hh);
        plant.deriv(n, tmp, sc, k2);
        rk4_stage(tmp, sc, x, sc0_now, k2, hh);
        plant.deriv(n, tmp, sc, k3);
        rk4_stage(tmp, sc, x, sc0_now, k3, h);
        plant.deriv(n, tmp, sc, k4);
        for i in 0..len {
            let q0 = x[i];
            x[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            if i < n {
                // The next step's sines and cosines, turned from this
                // step's as the stages' are.
                sc0[i] = turned(sc0[i], x[i], q0);
            }
        }
        *carried += 1;
        self.time += h;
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

/// One RK4 stage's state `x + a k` into `tmp`, and its link angles' sines
/// and cosines into `sc`, turned from the step's (`sc0`).
#[inline(always)]
fn rk4_stage(
    tmp: &mut [f64],
    sc: &mut [(f64, f64)],
    x: &[f64],
    sc0: &[(f64, f64)],
    k: &[f64],
    a: f64,
) {
    let (tmp, k) = (&mut tmp[..x.len()], &k[..x.len()]);
    for i in 0..x.len() {
        tmp[i] = x[i] + a * k[i];
    }
    let n = sc0.len();
    let (sc, tq, xq) = (&mut sc[..n], &tmp[..n], &x[..n]);
    for i in 0..n {
        sc[i] = turned(sc0[i], tq[i], xq[i]);
    }
}

/// How many steps in a row carry their sines and cosines over from the
/// previous step's by [`turned`] before one computes them by `sin_cos`
/// again. Each carry adds rounding of a few operations; recomputing keeps
/// the carried values within 2e-15 of `sin_cos`'s (a test; with this
/// constant raised to 1e6 the same run drifts to 5e-15 and fails it).
const RECOMPUTE_SIN_COS: u32 = 32;

/// The largest angle increment [`turned`] takes by series, rad: RK4's
/// stages move a joint by `h q'` at most, 1e-3 rad at 10 rad/s and 10 kHz.
const SMALL_TURN: f64 = 1.0 / 16.0;

/// `q.sin_cos()` from `base = q0.sin_cos()` for `q` near `q0`: the
/// angle-sum formulas with the increment `d = q - q0`'s sine and cosine
/// from their Taylor series. For `|d| <= SMALL_TURN` the series'
/// remainders (`d^11 / 11!` and `d^12 / 12!`) are below 1e-20 of the
/// terms, so the result carries `base`'s rounding and a few operations'
/// more, a few ulp, as accurate as `sin_cos`; a larger increment calls
/// `sin_cos`.
#[inline]
fn turned(base: (f64, f64), q: f64, q0: f64) -> (f64, f64) {
    let d = q - q0;
    if d.abs() > SMALL_TURN || !d.is_finite() {
        return sin_cos(q);
    }
    // Horner in d^2, the coefficients' reciprocals as products (a
    // division takes several times a product's latency).
    const S: [f64; 4] = [1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0, 1.0 / 72.0];
    const C: [f64; 5] = [0.5, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0, 1.0 / 90.0];
    let d2 = d * d;
    let sd = d * (1.0 - d2 * S[0] * (1.0 - d2 * S[1] * (1.0 - d2 * S[2] * (1.0 - d2 * S[3]))));
    let cd = 1.0
        - d2 * C[0] * (1.0 - d2 * C[1] * (1.0 - d2 * C[2] * (1.0 - d2 * C[3] * (1.0 - d2 * C[4]))));
    let (s0, c0) = base;
    (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
}

/// The deflection whose spring torque is `tau` (Newton on K1 d + K3 d^3).
pub fn invert_spring(j: &FlexJoint, tau: f64) -> f64 {
    let mut d = tau / j.k1;
    for _ in 0..50 {
        let f = j.spring_torque(d) - tau;
        let df = j.k1 + 3.0 * j.k3 * d * d;
        let step = f / df;
        d -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    d
}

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

/// Motor torques that do not depend on the state: constant, or modulated
/// by `sin(2 pi f t)`, on top of an optional hold of the start's spring
/// torques (which balances gravity at rest).
#[derive(Debug, Clone, PartialEq)]
pub struct OpenLoop {
    /// Motor torques, motor side, N m.
    pub torque: Vec<f64>,
    /// Modulation frequency, Hz; `None`: constant.
    pub sine_hz: Option<f64>,
    /// Add the spring torque at the start over the ratio (motor side).
    pub hold: bool,
}

impl OpenLoop {
    /// Run `steps` steps of `sim` under these torques. `sample` sees the
    /// simulator, with this step's command applied, at every `every`-th
    /// step and at the last one (`steps` itself, after the last step).
    /// Refused: a torque vector that is not one value per joint.
    pub fn run(
        &self,
        sim: &mut Simulator,
        steps: u64,
        every: u64,
        mut sample: impl FnMut(&Simulator),
    ) -> Result<(), crate::Error> {
        let n = self.torque.len();
        if n != sim.joints().len() {
            return Err(crate::Error::WrongLength {
                what: "open-loop torques",
                given: n,
                joints: sim.joints().len(),
            });
        }
        let hold: Vec<f64> = (0..n)
            .map(|i| {
                if self.hold {
                    sim.spring_torque(i) / sim.joints()[i].ratio
                } else {
                    0.0
                }
            })
            .collect();
        let every = every.max(1);
        let mut cmd = vec![0.0; n];
        for k in 0..=steps {
            let t = sim.time();
            let m = self
                .sine_hz
                .map_or(1.0, |f| (std::f64::consts::TAU * f * t).sin());
            for i in 0..n {
                cmd[i] = hold[i] + self.torque[i] * m;
            }
            sim.set_motor_torque(&cmd);
            if k % every == 0 || k == steps {
                sample(sim);
            }
            if k < steps {
                sim.step();
                if let Some(what) = sim.non_finite() {
                    return Err(crate::Error::NonFinite {
                        what,
                        t: sim.time(),
                    });
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The series turn against `sin_cos` of the turned angle: within a few
    /// ulp over the increments RK4's stages take and up to the series'
    /// limit, on angles across several turns; beyond the limit it is
    /// mrr's `sin_cos` itself.
    #[test]
    fn turned_angles_equal_sin_cos() {
        let mut worst = 0.0f64;
        for i in 0..2000 {
            let q0 = -20.0 + 0.0201 * i as f64;
            let base = q0.sin_cos();
            for d in [0.0, 1e-9, -3e-6, 1e-4, -2.5e-3, 0.03, -SMALL_TURN] {
                let q = q0 + d;
                let (s, c) = turned(base, q, q0);
                let (ws, wc) = q.sin_cos();
                worst = worst.max((s - ws).abs()).max((c - wc).abs());
            }
            let far = q0 + 0.5;
            assert_eq!(turned(base, far, q0), sin_cos(far));
        }
        assert!(worst < 1e-15, "worst {worst:e}");
    }

    /// The sines and cosines a step carries over to the next stay within
    /// 2e-15 of `sin_cos` of the state's angles over a fast swing of
    /// puma6 (2 rad/s at every joint, 5,000 steps), and `set_state`
    /// makes the next step compute them afresh.
    #[test]
    fn carried_sines_and_cosines_stay_with_sin_cos() {
        let cat = mrr_catalog::embedded().unwrap();
        let m = Model::new(&mrr_assembly::resolve(&cat, "puma6").unwrap()).unwrap();
        let joints = crate::flex_joints(&m, &cat).unwrap();
        let n = m.dof();
        let mut sim = Simulator::new(&m, None, joints, SimConfig::default());
        let q: Vec<f64> = (0..n).map(|i| 0.3 - 0.2 * i as f64).collect();
        sim.set_rest(&q);
        let (theta, qd) = (sim.theta().to_vec(), vec![2.0; n]);
        let theta_d: Vec<f64> = sim.joints().iter().map(|j| 2.0 * j.ratio).collect();
        sim.set_state(&q, &qd, &theta, &theta_d);
        let mut worst = 0.0f64;
        for _ in 0..5000 {
            sim.step();
            for (sc, q) in sim.sc0.iter().zip(sim.q()) {
                let (s, c) = q.sin_cos();
                worst = worst.max((sc.0 - s).abs()).max((sc.1 - c).abs());
            }
        }
        // 1.1e-15 here; with RECOMPUTE_SIN_COS raised to 1e6 (no
        // recomputing) the values drift to 5e-15 and this fails.
        assert!(worst < 2e-15, "worst {worst:e}");
        assert!(worst > 0.0, "the carry is exercised");
        sim.set_state(&q, &qd, &theta, &theta_d);
        assert_eq!(sim.carried, RECOMPUTE_SIN_COS);
    }
}
