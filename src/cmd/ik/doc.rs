//! The reports of `mrr ik` and their tables.

use crate::output::Table;
use mrr_kinematics::Decomposition;
use mrr_report::Rounded;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, Serialize)]
pub struct Solution {
    pub q: Vec<f64>,
    pub position_error_m: f64,
    pub orientation_error_rad: f64,
    /// One of a continuum: an angle that does not matter here was set.
    pub singular: bool,
}

/// Where no solution was found: the least-squares answer of the
/// decomposition (for a target just out of reach).
#[derive(Debug, Serialize)]
pub struct Nearest {
    pub q: Vec<f64>,
    pub position_error_m: f64,
    pub orientation_error_rad: f64,
    pub least_squares: bool,
}

/// How the assembly's IK is solved (`--explain`).
#[derive(Debug, Serialize)]
pub struct ExplainDoc {
    pub assembly: String,
    /// `spherical-wrist`, `two-intersecting`, `position-3r` or `general`.
    pub family: &'static str,
    /// Solved from the tool towards the base.
    pub mirrored: bool,
    pub subproblems: Vec<String>,
    /// Neighbouring axes at q = 0: `[i, j, "meet" | "parallel" | "same" | "skew"]`.
    pub axes: Vec<(usize, usize, &'static str)>,
    /// The most solutions a target can have (0: no bound known).
    pub max_solutions: usize,
}

impl ExplainDoc {
    pub(super) fn new(id: &str, d: &Decomposition) -> ExplainDoc {
        ExplainDoc {
            assembly: id.to_owned(),
            family: d.family.as_str(),
            mirrored: d.mirrored,
            subproblems: d.steps.clone(),
            axes: d.axes.clone(),
            max_solutions: d.max_solutions,
        }
    }
}

impl Table for ExplainDoc {
    fn table(&self) -> String {
        let mut s = format!(
            "{}: family {}{} (at most {} solutions)\naxes:",
            self.assembly,
            self.family,
            if self.mirrored {
                ", solved from the tool"
            } else {
                ""
            },
            if self.max_solutions > 0 {
                self.max_solutions.to_string()
            } else {
                "?".into()
            }
        );
        for (i, j, how) in &self.axes {
            let _ = write!(s, " {i}-{j} {how};");
        }
        s.push('\n');
        for (k, step) in self.subproblems.iter().enumerate() {
            let _ = writeln!(s, "{:>3}. {step}", k + 1);
        }
        s
    }
}

#[derive(Debug, Serialize)]
pub struct IkDoc {
    pub assembly: String,
    /// `pose` or `position`.
    pub kind: &'static str,
    /// The target: the 4x4 pose, or the position.
    pub target: serde_json::Value,
    pub starts: usize,
    pub seed: u64,
    pub tolerance: f64,
    /// Solutions left out because they collide.
    pub colliding: usize,
    /// `closed-form`, `search-1d`, `numeric` or `numeric-fallback`.
    pub method: &'static str,
    /// The decomposition's family (see `--explain`).
    pub family: &'static str,
    pub solutions: Vec<Solution>,
    /// With no solution: the decomposition's nearest answer, if any.
    pub nearest: Option<Nearest>,
    /// With `--poses`: the pose's line in the file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// With `--explain`: how the assembly's IK is solved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decomposition: Option<ExplainDoc>,
}

impl Table for IkDoc {
    fn table(&self) -> String {
        let mut s = self
            .decomposition
            .as_ref()
            .map(Table::table)
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{}{}: {} solution(s) of the {} target ({}, family {}{}){}",
            self.assembly,
            self.line.map(|l| format!(" line {l}")).unwrap_or_default(),
            self.solutions.len(),
            self.kind,
            self.method,
            self.family,
            if self.method.starts_with("numeric") {
                format!(", {} starts, seed {}", self.starts, self.seed)
            } else {
                String::new()
            },
            if self.colliding > 0 {
                format!(", {} colliding left out", self.colliding)
            } else {
                String::new()
            }
        );
        for (k, sol) in self.solutions.iter().enumerate() {
            let deg: Vec<String> = sol
                .q
                .iter()
                .map(|v| format!("{:8.3}", Rounded(v.to_degrees())))
                .collect();
            let _ = writeln!(
                s,
                "{:>3}  q = [{}] deg   errors {:.1e} m, {:.1e} rad{}",
                k + 1,
                deg.join(" "),
                sol.position_error_m,
                sol.orientation_error_rad,
                if sol.singular { "  (singular)" } else { "" }
            );
        }
        if let Some(n) = &self.nearest {
            let deg: Vec<String> =
                n.q.iter()
                    .map(|v| format!("{:8.3}", Rounded(v.to_degrees())))
                    .collect();
            let _ = writeln!(
                s,
                "nearest (least squares): q = [{}] deg   errors {:.1e} m, {:.1e} rad",
                deg.join(" "),
                n.position_error_m,
                n.orientation_error_rad
            );
        }
        s
    }
}
