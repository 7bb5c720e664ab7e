//! The joint controllers: the robust backstepping saturation-type law of
//! thesis chapter 4, a PID baseline, and the velocity observer of eqs.
//! 5.1-5.2. Each `step` is pure arithmetic on fixed-size state: no
//! allocation, no I/O, and the same inputs give the same output.

use crate::{Constants, JointBounds};
use serde::{Deserialize, Serialize};

/// What one joint's controller reads at a control instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointState {
    /// Link angle, rad.
    pub q: f64,
    /// Link velocity (measured or estimated), rad/s.
    pub qd: f64,
    /// Motor angle, motor rad.
    pub theta: f64,
    /// Motor velocity, motor rad/s.
    pub theta_d: f64,
}

/// Parameters of the robust law that are not bounds: the link gain of the
/// fictitious control, the motor PD gains and the saturation term of 4.43.
///
/// The link derivative gain is not a parameter: it is K2 = K12 / J_max,
/// the choice after eq. 4.35 that removes the link acceleration from the
/// rate of the fictitious control, so that the law can compute that rate
/// (see [`Robust::step`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobustParams {
    /// The link proportional gain of the fictitious control (thesis K1) as
    /// a multiple of the collocated gain `K11 / J_max`
    /// ([`RobustParams::link_kp`]); 1 is collocated. A multiple, not a
    /// value, so that a tuning carries over to another configuration of
    /// the robot with the meaning it had.
    pub link_gain: f64,
    /// Motor proportional gain K3, 1/s^2.
    pub k3: f64,
    /// Motor derivative gain K4, 1/s.
    pub k4: f64,
    /// K'30 of eq. 4.39, N m; `None` (the default): from the bounds.
    #[serde(default)]
    pub k30: Option<f64>,
    /// K'31 of eq. 4.38, N m s/rad; `None` (the default): from the bounds
    /// with this link gain and the worst-case link inertia.
    #[serde(default)]
    pub k31: Option<f64>,
    /// K32 of eq. 4.41: the boundary layer of the saturation, motor rad/s.
    pub k32: f64,
    /// K33 of eq. 4.41: the gain of the saturation term.
    pub k33: f64,
    /// How the fictitious control compensates the link uncertainty.
    #[serde(default)]
    pub delta_f: DeltaF,
}

/// The compensation term `mu_r` of the fictitious control (4.17, 4.21).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeltaF {
    /// As printed: `mu_r = Delta f = K10 + K11 q + K12 q' - K13 delta^3`
    /// (4.15, 4.21). K10, the bound on Coulomb friction, gravity and the
    /// disturbance, enters with a fixed sign.
    #[default]
    AsPrinted,
    /// The saturation-type reading: the known parts as printed, the bounded
    /// part with the sign that makes 4.20 hold,
    /// `mu_r = K10 sat(e1' / eps) + K11 q + K12 q' - K13 delta^3`.
    /// Step 4.20 bounds `e1' (f - mu_r)` by `e1' (Delta f - mu_r)`, which
    /// holds for `e1' >= 0` only; with the sign of `e1'` on K10 it holds for
    /// both (up to the boundary layer `eps`, rad/s). Inside the layer the
    /// rate of `sat` needs the link acceleration, which no joint measures;
    /// the law leaves it out of `e2'` there, and only there.
    Saturated {
        /// Boundary layer, rad/s.
        eps: f64,
    },
}

/// What a loop's velocity readings are made of: the basis of the
/// boundary-layer rule ([`VelocityNoise::boundary_layer`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityNoise {
    /// Control rate, Hz: velocities are encoder differences over 1 / rate.
    pub rate_hz: f64,
    /// Link angle resolution, rad (one count of the link encoder, or of
    /// the motor encoder divided by the ratio where there is none).
    pub link_resolution: f64,
    /// Motor angle resolution, motor rad.
    pub motor_resolution: f64,
    /// Standard deviation of the encoder noise, rad.
    pub noise_std: f64,
    /// The first-order filter on the differenced velocities, as its
    /// coefficient `a` at the rate (`v_k = a v_(k-1) + (1 - a) raw_k`; 0:
    /// none).
    #[serde(default)]
    pub velocity_filter: f64,
}

