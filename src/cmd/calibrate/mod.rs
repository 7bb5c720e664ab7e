//! `mrr calibrate stiffness|friction|synth`: fits from measurements, and
//! synthetic measurements to fit.

use crate::args::Global;
use crate::failure::Failure;
use crate::input::read_text;
use crate::output::{Table, emit, to_file_or_stdout, write_svg};
use anyhow::anyhow;
use clap::{Subcommand, ValueEnum};
use mrr_catalog::Catalog;
use mrr_dynamics::FlexJoint;
use mrr_dynamics::calib::{self, Estimate};
use mrr_report::{Chart, Series};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod chart;

use chart::{curve, data, span, stiffness_chart};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

#[derive(Debug, Subcommand)]
pub enum Action {
    /// Fit K1 and K3 of tau = K1 theta + K3 theta^3 (columns torque_nm,torsion_rad).
    Stiffness {
        /// The CSV file.
        file: PathBuf,
        /// SVG of the data and the fit (default: the CSV's path with .svg).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// Write a coefficient the data cannot identify (interval
        /// containing zero, or the wrong sign) into the fragment anyway.
        #[arg(long)]
        force: bool,
    },
    /// Fit viscous and Coulomb friction in both directions (columns velocity_rad_s,torque_nm).
    Friction {
        /// The CSV file.
        file: PathBuf,
        /// SVG of the data and the fit (default: the CSV's path with .svg).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// Make synthetic calibration data from a catalog joint, with seeded noise.
    Synth(SynthArgs),
}

#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// Catalog joint module.
    #[arg(long, default_value = "small")]
    pub joint: String,
    /// Which data.
    #[arg(long, value_enum)]
    pub kind: CalibrationKind,
    /// Number of points, 4 to 10^6.
    #[arg(long, default_value_t = 61, value_parser = crate::args::count(4, 1_000_000))]
    pub points: usize,
    /// Largest torsion (rad) or velocity (rad/s), above 0.
    #[arg(long, value_parser = crate::args::real(0.0, f64::MAX, true))]
    pub max: Option<f64>,
    /// Noise standard deviation, N m, 0 or more.
    #[arg(long, value_parser = crate::args::real(0.0, f64::MAX, false))]
    pub noise: Option<f64>,
    /// Seed.
    #[arg(long, default_value_t = 0, value_parser = crate::args::seed)]
    pub seed: u64,
    /// Output CSV; standard output without it.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CalibrationKind {
    /// torque_nm,torsion_rad
    Stiffness,
    /// velocity_rad_s,torque_nm
    Friction,
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    match &a.action {
        Action::Stiffness { file, svg, force } => stiffness(g, file, svg.as_deref(), *force),
        Action::Friction { file, svg } => friction(g, file, svg.as_deref()),
        Action::Synth(s) => {
            crate::output::only_native(g.format, "calibrate synth", "CSV")?;
            synth(cat, s)
        }
    }
}

fn ci(e: &Estimate) -> [f64; 2] {
    [e.ci.0, e.ci.1]
}

#[derive(Debug, Serialize)]
pub struct StiffnessDoc {
    pub k1: f64,
    pub k3: f64,
    pub k1_ci: [f64; 2],
    pub k3_ci: [f64; 2],
    /// Why the data cannot identify K1 or K3, per coefficient (absent:
    /// identified).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k1_not_identified: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k3_not_identified: Option<String>,
    pub rms_residual: f64,
    pub points: usize,
    #[serde(skip)]
    pub source: String,
    #[serde(skip)]
    pub force: bool,
}

