//! `mrr bounds`: joint bounds and control-law constants, for the
//! controller to load.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::{AssemblyArg, LawArg, ParamsArg};
use crate::output::{Table, emit};
use mrr_catalog::Catalog;
use mrr_control::{BoundsFile, DeltaF, SineSpec};
use std::fmt::Write as _;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub assembly: AssemblyArg,
    /// Largest payload at the tool centre point, kg, 0 to 1000 (the cap
    /// `screen --payload` has).
    #[arg(
        long,
        value_name = "KG",
        default_value_t = 13.6,
        allow_negative_numbers = true
    )]
    pub payload: f64,
    /// Desired motion of every joint: sine:AMPLITUDE_DEG,PERIOD_S (eq. 5.3).
    #[arg(long, default_value = "sine:90,10")]
    pub trajectory: SineSpec,
    /// The robust law's link gain as a multiple of the collocated gain
    /// K11 / J_max (1: the motor tracks the desired link angle plus the
    /// deflection its feedforward needs; no link-encoder noise enters).
    #[arg(long, default_value_t = 1.0)]
    pub link_gain: f64,
    /// The bound search stops refining once a bound is within this fraction
    /// of the largest value found; the bound is proven either way.
    #[arg(long, default_value_t = mrr_control::Config::TOLERANCE)]
    pub tolerance: f64,
    /// The bound search's work per bound, in coefficient passes (the default
    /// is 4e7); more work gives tighter bounds on 5- and
    /// 6-joint robots.
    #[arg(long, default_value_t = mrr_control::Config::WORK)]
    pub work: usize,
    /// Control rate the controller's parameters are for, Hz (the file
    /// configures the whole controller: law, gains, rate, supervision).
    #[arg(long, default_value_t = 500.0)]
    pub rate: f64,
    /// The law the controller runs on every joint.
    #[arg(long, value_enum, default_value_t = LawArg::Pid)]
    pub law: LawArg,
    /// Where the robust law's parameters come from: the bounds (default)
    /// or the thesis's table 5.7 as a preset.
    #[arg(long, value_enum, default_value_t = ParamsArg::Bounds)]
    pub params: ParamsArg,
    /// The robust law's compensation term of eq. 4.21: `printed` (Delta f
    /// of 4.15, K10 with a fixed sign) or `saturated[:EPS]` (K10 with the
    /// sign of the link velocity error, the reading that makes 4.20 hold).
    #[arg(long, default_value = "printed")]
    pub delta_f: DeltaF,
    /// An error tube around the desired motion that the bounds also cover:
    /// `POSITION_DEG,VELOCITY_RAD_S,ACCELERATION_RAD_S2`, `default` (the
    /// trajectory's: 10 deg, 1.25 A w, 400 A w^2), or `none` (the default:
    /// the desired motion alone).
    #[arg(long, value_name = "DEG,RAD/S,RAD/S^2")]
    pub tube: Option<TubeArg>,
    /// Relative spread of the friction the bounds cover (each trial's or
    /// unit's friction within 1 +- this of the catalog's; the experiment's
    /// trials use 0.1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub friction_spread: f64,
}

/// `--tube`: three widths, `default` (`None` here: the trajectory's) or
/// `none`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeArg(pub Option<mrr_control::Tube>);

impl std::str::FromStr for TubeArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => return Ok(TubeArg(Some(mrr_control::Tube::NONE))),
            "default" => return Ok(TubeArg(None)),
            _ => {}
        }
        let v: Vec<&str> = s.split(',').collect();
        let [p, v, a] = v[..] else {
            return Err(format!(
                "`{s}`: expected POSITION_DEG,VELOCITY_RAD_S,ACCELERATION_RAD_S2 or `none`"
            ));
        };
        let num = |name: &str, x: &str| -> Result<f64, String> {
            match x.trim().parse::<f64>() {
                Ok(f) if f.is_finite() && f >= 0.0 => Ok(f),
                _ => Err(format!("tube {name} `{x}`: must be a number >= 0")),
            }
        };
        Ok(TubeArg(Some(mrr_control::Tube {
            position: num("position", p)?.to_radians(),
            velocity: num("velocity", v)?,
            acceleration: num("acceleration", a)?,
        })))
    }
}

impl Table for BoundsFile {
    fn table(&self) -> String {
        let m = &self.motion;
        let mut s = format!(
            "{}: bounds for payloads 0..{} kg and {} (speed <= {:.4} rad/s, acceleration <= {:.4} rad/s^2, jerk <= {:.4} rad/s^3)\n",
            self.assembly, self.payload_max_kg, self.trajectory, m.velocity, m.acceleration, m.jerk
        );
        if let Some(b) = self
            .joints
            .first()
            .filter(|b| b.tube != mrr_control::Tube::NONE || b.friction_spread > 0.0)
        {
            let (t, r) = (&b.tube, b.region());
            let _ = writeln!(
                s,
                "and the closed loop's error tube {:.3} deg, {:.4} rad/s, {:.4} rad/s^2 (region: speed <= {:.4} rad/s, acceleration <= {:.4} rad/s^2), friction +-{:.0} %",
                t.position.to_degrees(),
                t.velocity,
                t.acceleration,
                r.velocity,
                r.acceleration,
                100.0 * b.friction_spread
            );
        }
        let _ = writeln!(
            s,
            "{:<6} {:>18} {:>10} {:>10} {:>9} {:>9} {:>9} {:>8} {:>10} {:>10} {:>10}",
            "joint",
            "inertia kg m^2",
            "gravity",
            "coupling",
            "tight",
            "K10",
            "K22",
            "K2",
            "K30",
            "K'30",
            "K'31"
        );
        for b in &self.joints {
            let k = &b.constants;
            let _ = writeln!(
                s,
                "{:<6} {:>8.4}..{:<8.4} {:>10.3} {:>10.3} {:>9} {:>9.3} {:>9.3} {:>8.4} {:>10.3} {:>10.5} {:>10.5}",
                b.joint,
                b.inertia[0],
                b.inertia[1],
                b.gravity,
                b.coupling,
                b.tightness
                    .coupling
                    .map_or("-".to_string(), |t| format!("{t:.2}")),
                k.k10,
                k.k22,
                k.link_kd,
                k.k30,
                k.k30_prime,
                k.k31_prime
            );
        }
        s.push_str("(proven over the joint ranges, the motion box widened by the tube, the friction's spread and the payload range; torques in N m; tight: the largest coupling found / its bound; --format yaml or json for every field)\n");
        s
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    // Negative and non-finite payloads the library refuses with the other
    // settings, all at once; the cap is the screening's.
    let max = mrr_screening::MAX_PAYLOAD_KG;
    if a.payload.is_finite() && a.payload > max {
        return Err(anyhow::anyhow!(
            "--payload {} kg: a payload is a mass from 0 to {max} kg, as `screen` takes it",
            a.payload
        )
        .into());
    }
    let (asm, model) = a.assembly.model(cat)?;
    let mut request = mrr_nodes::BoundsRequest {
        payload_kg: a.payload,
        trajectory: a.trajectory,
        link_gain: a.link_gain,
        tolerance: a.tolerance,
        work: a.work,
        rate_hz: a.rate,
        law: a.law.kind(),
        thesis_5_7: a.params == ParamsArg::Thesis57,
        delta_f: a.delta_f,
        tube: None,
        friction_spread: a.friction_spread,
    };
    request.tube = a
        .tube
        .map(|t| t.0.unwrap_or_else(|| request.default_tube()));
    emit(
        g.format,
        &mrr_nodes::bounds_file(&asm.id, &model, cat, &request)?,
    )
}