impl VelocityNoise {
    /// The standard deviation of a velocity taken as the difference of two
    /// readings `dt` apart, each with Gaussian noise `s` and a uniform
    /// quantization error of one count `r`: `sqrt(2 (s^2 + r^2 / 12)) / dt`.
    ///
    /// With the filter, white noise of that standard deviation comes out
    /// scaled by `sqrt((1 - a) / (1 + a))` (the filter's noise gain). The
    /// difference's noise is not white (successive differences share a
    /// reading), so this is the figure for the boundary layer's rule, not
    /// a bound.
    pub fn difference_std(&self, resolution: f64) -> f64 {
        let a = self.velocity_filter.clamp(0.0, 1.0 - 1e-12);
        (2.0 * (self.noise_std.powi(2) + resolution.powi(2) / 12.0)).sqrt()
            * self.rate_hz
            * ((1.0 - a) / (1.0 + a)).sqrt()
    }

    /// The rule for the saturation's boundary layer K32 (motor rad/s), the
    /// larger of two floors:
    /// - three standard deviations of the noise in `e2'`, so that noise
    ///   cannot flip the term from one limit to the other from sample to
    ///   sample (chatter). The law computes `e2' = N phi' - theta'` with
    ///   `phi'` carrying the link velocity with the factor
    ///   `1 - J_max K1 / K11 = 1 - link_gain` (eq. 4.34), so
    ///   `sd(e2') = sqrt((N (1 - link_gain) sd(q'))^2 + sd(theta')^2)`;
    /// - inside the layer the term is a damping gain of slope
    ///   `K33 beta / K32` on the motor; a sampled damping gain `c` on the
    ///   motor inertia is stable for `c dt / J_m < 2`, and the rule keeps it
    ///   at most 1: `K32 >= K33 beta_max dt / J_m`, with `beta_max` the
    ///   largest `beta` (4.27) the bounds allow.
    pub fn boundary_layer(&self, b: &JointBounds, link_gain: f64, k33: f64) -> f64 {
        self.noise_layer(b, link_gain)
            .max(k33 * beta_max(b) / (self.rate_hz * b.motor_inertia))
    }

    /// The first floor of [`VelocityNoise::boundary_layer`] alone: three
    /// standard deviations of the noise in `e2'`, motor rad/s.
    pub fn noise_layer(&self, b: &JointBounds, link_gain: f64) -> f64 {
        let link = b.ratio * (1.0 - link_gain).abs() * self.difference_std(self.link_resolution);
        let motor = self.difference_std(self.motor_resolution);
        3.0 * link.hypot(motor)
    }

    /// The rule for the saturated reading's boundary layer on `e1'`
    /// (rad/s): three standard deviations of the link velocity's noise.
    pub fn link_layer(&self) -> f64 {
        3.0 * self.difference_std(self.link_resolution)
    }
}

impl RobustParams {
    /// The robust law's starting parameters for a joint with bounds `b` run
    /// at `noise.rate_hz`, the one source every caller (experiment, demo,
    /// controller node) starts from:
    /// - link gain 1: K1 = K11 / J_max, the collocated gain: with it the
    ///   measured link angle and velocity cancel from `phi` and `phi'`
    ///   (`J K1 e1 + K11 q = K11 qd`), so the motor tracks `N` times the
    ///   desired link angle plus the deflection its feedforward needs, and
    ///   no link-encoder noise or flexspline mode enters the motor loop;
    /// - motor gains K4 = min(200 /s, f / 4) and K3 = K4^2 / 2 (damping
    ///   0.7 of the motor loop alone, and K4 dt <= 1/4 at any rate);
    /// - K'30 and K'31 from the bounds;
    /// - the boundary layer K32 from [`VelocityNoise::boundary_layer`] and
    ///   K33 = 0.3 (table 5.7's third row).
    pub fn initial(b: &JointBounds, noise: &VelocityNoise) -> RobustParams {
        let f = noise.rate_hz;
        let k4 = 200f64.min(f / 4.0);
        let k33 = 0.3;
        RobustParams {
            link_gain: 1.0,
            k3: k4 * k4 / 2.0,
            k4,
            k30: None,
            k31: None,
            k32: noise.boundary_layer(b, 1.0, k33),
            k33,
            delta_f: DeltaF::AsPrinted,
        }
    }

