//! The verdict: rejections, warnings and kinematic equivalence classes.

use crate::{AssemblyResult, PointResult, Stage, TorqueResult, Verdict};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The key of a result's kinematics: DH rows, base and tool, rounded to 1e-6.
/// The DH class key of a result as fixed-width text: each entry of its DH
/// table, base and tool transforms in micrometres or microradians (as
/// [`classify`] compares them), as 16 hex digits of its 64-bit two's
/// complement. Equal keys, one class; every result of a layout has the
/// same width, 16 x (4 n + 24) digits for n joints (the base and tool
/// transforms are 3 x 4 each).
pub fn class_key(r: &AssemblyResult) -> String {
    use std::fmt::Write;
    let key = dh_key(r);
    let mut s = String::with_capacity(16 * key.len());
    for k in key {
        let _ = write!(s, "{:016x}", k as u64);
    }
    s
}

/// The verdict of a result on its own, before duplicates (which need
/// every other result): what a shard row carries.
pub fn shard_verdict(r: &AssemblyResult) -> Verdict {
    if judge(r).reject {
        Verdict::Reject
    } else {
        Verdict::Accept
    }
}

fn dh_key(r: &AssemblyResult) -> Vec<i64> {
    let q = |x: f64| (x * 1e6).round() as i64;
    r.dh.iter()
        .flatten()
        .chain(&r.dh_base)
        .chain(&r.dh_tool)
        .map(|x| q(*x))
        .collect()
}

/// An equivalence class: assemblies with the same DH table, base and tool.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Class {
    /// The id of its first member (lowest index).
    pub name: String,
    /// Members, by index order.
    pub members: Vec<String>,
}

/// The verdict on a result of its own: everything but the equivalence
/// class.
pub(crate) struct Judgement {
    /// Rejected.
    pub reject: bool,
    /// Why (the rejections, then what a user should know of the contacts).
    pub reasons: Vec<String>,
    /// What the verdict does not turn on.
    pub warnings: Vec<String>,
}

/// Whether `r` is rejected, why, and its warnings: everything of the
/// verdict but the equivalence class.
pub(crate) fn judge(r: &AssemblyResult) -> Judgement {
    let mut reasons = rejections(r);
    let reject = !reasons.is_empty();
    let warnings = torque_warnings(r);
    contact_notes(r, &mut reasons);
    if reject
        && let Some(n) = r.twists_tried
        && r.twists_that_work.is_empty()
    {
        reasons.push(format!(
            "no other key twist at one mate passes either ({n} tried)"
        ));
    }
    Judgement {
        reject,
        reasons,
        warnings,
    }
}

/// Why `r` is rejected (empty: it is not).
fn rejections(r: &AssemblyResult) -> Vec<String> {
    let mut reasons = Vec::new();
    let k = r.task_rows.rows().min(r.dh.len());
    if r.structurally_singular {
        let stage = if r.stage == Stage::Coarse {
            format!("; coarse stage, {} random samples", r.samples_used)
        } else {
            String::new()
        };
        reasons.push(format!(
            "structurally singular: task rank {} < {k} ({} independent tool motions{stage})",
            r.task_rank, r.generic_rank
        ));
    }
    if let Some(f) = &r.home_floor {
        reasons.push(format!(
            "hits the floor at the home pose: {} reaches {:.0} mm below it",
            f.part,
            1e3 * f.depth_m
        ));
    }
    if let Some(o) = &r.home_obstacle {
        reasons.push(format!(
            "meets obstacle {} at the home pose: {}",
            o.obstacle, o.part
        ));
    }
    if let Some([a, b]) = &r.home_parts {
        reasons.push(format!("self-collision at the home pose: {a} meets {b}"));
    }
    let points = r.task.as_ref().map_or(&[][..], |t| &t.points[..]);
    let names = |keep: &dyn Fn(&PointResult) -> bool| -> Vec<&str> {
        points
            .iter()
            .filter(|p| keep(p))
            .map(|p| p.name.as_str())
            .collect()
    };
    let missed = names(&|p| !p.reachable);
    if !missed.is_empty() {
        reasons.push(format!("task points unreachable: {}", missed.join(", ")));
    }
    let over = names(&|p| p.within_rated == Some(false));
    if !over.is_empty() {
        reasons.push(format!(
            "torque: no solution found for {} holds the {} kg payload within every joint's rated torque",
            over.join(", "),
            r.torque.as_ref().map_or(0.0, |t| t.payload_kg)
        ));
    }
    reasons
}