impl Table for StiffnessDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "# fitted by `mrr calibrate stiffness {}`: {} points, rms residual {:.4} N m, 95 % intervals\n",
            self.source, self.points, self.rms_residual,
        );
        // A coefficient the data cannot identify stays out of the
        // fragment (a comment says why) unless --force.
        for (key, v, ci, why) in [
            (
                "stiffness_k1_nm_per_rad",
                self.k1,
                self.k1_ci,
                &self.k1_not_identified,
            ),
            (
                "stiffness_k3_nm_per_rad3",
                self.k3,
                self.k3_ci,
                &self.k3_not_identified,
            ),
        ] {
            let line = format!("{key}: {v:.3}    # [{:.3}, {:.3}]", ci[0], ci[1]);
            match why {
                None => s.push_str(&line),
                Some(w) if self.force => {
                    s.push_str(&format!("{line}  (not identifiable: {w}; written by --force)"))
                }
                Some(w) => s.push_str(&format!(
                    "# {key}: not identifiable from this data: {w}; measure larger torsions, or --force to write {v:.4e}"
                )),
            }
            s.push('\n');
        }
        s
    }
}

#[derive(Debug, Serialize)]
pub struct DirectionDoc {
    pub viscous: f64,
    pub coulomb: f64,
    pub viscous_ci: [f64; 2],
    pub coulomb_ci: [f64; 2],
    pub rms_residual: f64,
    pub points: usize,
}

#[derive(Debug, Serialize)]
pub struct FrictionDoc {
    pub viscous: f64,
    pub coulomb: f64,
    pub viscous_ci: [f64; 2],
    pub coulomb_ci: [f64; 2],
    pub rms_residual: f64,
    pub points: usize,
    pub asymmetric: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub positive: Option<DirectionDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub negative: Option<DirectionDoc>,
    #[serde(skip)]
    pub source: String,
}

impl Table for FrictionDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "# fitted by `mrr calibrate friction {}`: {} points, rms residual {:.5} N m, 95 % intervals\nviscous_friction_nms: {:.6}   # [{:.6}, {:.6}]\ncoulomb_friction_nm: {:.6}    # [{:.6}, {:.6}]\n",
            self.source,
            self.points,
            self.rms_residual,
            self.viscous,
            self.viscous_ci[0],
            self.viscous_ci[1],
            self.coulomb,
            self.coulomb_ci[0],
            self.coulomb_ci[1]
        );
        for (name, d) in [("positive", &self.positive), ("negative", &self.negative)] {
            if let Some(d) = d {
                let _ = writeln!(
                    s,
                    "# {name} direction: viscous {:.6} [{:.6}, {:.6}], coulomb {:.6} [{:.6}, {:.6}]",
                    d.viscous,
                    d.viscous_ci[0],
                    d.viscous_ci[1],
                    d.coulomb,
                    d.coulomb_ci[0],
                    d.coulomb_ci[1]
                );
            }
        }
        if self.asymmetric {
            s.push_str("# the directions differ: their 95 % intervals do not overlap\n");
        }
        s
    }
}

fn direction(p: &calib::FrictionParams) -> DirectionDoc {
    DirectionDoc {
        viscous: p.viscous.value,
        coulomb: p.coulomb.value,
        viscous_ci: ci(&p.viscous),
        coulomb_ci: ci(&p.coulomb),
        rms_residual: p.rms_residual,
        points: p.points,
    }
}

fn read(file: &Path, columns: [&str; 2]) -> Result<(Vec<f64>, Vec<f64>), Failure> {
    let text = read_text(file)?;
    Ok(calib::read_columns(
        &text,
        &file.display().to_string(),
        columns,
    )?)
}

fn svg_path(file: &Path, svg: Option<&Path>) -> PathBuf {
    svg.map_or_else(|| file.with_extension("svg"), Path::to_path_buf)
}

fn stiffness(g: &Global, file: &Path, svg: Option<&Path>, force: bool) -> Result<(), Failure> {
    let (torque, torsion) = read(file, ["torque_nm", "torsion_rad"])?;
    let fit = calib::fit_stiffness(&torsion, &torque)?;
    let (k1, k3) = (fit.k1.value, fit.k3.value);
    let (k1_why, k3_why) = (fit.k1.not_identified(), fit.k3.not_identified());
    write_svg(
        &svg_path(file, svg),
        &stiffness_chart(
            &torsion,
            &torque,
            [(k1, k1_why.is_some()), (k3, k3_why.is_some())],
            force,
        ),
    )?;
    emit(
        g.format,
        &StiffnessDoc {
            k1,
            k3,
            k1_ci: ci(&fit.k1),
            k3_ci: ci(&fit.k3),
            k1_not_identified: k1_why,
            k3_not_identified: k3_why,
            rms_residual: fit.rms_residual,
            points: fit.points,
            source: file.display().to_string(),
            force,
        },
    )
}

