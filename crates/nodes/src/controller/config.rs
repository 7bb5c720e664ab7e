//! What configures the controller: its joints, rate and supervision, from
//! settings or a bounds file.

use mrr_control::{PID_POLE_HZ, PidGains, RobustParams, SineSpec};

/// What the controller knows of one joint: its gear ratio, torque limit
/// and gains. The rest (rated torque, encoder resolution) it reads from the
/// drive by SDO at boot.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlledJoint {
    /// Reduction ratio N.
    pub ratio: f64,
    /// Motor torque limit, N m.
    pub torque_limit: f64,
    /// PID gains (link side, N m per rad).
    pub pid: PidGains,
    /// Run the robust law (eqs. 4.21, 4.43) with these bounds and
    /// parameters instead of the PID. It needs the link angle: the boot
    /// maps the drive's link encoder ([`ADDITIONAL_POSITION_ACTUAL_VALUE`](mrr_canopen::od::entries::ADDITIONAL_POSITION_ACTUAL_VALUE))
    /// into TPDO2.
    pub robust: Option<Box<(mrr_control::JointBounds, RobustParams)>>,
    /// The joint's range `[lower, upper]`, rad (link side): the boot sets
    /// the drive's software position limits ([`SOFTWARE_POSITION_LIMIT`](mrr_canopen::od::entries::SOFTWARE_POSITION_LIMIT))
    /// [`SOFT_LIMIT_DEG`]
    /// inside it, so the drive quick-stops before the end stop. `None`:
    /// no limits are written.
    pub range: Option<[f64; 2]>,
    /// The error tube its bounds were proven over ([`mrr_control::Tube`]):
    /// the joint that leaves it stops the loop
    /// ([`ReactionKind::TubeLeft`](crate::ReactionKind::TubeLeft)), because
    /// outside it the bounds the law was built on no longer hold. `None`:
    /// bounds over the desired motion alone, no tube supervised.
    pub tube: Option<mrr_control::Tube>,
}

/// How far inside a joint's range the software position limits sit, deg.
pub const SOFT_LIMIT_DEG: f64 = 2.0;

/// Settings of the controller node.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerConfig {
    /// SYNC (control) rate, Hz.
    pub rate_hz: f64,
    /// Cycles without feedback before a quick stop.
    pub watchdog_cycles: u32,
    /// Heartbeat consumer timeout, s.
    pub heartbeat_timeout: f64,
    /// Seconds after a reaction to try a fault reset; `None`: stay stopped.
    pub fault_reset: Option<f64>,
    /// How long to wait for an SDO answer before asking again, s (each
    /// request is sent up to five times).
    pub sdo_timeout: f64,
    /// The largest tracking error, deg.
    pub max_error_deg: f64,
    /// The following-error window (deg) and how long a joint may be
    /// outside it (s).
    pub following_error: (f64, f64),
    /// One per drive, node ids 1..=n in order.
    pub joints: Vec<ControlledJoint>,
}

impl ControllerConfig {
    /// The controller for joints with these bounds at `rate_hz`, running
    /// the PID with [`default_settings`].
    pub fn from_bounds(bounds: &[mrr_control::JointBounds], rate_hz: f64) -> Self {
        let s = default_settings(
            bounds,
            rate_hz,
            mrr_control::LawKind::Pid,
            mrr_control::DeltaF::AsPrinted,
            1.0,
            None,
        );
        ControllerConfig::from_settings(bounds, &s)
    }

    /// The controller `settings` describe for joints with these bounds
    /// (one parameter set per joint; [`ControllerSettings::problems`]
    /// checks that).
    ///
    /// [`ControllerSettings::problems`]: mrr_control::ControllerSettings::problems
    pub fn from_settings(
        bounds: &[mrr_control::JointBounds],
        c: &mrr_control::ControllerSettings,
    ) -> Self {
        let robust = c.law == mrr_control::LawKind::Robust;
        let s = &c.supervision;
        ControllerConfig {
            rate_hz: c.rate_hz,
            watchdog_cycles: s.watchdog_cycles(c.rate_hz),
            heartbeat_timeout: s.heartbeat_timeout_s,
            fault_reset: s.fault_reset_s,
            sdo_timeout: s.sdo_timeout_s,
            max_error_deg: s.max_error_deg,
            following_error: (s.following_error_deg, s.following_error_timeout_s),
            joints: bounds
                .iter()
                .zip(c.pid.iter().zip(&c.robust))
                .map(|(b, (pid, r))| ControlledJoint {
                    ratio: b.ratio,
                    torque_limit: b.torque_limit,
                    pid: *pid,
                    robust: robust.then(|| Box::new((b.clone(), *r))),
                    range: b.range,
                    tube: (b.tube != mrr_control::Tube::NONE).then_some(b.tube),
                })
                .collect(),
        }
    }
}

