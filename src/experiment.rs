//! `mrr experiment thesis`: chapter 5 in simulation, as tables, JSON and an
//! HTML report.

use crate::Failure;
use crate::args::Global;
use crate::output::{Table, emit};
use anyhow::{Context, anyhow};
use mrr_catalog::Catalog;
use mrr_report::{Chart, Series};
use mrr_rig::experiment::{Kind, ThesisOptions, ThesisResult, TracePoint};
use std::fmt::Write as _;
use std::path::Path;

pub fn thesis(
    g: &Global,
    cat: &Catalog,
    (rate, sweep, delta_f): (f64, &[f64], mrr_control::DeltaF),
    trials: u32,
    seed: u64,
    report: Option<&Path>,
) -> Result<(), Failure> {
    for (flag, f) in std::iter::once(("--rate", rate)).chain(sweep.iter().map(|&f| ("--sweep", f)))
    {
        let per = mrr_rig::experiment::PLANT_HZ / f;
        if !(f.is_finite() && per >= 1.0 && (per - per.round()).abs() < 1e-9) {
            return Err(anyhow!(
                "{flag} {f}: a control rate must divide the plant's {} Hz",
                mrr_rig::experiment::PLANT_HZ
            )
            .into());
        }
    }
    let opts = ThesisOptions {
        rate_hz: rate,
        trials: trials as usize,
        seed,
        sweep_hz: sweep.to_vec(),
        delta_f,
    };
    let r = mrr_rig::experiment::thesis(cat, &opts).map_err(|e| Failure::Internal(e.into()))?;
    if let Some(dir) = report {
        write_report(dir, &r)?;
    }
    emit(g.format, &r)
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "diverged".into(), |v| format!("{v:.digits$}"))
}

fn scenario_title(c: u8, load: f64) -> String {
    if load > 0.0 {
        format!("configuration {c} with {load} kg")
    } else {
        format!("configuration {c} without load")
    }
}

