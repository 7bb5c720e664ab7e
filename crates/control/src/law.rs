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

/// Parameters of the robust law that are not bounds: table 5.7's columns
/// and the link gains of the fictitious control.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustParams {
    /// Link proportional gain of the fictitious control (thesis K1), 1/s^2.
    pub link_kp: f64,
    /// Link derivative gain (thesis K2), 1/s; `None`: K12 / J_max from the
    /// bounds, the choice after eq. 4.35.
    pub link_kd: Option<f64>,
    /// Motor proportional gain K3, 1/s^2.
    pub k3: f64,
    /// Motor derivative gain K4, 1/s.
    pub k4: f64,
    /// K'30 of eq. 4.43; `None`: from the bounds.
    pub k30: Option<f64>,
    /// K'31 of eq. 4.43; `None`: from the bounds.
    pub k31: Option<f64>,
    /// K32 of eq. 4.43 (the smoothing of the saturation), motor rad/s.
    pub k32: f64,
    /// K33 of eq. 4.43 (the gain of the saturation term).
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
    /// both (up to the boundary layer `eps`, rad/s).
    Saturated {
        /// Boundary layer, rad/s.
        eps: f64,
    },
}

impl RobustParams {
    /// The robust law's default parameters for `n` joints, the one source
    /// every caller (experiment, demo, controller node) starts from: link
    /// gain 900 /s^2, K3 = 2e4 /s^2, K4 = 200 /s (stable at 1 kHz on the
    /// ESI configuration 1), and table 5.7's nonlinear parameters (its third
    /// row for joints past the third).
    pub fn initial(n: usize) -> Vec<RobustParams> {
        let table = RobustParams::table_5_7();
        (0..n)
            .map(|i| RobustParams {
                link_kp: 900.0,
                k3: 2.0e4,
                k4: 200.0,
                ..table[i.min(2)]
            })
            .collect()
    }

    /// Table 5.7, joints 1 to 3 of the ESI robot. The table prints no link
    /// gains: `link_kp` 100 /s^2 is assumed and `link_kd` comes from the
    /// bounds; its k30 and k31 are read as the K'30 and K'31 of eq. 4.43.
    pub fn table_5_7() -> [RobustParams; 3] {
        let row = |k3, k4, k30, k31, k32, k33| RobustParams {
            link_kp: 100.0,
            link_kd: None,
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
}

/// The robust backstepping controller of one joint (eqs. 4.21 and 4.43).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robust {
    c: Constants,
    p: RobustParams,
    ratio: f64,
    link_inertia: f64,
    motor_inertia: f64,
    limit: f64,
}

impl Robust {
    /// The controller of a joint with these bounds and parameters. The
    /// link inertia of the law is the bound J_max of eq. 4.8.
    pub fn new(b: &JointBounds, p: RobustParams) -> Self {
        Robust {
            c: b.constants,
            p,
            ratio: b.ratio,
            link_inertia: b.inertia[1],
            motor_inertia: b.motor_inertia,
            limit: b.torque_limit,
        }
    }

    /// The motor torque for desired `[q, q', q'', q''']` and state `s`,
    /// saturated at the torque limit.
    ///
    /// In our units (ARCHITECTURE.md): with `x = theta / N` the motor angle
    /// on the link side and `delta = x - q`, the fictitious control (4.21) is
    /// `phi = (J (qd'' + K1 e1 + K2 e1') + Delta f) / K11` with
    /// `Delta f = K10 + K11 q + K12 q' - K13 delta^3` (4.15), the desired
    /// motor angle is `N phi` and its rates `N qd'`, `N qd''`; then (4.43)
    /// `tau = J_m (theta_d'' + K3 e2 + K4 e2') + K33 e2' / (|e2'| + K32) (K'30 |e2| + K'31 |e2| + beta)`
    /// with `beta = K20 + K21 |theta'| + K22 |delta| + K23 |delta|^3` (4.27).
    #[inline]
    pub fn step(&self, d: &[f64; 4], s: &JointState) -> f64 {
        let (c, p, n) = (&self.c, &self.p, self.ratio);
        let e1 = d[0] - s.q;
        let e1d = d[1] - s.qd;
        let delta = s.theta / n - s.q;
        let kd = p.link_kd.unwrap_or(c.link_kd);
        let bounded = match p.delta_f {
            DeltaF::AsPrinted => c.k10,
            DeltaF::Saturated { eps } => c.k10 * (e1d / eps.max(1e-12)).clamp(-1.0, 1.0),
        };
        let df = bounded + c.k11 * s.q + c.k12 * s.qd - c.k13 * delta * delta * delta;
        let phi = (self.link_inertia * (d[2] + p.link_kp * e1 + kd * e1d) + df) / c.k11;
        let e2 = n * phi - s.theta;
        let e2d = n * d[1] - s.theta_d;
        let beta =
            c.k20 + c.k21 * s.theta_d.abs() + c.k22 * delta.abs() + c.k23 * delta.abs().powi(3);
        let (k30, k31) = (p.k30.unwrap_or(c.k30_prime), p.k31.unwrap_or(c.k31_prime));
        let u1 = p.k33 * e2d / (e2d.abs() + p.k32) * (k30 * e2.abs() + k31 * e2.abs() + beta);
        let tau = self.motor_inertia * (n * d[2] + p.k3 * e2 + p.k4 * e2d) + u1;
        tau.clamp(-self.limit, self.limit)
    }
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
        match self {
            JointLaw::Pid(p) => p.step(d[0], s.q),
            JointLaw::Robust(r) => r.step(d, s),
        }
    }
}

/// Where the PID's starting poles sit, Hz: [`PidGains::from_bounds`] at
/// this frequency is every loop's default.
pub const PID_POLE_HZ: f64 = 2.0;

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
/// `p' = -(k + 1) p + (k^2 + 1) e_p`, updated once per control period from
/// the previous `p` and `e_p` (forward Euler, as section 5.1 says).
///
/// Resolved reading: this is the filter of Burg, Dawson et al. whose output
/// tends to `-(e_p' + e_p)` for frequencies well below `k`, not to `e_p'`;
/// so the velocity-error estimate is `-(e_v + e_p)`. [`Observer::velocity_error`]
/// returns that; [`Observer::filter_output`] returns `e_v` as printed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observer {
    k: f64,
    dt: f64,
    p: f64,
    ev: f64,
    last: f64,
}

impl Observer {
    /// An observer of gain `k` (1/s) updated every `dt` s.
    pub fn new(k: f64, dt: f64) -> Self {
        Observer {
            k,
            dt,
            p: 0.0,
            ev: 0.0,
            last: 0.0,
        }
    }

    /// Feed the position error `e_p` of this instant; returns the velocity-error estimate.
    #[inline]
    pub fn update(&mut self, ep: f64) -> f64 {
        let k = self.k;
        self.p += self.dt * (-(k + 1.0) * self.p + (k * k + 1.0) * self.last);
        self.last = ep;
        self.ev = -k * ep + self.p;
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