fn friction(g: &Global, file: &Path, svg: Option<&Path>) -> Result<(), Failure> {
    let (velocity, torque) = read(file, ["velocity_rad_s", "torque_nm"])?;
    let fit = calib::fit_friction(&velocity, &torque)?;
    let (lo, hi) = span(&velocity);
    let (pv, pc) = (fit.positive.viscous.value, fit.positive.coulomb.value);
    let (nv, nc) = (fit.negative.viscous.value, fit.negative.coulomb.value);
    let chart = Chart {
        title: format!(
            "friction: viscous {:.4} N m s/rad, Coulomb {:.4} N m",
            fit.both.viscous.value, fit.both.coulomb.value
        ),
        x_label: "velocity (rad/s)".into(),
        y_label: "torque (N m)".into(),
        series: vec![
            data(&velocity, &torque),
            Series::line("fit, positive", curve(|v| pv * v + pc, 0.0, hi.max(0.0))),
            Series::line("fit, negative", curve(|v| nv * v - nc, lo.min(0.0), 0.0)),
        ],
        ..Chart::default()
    };
    write_svg(&svg_path(file, svg), &chart)?;
    let asymmetric = fit.asymmetric();
    emit(
        g.format,
        &FrictionDoc {
            viscous: fit.both.viscous.value,
            coulomb: fit.both.coulomb.value,
            viscous_ci: ci(&fit.both.viscous),
            coulomb_ci: ci(&fit.both.coulomb),
            rms_residual: fit.both.rms_residual,
            points: fit.both.points,
            asymmetric,
            positive: asymmetric.then(|| direction(&fit.positive)),
            negative: asymmetric.then(|| direction(&fit.negative)),
            source: file.display().to_string(),
        },
    )
}

fn synth(cat: &Catalog, s: &SynthArgs) -> Result<(), Failure> {
    let joint = &s.joint;
    let m = cat
        .module(joint)
        .ok_or_else(|| anyhow!("--joint: no module `{joint}` in the catalog"))?;
    let j = FlexJoint::from_module(m)
        .ok_or_else(|| anyhow!("--joint: `{joint}` is not a joint module"))?;
    if s.points < 4 {
        return Err(anyhow!("--points: at least 4").into());
    }
    let (header, a, b) = match s.kind {
        CalibrationKind::Stiffness => {
            // Default range: to the drive's rated torque, and 1 % of it as noise.
            let rated = m.joint.as_ref().map_or(100.0, |s| s.drive.rated_torque);
            let max = s.max.unwrap_or(rated / j.k1);
            let noise = s.noise.unwrap_or(0.01 * rated);
            let (th, tau) = calib::synth_stiffness(&j, s.points, max, noise, s.seed);
            ("torque_nm,torsion_rad", tau, th)
        }
        CalibrationKind::Friction => {
            let (max, noise) = (s.max.unwrap_or(2.0), s.noise.unwrap_or(0.002));
            let (v, tau) = calib::synth_friction(&j, s.points, max, noise, s.seed);
            ("velocity_rad_s,torque_nm", v, tau)
        }
    };
    let mut text = format!(
        "# synthetic {:?} data of `{joint}`, seed {}\n{header}\n",
        s.kind, s.seed
    )
    .to_lowercase();
    for (x, y) in a.iter().zip(&b) {
        let _ = writeln!(text, "{x:.12e},{y:.12e}");
    }
    to_file_or_stdout(s.output.as_deref(), &text)
}