    /// Table 5.7, joints 1 to 3 of the ESI robot, the preset
    /// `--params thesis-5.7`. The table prints no link gain: the
    /// collocated one is assumed. Its k30 and k31 are read as the K'30 and K'31
    /// of eqs. 4.38-4.39; its K3 and K4 are not SI (docs/thesis-notes.md).
    pub fn table_5_7() -> [RobustParams; 3] {
        let row = |k3, k4, k30, k31, k32, k33| RobustParams {
            link_gain: 1.0,
            k3,
            k4,
            k30: Some(k30),
            k31: Some(k31),
            k32,
            k33,
            delta_f: DeltaF::AsPrinted,
        };
        [
            row(0.25, 0.025, 0.1, 0.2, 1.0, 0.12),
            row(0.15, 0.005, 0.1, 0.1, 1.0, 0.8),
            row(0.35, 0.025, 0.1, 0.2, 0.01, 0.3),
        ]
    }

    /// Table 5.7 for `n` joints (its third row for joints past the third).
    pub fn thesis_5_7(n: usize) -> Vec<RobustParams> {
        let t = RobustParams::table_5_7();
        (0..n).map(|i| t[i.min(2)]).collect()
    }

    /// The link gain K1 on a joint with bounds `b`, 1/s^2:
    /// `link_gain K11 / J_max`.
    pub fn link_kp(&self, b: &JointBounds) -> f64 {
        self.link_gain * b.constants.k11 / b.inertia[1]
    }

    /// Every parameter out of range, as `field: why`; empty when usable.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut need = |field: &str, v: f64, ok: bool| {
            if !(v.is_finite() && ok) {
                out.push(format!("{field}: {v} is out of range"));
            }
        };
        need("link_gain", self.link_gain, self.link_gain > 0.0);
        need("k3", self.k3, self.k3 >= 0.0);
        need("k4", self.k4, self.k4 >= 0.0);
        need("k32", self.k32, self.k32 > 0.0);
        need("k33", self.k33, self.k33 >= 0.0);
        for (field, v) in [("k30", self.k30), ("k31", self.k31)] {
            if let Some(v) = v {
                need(field, v, v >= 0.0);
            }
        }
        if let DeltaF::Saturated { eps } = self.delta_f {
            need("delta_f.saturated.eps", eps, eps > 0.0);
        }
        out
    }
}

/// The largest `beta` of eq. 4.27 the bounds allow, N m:
/// `K20 + K21 N (v_max + delta'_max) + K22 delta_max + K23 delta_max^3`,
/// at the fastest motor speed and the largest deflection.
pub fn beta_max(b: &JointBounds) -> f64 {
    let c = &b.constants;
    let (d, speed) = (
        b.deflection,
        b.ratio * (b.motion.velocity + b.deflection_rate),
    );
    c.k20 + c.k21 * speed + c.k22 * d + c.k23 * d.powi(3)
}

/// K31 of eq. 4.35 for link gain `link_kp`, motor rad per link rad/s:
/// `N / K11 max |J K1 - K11|` over the link inertia's range
/// `[J_min, J_max]`. It is linear in J, so the worst case is an end: J_min
/// whenever `J_max K1 < K11`, the usual case.
pub fn k31(b: &JointBounds, link_kp: f64) -> f64 {
    let k11 = b.constants.k11;
    let worst = (b.inertia[0] * link_kp - k11)
        .abs()
        .max((b.inertia[1] * link_kp - k11).abs());
    b.ratio / k11 * worst
}

/// K'31 of eq. 4.38 for link gain `link_kp`, N m s/rad: with the ideal
/// `|e1'| = |e2'| / N` (our N), `J_m ((K31 + K11 / (N J_min)) / N + 1)`;
/// the link dynamics' `K11 / J` is largest at J_min.
pub fn k31_prime(b: &JointBounds, link_kp: f64) -> f64 {
    let n = b.ratio;
    b.motor_inertia * ((k31(b, link_kp) + b.constants.k11 / (n * b.inertia[0])) / n + 1.0)
}

/// The robust backstepping controller of one joint (eqs. 4.21 and 4.43).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robust {
    c: Constants,
    p: RobustParams,
    ratio: f64,
    link_inertia: f64,
    link_kd: f64,
    link_kp: f64,
    motor_inertia: f64,
    limit: f64,
    k30: f64,
    k31: f64,
}

