//! The experiment report: tables 5.3-5.6 beside the thesis's figures, the
//! rate sweep, appendix A's trials and figures 5.2-5.5, as one HTML page.

use crate::{Chart, Error, Rounded, Series, esc};
use mrr_experiment::{Kind, ThesisResult, TracePoint, scenario_title};
use std::fmt::Write as _;

/// A table cell: the value to `digits` places (a value that rounds to
/// zero without a sign), or `diverged`.
pub fn cell(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "diverged".into(), |v| format!("{:.digits$}", Rounded(v)))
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
        ..Chart::default()
    }
}

/// The page, self-contained (inline SVG, no scripts).
pub fn page(r: &ThesisResult) -> Result<String, Error> {
    let svg = |c: &Chart| crate::svg(c, 720, 360);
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
            esc(&sc.title())
        );
        for j in &sc.joints {
            let _ = write!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.2}</td><td>{:.3} / {:.3} / {:.3}</td></tr>",
                j.joint,
                cell(j.pid_mse_deg2, 4),
                cell(j.robust_mse_deg2, 4),
                cell(j.improvement_pct, 2),
                Rounded(j.thesis_pid_mse),
                Rounded(j.thesis_robust_mse),
                Rounded(j.thesis_improvement_pct),
                Rounded(j.pid_max_torque),
                Rounded(j.robust_max_torque),
                Rounded(j.torque_limit)
            );
        }
        h.push_str("</table>");
    }
    sweep(&mut h, r, &svg);
    appendix(&mut h, r);
    figures(&mut h, r, &svg)?;
    h.push_str("</body></html>\n");
    Ok(h)
}

/// The rate sweep: MSE against rate per scenario, log-log.
fn sweep(h: &mut String, r: &ThesisResult, svg: &impl Fn(&Chart) -> Result<String, Error>) {
    h.push_str(
        "<h2>Rate sweep</h2><p>The same parameters at every rate; a diverged run has no point.</p>",
    );
    for sc in &r.scenarios {
        let mut series = Vec::new();
        for kind in [Kind::Pid, Kind::Robust] {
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
                        m.as_ref().map(|v| (p.rate_hz, v[j]))
                    })
                    .collect();
                // Points marked: a rate whose neighbours diverged still shows.
                series.push(Series::line_points(
                    &format!("{} joint {}", kind.label(), j + 1),
                    pts,
                ));
            }
        }
        let c = Chart {
            title: format!("MSE against control rate, {}", sc.title()),
            x_label: "control rate (Hz)".into(),
            y_label: "MSE (deg^2)".into(),
            series,
            axes: crate::Axes {
                log_x: true,
                log_y: true,
                ..crate::Axes::default()
            },
        };
        match svg(&c) {
            Ok(s) => h.push_str(&s),
            Err(_) => h.push_str("<p>every run of this scenario diverged</p>"),
        }
    }
}

/// Appendix A: every trial's statistics.
fn appendix(h: &mut String, r: &ThesisResult) {
    h.push_str(
        "<h2>Appendix A: trials</h2><table><tr><th>scenario</th><th>controller</th><th>trial</th><th>seed</th>\
         <th>joint</th><th>mean (deg)</th><th>variance (deg<sup>2</sup>)</th><th>std (deg)</th><th>MSE (deg<sup>2</sup>)</th></tr>",
    );
    for t in &r.trials {
        for j in &t.joints {
            let _ = write!(
                *h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td></tr>",
                esc(&scenario_title(t.configuration, t.load_kg)),
                esc(t.controller.label()),
                t.trial,
                t.seed,
                j.joint,
                Rounded(j.mean_deg),
                Rounded(j.variance_deg2),
                Rounded(j.std_deg),
                Rounded(j.mse_deg2)
            );
        }
    }
}

/// Section 5.1: figures 5.2-5.5.
fn figures(
    h: &mut String,
    r: &ThesisResult,
    svg: &impl Fn(&Chart) -> Result<String, Error>,
) -> Result<(), Error> {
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
    Ok(())
}