impl Table for ThesisResult {
    fn table(&self) -> String {
        let mut s = String::new();
        for (i, sc) in self.scenarios.iter().enumerate() {
            let _ = writeln!(
                s,
                "table 5.{}: {} at {} Hz (MSE deg^2; thesis in brackets)",
                i + 3,
                scenario_title(sc.configuration, sc.load_kg),
                sc.rate_hz
            );
            let _ = writeln!(
                s,
                "  {:<8} {:>20} {:>20} {:>22}",
                "joint", "PID", "robust", "improvement %"
            );
            for j in &sc.joints {
                let _ = writeln!(
                    s,
                    "  {:<8} {:>10} [{:>7.4}] {:>10} [{:>7.4}] {:>11} [{:>7.2}]",
                    j.joint,
                    opt(j.pid_mse_deg2, 4),
                    j.thesis_pid_mse,
                    opt(j.robust_mse_deg2, 4),
                    j.thesis_robust_mse,
                    opt(j.improvement_pct, 2),
                    j.thesis_improvement_pct
                );
            }
        }
        let _ = writeln!(
            s,
            "rate sweep, configuration 1 without load (MSE deg^2, joints 1-3)"
        );
        for p in self
            .sweep
            .iter()
            .filter(|p| p.configuration == 1 && p.load_kg == 0.0)
        {
            let f = |m: &Option<Vec<f64>>| {
                m.as_ref().map_or_else(
                    || "diverged".to_string(),
                    |v| {
                        v.iter()
                            .map(|x| format!("{x:.4}"))
                            .collect::<Vec<_>>()
                            .join(" ")
                    },
                )
            };
            let _ = writeln!(
                s,
                "  {:>6} Hz  PID {:<24}  robust {}",
                p.rate_hz,
                f(&p.pid_mse_deg2),
                f(&p.robust_mse_deg2)
            );
        }
        for sj in &self.single_joint {
            let r = &sj.result;
            if !r.stable {
                let _ = writeln!(s, "section 5.1, {} kg: diverged", sj.load_kg);
                continue;
            }
            let _ = writeln!(
                s,
                "section 5.1, {} kg: MSE {:.4} deg^2, max |error| {:.3} deg, max |torque| {:.3} of {:.3} N m",
                sj.load_kg, r.mse_deg2[0], r.max_error_deg[0], r.max_torque[0], r.torque_limit[0]
            );
        }
        s
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn trace_chart(r: &ThesisResult, title: &str, y: &str, f: impl Fn(&TracePoint) -> f64) -> Chart {
    Chart {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: y.into(),
        series: r
            .single_joint
            .iter()
            .map(|sj| {
                Series::line(
                    &format!("{} kg", sj.load_kg),
                    sj.result.trace.iter().map(|p| (p.t, f(p))).collect(),
                )
            })
            .collect(),
    }
}

fn write_report(dir: &Path, r: &ThesisResult) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create `{}`", dir.display()))?;
    let svg = |c: &Chart| mrr_report::svg(c, 720, 360).map_err(|e| Failure::Internal(e.into()));
    let mut h = String::from(
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>mrr: thesis chapter 5 in simulation</title>\
         <style>body{font-family:sans-serif;max-width:900px;margin:auto}table{border-collapse:collapse}\
         td,th{border:1px solid #999;padding:2px 8px;text-align:right}</style></head><body>\
         <h1>Thesis chapter 5 in simulation</h1>",
    );
    let _ = write!(
        h,
        "<p>Control at {} Hz; one PID and one robust parameter set, each tuned once on configuration 1 \
         without load ({} and {} runs), used unchanged in every scenario. MSE by eq. 5.4 in deg<sup>2</sup>, \
         improvement by eq. 5.5, each the mean over the seeded trials; the thesis's figures beside ours.</p>",
        r.rate_hz, r.pid_tuning.runs, r.robust_tuning.runs
    );
    for (i, sc) in r.scenarios.iter().enumerate() {
        let _ = write!(
            h,
            "<h2>Table 5.{}: {}</h2><table><tr><th>joint</th><th>PID</th><th>robust</th><th>improvement %</th>\
             <th>thesis PID</th><th>thesis robust</th><th>thesis %</th><th>max |torque| PID / robust / limit (N m)</th></tr>",
            i + 3,
            esc(&scenario_title(sc.configuration, sc.load_kg))
        );
        for j in &sc.joints {
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.2}</td><td>{:.3} / {:.3} / {:.3}</td></tr>",
                j.joint,
                opt(j.pid_mse_deg2, 4),
                opt(j.robust_mse_deg2, 4),
                opt(j.improvement_pct, 2),
                j.thesis_pid_mse,
                j.thesis_robust_mse,
                j.thesis_improvement_pct,
                j.pid_max_torque,
                j.robust_max_torque,
                j.torque_limit
            );
        }
        h.push_str("</table>");
    }
    h.push_str(
        "<h2>Rate sweep</h2><p>The same parameters at every rate; a diverged run has no point.</p>",
    );
    for sc in &r.scenarios {
        let mut series = Vec::new();
        for (kind, name) in [(Kind::Pid, "PID"), (Kind::Robust, "robust")] {
            for j in 0..3 {
                let pts = r
                    .sweep
                    .iter()
                    .filter(|p| p.configuration == sc.configuration && p.load_kg == sc.load_kg)
                    .filter_map(|p| {
                        let m = if kind == Kind::Pid {
                            &p.pid_mse_deg2
                        } else {
                            &p.robust_mse_deg2
                        };
                        m.as_ref().map(|v| (p.rate_hz.log10(), v[j].log10()))
                    })
                    .collect();
                series.push(Series::line(&format!("{name} joint {}", j + 1), pts));
            }
        }
        let c = Chart {
            title: format!(
                "MSE against control rate, {}",
                scenario_title(sc.configuration, sc.load_kg)
            ),
            x_label: "log10 rate (Hz)".into(),
            y_label: "log10 MSE (deg^2)".into(),
            series,
        };
        match svg(&c) {
            Ok(s) => h.push_str(&s),
            Err(_) => h.push_str("<p>every run of this scenario diverged</p>"),
        }
    }
    h.push_str(
        "<h2>Appendix A: trials</h2><table><tr><th>scenario</th><th>controller</th><th>trial</th><th>seed</th>\
         <th>joint</th><th>mean (deg)</th><th>variance (deg<sup>2</sup>)</th><th>std (deg)</th><th>MSE (deg<sup>2</sup>)</th></tr>",
    );
    for t in &r.trials {
        for j in &t.joints {
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td></tr>",
                esc(&scenario_title(t.configuration, t.load_kg)),
                t.controller,
                t.trial,
                t.seed,
                j.joint,
                j.mean_deg,
                j.variance_deg2,
                j.std_deg,
                j.mse_deg2
            );
        }
    }
    h.push_str(
        "</table><h2>Section 5.1: one smallest joint, 1/20 Hz, 90 deg, observer velocities</h2>",
    );
    for c in [
        trace_chart(r, "Figure 5.2: position error", "error (deg)", |p| {
            p.position_error[0].to_degrees()
        }),
        trace_chart(r, "Figure 5.3: velocity error", "error (deg/s)", |p| {
            p.velocity_error[0].to_degrees()
        }),
        trace_chart(
            r,
            "Figure 5.4: controller output",
            "motor torque (N m)",
            |p| p.torque[0],
        ),
        trace_chart(
            r,
            "Figure 5.5: flexspline displacement",
            "deflection (rad)",
            |p| p.deflection[0],
        ),
    ] {
        h.push_str(&svg(&c)?);
    }
    h.push_str("</body></html>\n");
    let path = dir.join("index.html");
    std::fs::write(&path, h).with_context(|| format!("cannot write `{}`", path.display()))?;
    Ok(())
}