impl Robust {
    /// The controller of a joint with these bounds and parameters. The
    /// link inertia of the law is the bound J_max of eq. 4.8; K'30 and K'31
    /// come from the bounds unless `p` sets them (the table 5.7 preset).
    pub fn new(b: &JointBounds, p: RobustParams) -> Self {
        Robust {
            c: b.constants,
            p,
            ratio: b.ratio,
            link_inertia: b.inertia[1],
            link_kd: b.constants.k12 / b.inertia[1],
            motor_inertia: b.motor_inertia,
            limit: b.torque_limit,
            k30: p.k30.unwrap_or(b.constants.k30_prime),
            k31: p.k31.unwrap_or_else(|| k31_prime(b, p.link_kp(b))),
            link_kp: p.link_kp(b),
        }
    }

    /// K'30 and K'31 in use, N m and N m s/rad.
    pub fn saturation_gains(&self) -> (f64, f64) {
        (self.k30, self.k31)
    }

    /// The motor torque for desired `[q, q', q'', q''']` and state `s`,
    /// saturated at the torque limit.
    ///
    /// In our units (ARCHITECTURE.md), with `x = theta / N` the motor angle
    /// on the link side and `delta = x - q`:
    /// - the fictitious control (4.21):
    ///   `phi = (J (qd'' + K1 e1 + K2 e1') + mu_r) / K11` with
    ///   `mu_r = K10 + K11 q + K12 q' - K13 delta^3` (4.15), `J = J_max`
    ///   and `K2 = K12 / J`;
    /// - the one reading of the motor error: the desired motor angle is
    ///   `q2d = N phi`, `e2 = N phi - theta`, and `e2' = N phi' - theta'`
    ///   is its derivative. With `K2 = K12 / J` the link acceleration
    ///   cancels from `phi'` (the first observation after 4.35), which
    ///   leaves what the joint measures (4.34):
    ///   `phi' = (J qd''' + K12 qd'' + J K1 e1' + K11 q' - 3 K13 delta^2 delta') / K11`;
    /// - the feedforward `J_m q2d''` of 4.28 is `J_m N qd''`: `phi''`
    ///   carries the link acceleration again, and this is `q2d''` with
    ///   the link acceleration error at zero;
    /// - then (4.43)
    ///   `tau = J_m (q2d'' + K3 e2 + K4 e2') + K33 e2' / (|e2'| + K32) (K'30 |e2| + K'31 |e2| + beta)`
    ///   with `beta = K20 + K21 |theta'| + K22 |delta| + K23 |delta|^3` (4.27).
    #[inline]
    pub fn step(&self, d: &[f64; 4], s: &JointState) -> f64 {
        self.step_parts(d, s).tau
    }

    /// [`Robust::step`] with its parts: the saturated command, the
    /// saturation term `u1` of 4.41 and the `beta` of 4.27 it scales.
    #[inline]
    pub fn step_parts(&self, d: &[f64; 4], s: &JointState) -> RobustParts {
        let MotorError { e2, e2d, delta } = self.motor_error(d, s);
        let (c, p, n) = (&self.c, &self.p, self.ratio);
        let beta =
            c.k20 + c.k21 * s.theta_d.abs() + c.k22 * delta.abs() + c.k23 * delta.abs().powi(3);
        let u1 =
            p.k33 * e2d / (e2d.abs() + p.k32) * (self.k30 * e2.abs() + self.k31 * e2.abs() + beta);
        let tau = self.motor_inertia * (n * d[2] + p.k3 * e2 + p.k4 * e2d) + u1;
        RobustParts {
            tau: tau.clamp(-self.limit, self.limit),
            u1,
            beta,
        }
    }

    /// The motor error `e2 = N phi - theta` and its rate `e2' = N phi' -
    /// theta'` that [`Robust::step`] acts on, with the deflection.
    #[inline]
    pub fn motor_error(&self, d: &[f64; 4], s: &JointState) -> MotorError {
        let (c, p, n, j) = (&self.c, &self.p, self.ratio, self.link_inertia);
        let e1 = d[0] - s.q;
        let e1d = d[1] - s.qd;
        let delta = s.theta / n - s.q;
        let delta_d = s.theta_d / n - s.qd;
        let bounded = match p.delta_f {
            DeltaF::AsPrinted => c.k10,
            DeltaF::Saturated { eps } => c.k10 * (e1d / eps.max(1e-12)).clamp(-1.0, 1.0),
        };
        let mu = bounded + c.k11 * s.q + c.k12 * s.qd - c.k13 * delta * delta * delta;
        let phi = (j * (d[2] + self.link_kp * e1 + self.link_kd * e1d) + mu) / c.k11;
        let phi_d = (j * d[3] + c.k12 * d[2] + j * self.link_kp * e1d + c.k11 * s.qd
            - 3.0 * c.k13 * delta * delta * delta_d)
            / c.k11;
        MotorError {
            e2: n * phi - s.theta,
            e2d: n * phi_d - s.theta_d,
            delta,
        }
    }
}