/// A warning per joint whose static torque goes over its rating somewhere.
fn torque_warnings(r: &AssemblyResult) -> Vec<String> {
    let mut warnings = Vec::new();
    let no_torque = TorqueResult::default();
    let torque = r.torque.as_ref().unwrap_or(&no_torque);
    for j in &torque.joints {
        if j.max_found_nm > j.rated_nm {
            let limit = if j.max_found_nm > j.peak_nm {
                format!("its peak {} N m", j.peak_nm)
            } else {
                format!("its rated {} N m", j.rated_nm)
            };
            let q: Vec<String> = j.q.iter().map(|x| format!("{x:.4}")).collect();
            warnings.push(format!(
                "torque: {} needs up to {:.1} N m to hold the {} kg payload, over {limit}, at q = ({}); some joint is over its rating in {:.1} % of the sampled joint space",
                j.joint,
                j.max_found_nm,
                torque.payload_kg,
                q.join(", "),
                100.0 * torque.over_rated_fraction
            ));
        }
    }
    warnings
}

/// A reason, not a rejection, for each kind of contact in over half the
/// joint space.
fn contact_notes(r: &AssemblyResult, reasons: &mut Vec<String>) {
    if let Some(f) = r.floor_contact_fraction.filter(|&f| f > 0.5) {
        reasons.push(format!(
            "hits the floor in {:.0} % of joint space",
            100.0 * f
        ));
    }
    if let Some(f) = r.obstacle_contact_fraction.filter(|&f| f > 0.5) {
        reasons.push(format!(
            "meets an obstacle in {:.0} % of joint space",
            100.0 * f
        ));
    }
    if let Some(f) = r.self_collision_fraction.filter(|&f| f > 0.5) {
        reasons.push(format!(
            "self-collides in {:.0} % of joint space",
            100.0 * f
        ));
    }
}

/// Complete results: equivalence classes, verdicts and reasons. Results
/// must be in index order; the outcome depends on nothing else, so merged
/// shards classify exactly as one run.
pub fn classify(results: &mut [AssemblyResult]) -> Vec<Class> {
    let mut c = Classifier::default();
    let mut classes: Vec<Class> = Vec::new();
    for r in results.iter_mut() {
        let k = c.assign(r);
        if k == classes.len() {
            classes.push(Class {
                name: r.id.clone(),
                members: Vec::new(),
            });
        }
        classes[k].members.push(r.id.clone());
    }
    classes
}

/// Classification one result at a time, in index order: what [`classify`]
/// does, holding only one key and name per class, so that a merge of
/// shards can stream.
#[derive(Debug, Default)]
pub(crate) struct Classifier {
    by_key: BTreeMap<Vec<i64>, usize>,
    names: Vec<String>,
}

impl Classifier {
    /// Give `r` its class, verdict, reasons and warnings; its class's
    /// number (a new class gets the next one, named after `r`).
    pub(crate) fn assign(&mut self, r: &mut AssemblyResult) -> usize {
        let key = dh_key(r);
        let next = self.names.len();
        let c = *self.by_key.entry(key).or_insert(next);
        if c == next {
            self.names.push(r.id.clone());
        }
        r.equivalence_class = self.names[c].clone();
        let Judgement {
            reject,
            mut reasons,
            warnings,
        } = judge(r);
        r.warnings = warnings;
        let duplicate = r.equivalence_class != r.id;
        if duplicate {
            reasons.push(format!("same kinematics as {}", r.equivalence_class));
        }
        r.verdict = if reject {
            Verdict::Reject
        } else if duplicate {
            Verdict::Duplicate
        } else {
            Verdict::Accept
        };
        r.reasons = reasons;
        c
    }

    /// The classes' names, by number.
    pub(crate) fn names(&self) -> &[String] {
        &self.names
    }
}