/// The highest control rate a node runs, Hz: the plant integrates at 10 kHz.
pub const MAX_RATE_HZ: f64 = 5000.0;

/// The SDO answer timeout of a wall-clock controller, s: a loaded machine
/// delays a reply across processes by tens of milliseconds.
pub const WALL_SDO_TIMEOUT_S: f64 = 0.05;

/// The controller settings a bounds file gets by default, for joints with
/// these bounds at `rate_hz` running `law`: PID gains by
/// [`PidGains::from_bounds`] at [`PID_POLE_HZ`] with a 5 ms derivative filter (the
/// feedback is the motor encoder: a 50 ms filter, right for a link
/// encoder, lets puma's shoulder drift unstable over 20 s at 500 Hz); the
/// robust law's [`RobustParams::initial`] for the drives' encoders
/// ([`crate::drive_velocity_noise`]) with `delta_f` and `link_gain` (the
/// boundary layer re-sized by its rule for that gain), or `preset`'s
/// parameters with that link gain; the wall-clock watchdog ([`crate::WATCHDOG_S`]), heartbeat
/// timeout ([`crate::HEARTBEAT_TIMEOUT_S`]) and SDO timeout
/// ([`WALL_SDO_TIMEOUT_S`]); no fault reset.
pub fn default_settings(
    bounds: &[mrr_control::JointBounds],
    rate_hz: f64,
    law: mrr_control::LawKind,
    delta_f: mrr_control::DeltaF,
    link_gain: f64,
    preset: Option<&[RobustParams]>,
) -> mrr_control::ControllerSettings {
    let noise = crate::drive_velocity_noise(rate_hz);
    mrr_control::ControllerSettings {
        rate_hz,
        law,
        pid: bounds
            .iter()
            .map(|b| PidGains::from_bounds(b, PID_POLE_HZ, 0.005))
            .collect(),
        robust: bounds
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let p = match preset.and_then(|p| p.get(i).copied()) {
                    Some(p) => p,
                    None => {
                        let p = RobustParams::initial(b, &noise);
                        RobustParams {
                            k32: noise.boundary_layer(b, link_gain, p.k33),
                            ..p
                        }
                    }
                };
                RobustParams {
                    delta_f,
                    link_gain,
                    ..p
                }
            })
            .collect(),
        supervision: mrr_control::Supervision {
            watchdog_s: crate::WATCHDOG_S,
            heartbeat_timeout_s: crate::HEARTBEAT_TIMEOUT_S,
            fault_reset_s: None,
            sdo_timeout_s: WALL_SDO_TIMEOUT_S,
            max_error_deg: mrr_control::MAX_ERROR_DEG,
            following_error_deg: mrr_control::FOLLOWING_ERROR.0,
            following_error_timeout_s: mrr_control::FOLLOWING_ERROR.1,
        },
    }
}

impl ControllerConfig {
    /// The controller a bounds file configures: its law, gains, rate and
    /// supervision, following `trajectory` (the file's own when `None`)
    /// on every joint. Nothing else: the file is the whole configuration.
    ///
    /// Refused: a file with an out-of-range value (every one named), a rate
    /// outside `(0, MAX_RATE_HZ]` or one whose frames a bus of `bitrate`
    /// cannot carry ([`crate::CycleLoad`]), and a trajectory faster than the
    /// one the bounds were computed for, because the bounds would not hold
    /// for it.
    pub fn from_file(
        file: &mrr_control::BoundsFile,
        bitrate: f64,
        trajectory: Option<SineSpec>,
    ) -> Result<(ControllerConfig, SineSpec), crate::Error> {
        let own = file
            .checked_trajectory()
            .map_err(|why| crate::Error::Config {
                name: "bounds",
                why,
            })?;
        let c = &file.controller;
        let rate_hz = c.rate_hz;
        if rate_hz > MAX_RATE_HZ {
            return Err(crate::Error::Config {
                name: "rate_hz",
                why: format!("{rate_hz} Hz: a rate is at most {MAX_RATE_HZ} Hz"),
            });
        }
        let robust = c.law == mrr_control::LawKind::Robust;
        let link = if robust { file.joints.len() } else { 0 };
        crate::CycleLoad::of(file.joints.len(), link).check(rate_hz, bitrate)?;
        let want = trajectory.unwrap_or(own);
        if !file.motion.covers(&want.motion()) {
            return Err(crate::Error::Config {
                name: "trajectory",
                why: format!(
                    "{want} is faster than the bounds were computed for ({}): recompute them with mrr bounds --trajectory",
                    file.trajectory
                ),
            });
        }
        let cfg = ControllerConfig::from_settings(&file.joints, c);
        Ok((cfg, want))
    }
}