/// The robust law's command at one instant with its parts
/// ([`Robust::step_parts`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustParts {
    /// The motor torque, saturated at the limit, N m.
    pub tau: f64,
    /// The saturation term `u1` of 4.41 (before the limit), N m.
    pub u1: f64,
    /// `beta` of 4.27, N m.
    pub beta: f64,
}

/// The backstepping's motor error at one instant ([`Robust::motor_error`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorError {
    /// `e2 = N phi - theta`, motor rad.
    pub e2: f64,
    /// Its rate `N phi' - theta'`, motor rad/s.
    pub e2d: f64,
    /// Flexspline deflection `theta / N - q`, rad.
    pub delta: f64,
}

/// One joint's control law with its state: the one type every loop
/// (experiment, simulated bus, wall clock) steps.
#[derive(Debug, Clone)]
pub enum JointLaw {
    /// The PID baseline.
    Pid(Pid),
    /// The robust law of eqs. 4.21 and 4.43.
    Robust(Robust),
}

impl JointLaw {
    /// The motor torque for desired `[q, q', q'', q''']` and state `s`
    /// (the PID reads only `d[0]` and `s.q`). Allocates nothing.
    #[inline]
    pub fn step(&mut self, d: &[f64; 4], s: &JointState) -> f64 {
        self.step_parts(d, s).0
    }

    /// [`JointLaw::step`], with the robust law's parts ([`RobustParts`];
    /// `None` for the PID). Allocates nothing.
    #[inline]
    pub fn step_parts(&mut self, d: &[f64; 4], s: &JointState) -> (f64, Option<RobustParts>) {
        match self {
            JointLaw::Pid(p) => (p.step(d[0], s.q), None),
            JointLaw::Robust(r) => {
                let parts = r.step_parts(d, s);
                (parts.tau, Some(parts))
            }
        }
    }
}

/// Where the PID's starting poles sit, Hz: [`PidGains::from_bounds`] at
/// this frequency is every loop's default. 4 Hz, not slower: the
/// flexsplines' viscous friction (link side, up to 115 N m s/rad on the
/// large joint) costs a PID tracking error of about `F_ld w A / kp`, which
/// at 2 Hz poles is a fifth of a 2 s sine's amplitude on puma's shoulder.
pub const PID_POLE_HZ: f64 = 4.0;

/// PID gains on the link angle error, producing link-side torque.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PidGains {
    /// N m/rad.
    pub kp: f64,
    /// N m/(rad s).
    pub ki: f64,
    /// N m s/rad.
    pub kd: f64,
    /// Time constant of the derivative filter, s.
    pub tf: f64,
}

impl PidGains {
    /// Gains that place a joint's poles at `hz` with damping 0.7 on its
    /// largest link inertia `J_max` (eq. 4.8): `kp = J w^2`,
    /// `kd = 1.4 J w`, `ki = kp w / 10`, with a derivative filter of `tf`
    /// s. The starting point of the experiment's tuning (link encoder,
    /// `tf` 50 ms), and the gains `mrr control run` derives from a bounds
    /// file (motor encoder, `tf` 5 ms).
    pub fn from_bounds(b: &crate::JointBounds, hz: f64, tf: f64) -> PidGains {
        let w = std::f64::consts::TAU * hz;
        let j = b.inertia[1];
        PidGains {
            kp: j * w * w,
            ki: j * w * w * w / 10.0,
            kd: 1.4 * j * w,
            tf,
        }
    }
}

/// A discrete PID on the link angle with a filtered derivative and
/// conditional-integration anti-windup; its link torque reaches the motor
/// divided by the ratio, and saturates at the motor's torque limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    g: PidGains,
    ratio: f64,
    limit: f64,
    dt: f64,
    integral: f64,
    derivative: f64,
    last_error: Option<f64>,
}

impl Pid {
    /// A PID for a joint with `ratio` and motor torque `limit`, run every `dt` s.
    pub fn new(g: PidGains, ratio: f64, limit: f64, dt: f64) -> Self {
        Pid {
            g,
            ratio,
            limit,
            dt,
            integral: 0.0,
            derivative: 0.0,
            last_error: None,
        }
    }

    /// The motor torque for desired angle `qd` and link angle `q`.
    #[inline]
    pub fn step(&mut self, qd: f64, q: f64) -> f64 {
        let e = qd - q;
        let de = self.last_error.map_or(0.0, |l| (e - l) / self.dt);
        self.last_error = Some(e);
        // First-order filter of the derivative, discretised exactly.
        let a = (-self.dt / self.g.tf.max(1e-9)).exp();
        self.derivative = a * self.derivative + (1.0 - a) * de;
        let unsat = (self.g.kp * e
            + self.g.ki * (self.integral + e * self.dt)
            + self.g.kd * self.derivative)
            / self.ratio;
        let out = unsat.clamp(-self.limit, self.limit);
        // Integrate only while not pushing further into saturation.
        if unsat == out || unsat.signum() != e.signum() {
            self.integral += e * self.dt;
        }
        ((self.g.kp * e + self.g.ki * self.integral + self.g.kd * self.derivative) / self.ratio)
            .clamp(-self.limit, self.limit)
    }
}

/// The velocity observer of eqs. 5.1-5.2: `e_v = -k e_p + p`,
/// `p' = -(k + 1) p + (k^2 + 1) e_p`, updated once per control period.
///
/// Resolved reading: this is the filter of Burg, Dawson et al. whose output
/// tends to `-(e_p' + e_p)` for frequencies well below `k`, not to `e_p'`;
/// so the velocity-error estimate is `-(e_v + e_p)`. [`Observer::velocity_error`]
/// returns that; [`Observer::filter_output`] returns `e_v` as printed.
///
/// Discretization: section 5.1 updates `p` by forward Euler, which needs
/// `(k + 1) dt < 2` and diverges at k = 200 below 100.5 Hz. Here `p` is the
/// exact solution of its linear ODE over the period for an input that is
/// linear between the two samples (the ramp-invariant, or first-order-hold,
/// discretization): `p_k = a p_(k-1) + b0 e_(k-1) + b1 e_k` with
/// `a = exp(-(k + 1) dt)`. It is stable at every rate (`0 < a < 1`), exact
/// for ramps, and keeps the estimate's gain on a slow signal at any rate,
/// which a zero-order hold does not: with k dt >> 1 it would see every
/// sample as a step and overshoot the rate by k dt / 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observer {
    k: f64,
    a: f64,
    b0: f64,
    b1: f64,
    p: f64,
    ev: f64,
    last: f64,
}

impl Observer {
    /// An observer of gain `k` (1/s) updated every `dt` s.
    pub fn new(k: f64, dt: f64) -> Self {
        let alpha = k + 1.0;
        let beta = k * k + 1.0;
        let x = alpha * dt;
        let a = (-x).exp();
        // b0 = beta (1 - a (1 + x)) / (alpha x), b1 = beta ((1 - a) - (1 - a (1 + x)) / x) / alpha;
        // expm1 keeps both accurate when x is small.
        let one_minus_a = -(-x).exp_m1();
        let c = (one_minus_a - x * a) / x;
        Observer {
            k,
            a,
            b0: beta * c / alpha,
            b1: beta * (one_minus_a - c) / alpha,
            p: 0.0,
            ev: 0.0,
            last: 0.0,
        }
    }

    /// Feed the position error `e_p` of this instant; returns the velocity-error estimate.
    #[inline]
    pub fn update(&mut self, ep: f64) -> f64 {
        self.p = self.a * self.p + self.b0 * self.last + self.b1 * ep;
        self.last = ep;
        self.ev = -self.k * ep + self.p;
        self.velocity_error()
    }

    /// `e_v` of eq. 5.1.
    pub fn filter_output(&self) -> f64 {
        self.ev
    }

    /// The velocity-error estimate `-(e_v + e_p)`.
    pub fn velocity_error(&self) -> f64 {
        -(self.ev + self.last)
    }
}
