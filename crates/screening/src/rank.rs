//! Ranking the accepted assemblies for a task by a weighted cost.
//!
//! Each accepted assembly gets five terms, each a cost in which lower is
//! better:
//!
//! | term | value | cost |
//! |---|---|---|
//! | `mass` | total mass of its modules, kg | value / the heaviest ranked |
//! | `modules` | module instances | value / the most ranked |
//! | `torque` | worst torque margin, `1 - abs(tau) / rated` over the joints, at the task solutions (over the sampled workspace without task points) | `1 - margin`, at least 0 (above 1 when a joint is over its rating) |
//! | `manipulability` | the least at the task solutions (the sample's median without task points) | `1 - value / the best ranked` |
//! | `reach` | reach margin: the sampled reach beyond the farthest task point, both from the first joint axis, m (none without task points) | `1 - value / the largest ranked`; 0 without task points |
//!
//! The total is the weighted mean `sum(w_k c_k) / sum(w_k)`; ties go to the
//! lower index. The figures are the screening's: sampled, not bounds.

use crate::{AssemblyResult, Verdict};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The weights of the five cost terms; [`Default`] weighs each 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// Total mass.
    pub mass: f64,
    /// Module count.
    pub modules: f64,
    /// Worst torque margin.
    pub torque: f64,
    /// Manipulability at the task.
    pub manipulability: f64,
    /// Reach margin.
    pub reach: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            mass: 1.0,
            modules: 1.0,
            torque: 1.0,
            manipulability: 1.0,
            reach: 1.0,
        }
    }
}

/// The term names, in order.
pub const TERMS: [&str; 5] = ["mass", "modules", "torque", "manipulability", "reach"];

/// Why a weights text was refused: every problem.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("weights `{text}`: {}", problems.join("; "))]
pub struct WeightsError {
    /// The text given.
    pub text: String,
    /// What is wrong, one entry per item.
    pub problems: Vec<String>,
}

impl FromStr for Weights {
    type Err = WeightsError;
    /// `NAME=W,...` with names from [`TERMS`]; unnamed terms keep weight 1.
    /// Weights are finite and >= 0, and not all 0.
    fn from_str(text: &str) -> Result<Self, WeightsError> {
        let mut w = Weights::default();
        let mut problems = Vec::new();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let Some((name, value)) = item.split_once('=') else {
                problems.push(format!("`{item}` is not NAME=WEIGHT"));
                continue;
            };
            let v = match value.trim().parse::<f64>() {
                Ok(v) if v.is_finite() && v >= 0.0 => v,
                _ => {
                    problems.push(format!("`{}` is not a finite weight >= 0", value.trim()));
                    continue;
                }
            };
            match name.trim() {
                "mass" => w.mass = v,
                "modules" => w.modules = v,
                "torque" => w.torque = v,
                "manipulability" => w.manipulability = v,
                "reach" => w.reach = v,
                other => problems.push(format!("`{other}` is not a term ({})", TERMS.join(", "))),
            }
        }
        if problems.is_empty() && w.sum() == 0.0 {
            problems.push("every weight is 0".to_owned());
        }
        if problems.is_empty() {
            Ok(w)
        } else {
            Err(WeightsError {
                text: text.to_owned(),
                problems,
            })
        }
    }
}

impl Weights {
    fn sum(&self) -> f64 {
        self.mass + self.modules + self.torque + self.manipulability + self.reach
    }

    fn get(&self, k: usize) -> f64 {
        [
            self.mass,
            self.modules,
            self.torque,
            self.manipulability,
            self.reach,
        ][k]
    }
}

impl fmt::Display for Weights {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = TERMS
            .iter()
            .enumerate()
            .map(|(k, n)| format!("{n}={}", self.get(k)))
            .collect();
        f.write_str(&parts.join(","))
    }
}

/// One term of one assembly: its value and its cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Term {
    /// The value, in the term's unit; `None` where it does not apply (a
    /// reach margin without task points).
    pub value: Option<f64>,
    /// Its cost, lower is better.
    pub cost: f64,
}

/// One ranked assembly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ranked {
    /// 1 for the best.
    pub rank: usize,
    /// Assembly id.
    pub id: String,
    /// Enumeration index.
    pub index: u64,
    /// The weighted mean of the terms' costs.
    pub cost: f64,
    /// Total mass, kg.
    pub mass: Term,
    /// Module instances.
    pub modules: Term,
    /// Worst torque margin (1 - |tau| / rated).
    pub torque: Term,
    /// Manipulability at the task.
    pub manipulability: Term,
    /// Reach margin, m.
    pub reach: Term,
    /// The terms in words, for a table.
    pub why: String,
}

/// The accepted assemblies in rank order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ranking {
    /// The weights used.
    pub weights: Weights,
    /// Best first.
    pub ranked: Vec<Ranked>,
}

/// The worst torque margin over the joints: at the task solutions when
/// there are task points, over the sampled workspace otherwise.
fn torque_margin(r: &AssemblyResult) -> Option<f64> {
    let torque = r.torque.as_ref()?;
    let rated: Vec<f64> = torque.joints.iter().map(|j| j.rated_nm).collect();
    if rated.is_empty() {
        return None;
    }
    let margin = |tau: &[f64]| {
        tau.iter()
            .zip(&rated)
            .map(|(t, rt)| 1.0 - t.abs() / rt)
            .fold(f64::INFINITY, f64::min)
    };
    let points = r.task.as_ref().map_or(&[][..], |t| &t.points[..]);
    if !points.is_empty() {
        return points
            .iter()
            .filter_map(|p| p.torque_nm.as_deref().map(margin))
            .reduce(f64::min);
    }
    let found: Vec<f64> = torque.joints.iter().map(|j| j.max_found_nm).collect();
    Some(margin(&found))
}

fn manipulability(r: &AssemblyResult) -> f64 {
    let points = r.task.as_ref().map_or(&[][..], |t| &t.points[..]);
    if points.is_empty() {
        return r.manipulability.manipulability.median;
    }
    points
        .iter()
        .filter_map(|p| p.manipulability)
        .fold(f64::INFINITY, f64::min)
}

/// The ranking's reason: each term's value and, in brackets, its cost.
fn why(v: &[Option<f64>; 5], cost: &[f64; 5]) -> String {
    let show = |k: usize, text: String| format!("{text} ({:.2})", cost[k]);
    let opt = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("-".to_owned(), f);
    [
        show(0, opt(v[0], &|x| format!("mass {x:.1} kg"))),
        show(1, opt(v[1], &|x| format!("{x:.0} modules"))),
        show(
            2,
            format!("torque margin {}", opt(v[2], &|x| format!("{x:.2}"))),
        ),
        show(
            3,
            format!("manipulability {}", opt(v[3], &|x| format!("{x:.4}"))),
        ),
        show(
            4,
            format!("reach margin {}", opt(v[4], &|x| format!("{x:.3} m"))),
        ),
    ]
    .join(", ")
}

/// Rank the accepted assemblies of classified `results` by `w`.
pub fn rank_accepted(results: &[AssemblyResult], w: &Weights) -> Ranking {
    let acc: Vec<&AssemblyResult> = results
        .iter()
        .filter(|r| r.verdict == Verdict::Accept)
        .collect();
    let values: Vec<[Option<f64>; 5]> = acc
        .iter()
        .map(|r| {
            [
                Some(r.mass_kg),
                Some(r.modules as f64),
                torque_margin(r),
                Some(manipulability(r)),
                r.reach_margin_m,
            ]
        })
        .collect();
    let best = |k: usize| values.iter().filter_map(|v| v[k]).fold(0.0_f64, f64::max);
    // Each term's scale is the largest value among the accepted, except
    // the torque margin's (slot 2): it is a fraction of the rating already,
    // its cost `1 - margin` unscaled, so its slot is never read.
    let scale = [best(0), best(1), 0.0, best(3), best(4)];
    let ratio = |x: f64, s: f64| if s > 0.0 { x / s } else { 0.0 };
    let mut ranked: Vec<Ranked> = acc
        .iter()
        .zip(&values)
        .map(|(r, v)| {
            let cost: [f64; 5] = [
                v[0].map_or(0.0, |x| ratio(x, scale[0])),
                v[1].map_or(0.0, |x| ratio(x, scale[1])),
                v[2].map_or(0.0, |m| (1.0 - m).max(0.0)),
                v[3].map_or(0.0, |x| 1.0 - ratio(x, scale[3])),
                v[4].map_or(0.0, |x| (1.0 - ratio(x, scale[4])).max(0.0)),
            ];
            let total = (0..5).map(|k| w.get(k) * cost[k]).sum::<f64>() / w.sum();
            let term = |k: usize| Term {
                value: v[k],
                cost: cost[k],
            };
            let why = why(v, &cost);
            Ranked {
                rank: 0,
                id: r.id.clone(),
                index: r.index,
                cost: total,
                mass: term(0),
                modules: term(1),
                torque: term(2),
                manipulability: term(3),
                reach: term(4),
                why,
            }
        })
        .collect();
    ranked.sort_by(|a, b| a.cost.total_cmp(&b.cost).then(a.index.cmp(&b.index)));
    for (k, r) in ranked.iter_mut().enumerate() {
        r.rank = k + 1;
    }
    Ranking {
        weights: *w,
        ranked,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Config, screen_assembly};

    /// Three copies of one real record with hand-set figures: the costs
    /// follow the table of the module docs, worked out by hand here.
    #[test]
    fn costs_follow_the_documented_table() {
        let cat = mrr_catalog::embedded().unwrap();
        let asm = mrr_assembly::resolve(&cat, "thesis:AA-RR-RR").unwrap();
        let cfg = Config {
            samples: 16,
            collision: false,
            task_points: vec![("p".into(), nalgebra::Vector3::new(0.8, 0.0, 1.15))],
            ..Config::default()
        };
        let base = screen_assembly(&asm, 0, &cfg).unwrap();
        let rated = base.torque.as_ref().unwrap().joints[1].rated_nm;
        let mk = |index: u64, mass: f64, modules: usize, tau1: f64, manip: f64, reach: f64| {
            let mut r = base.clone();
            r.index = index;
            r.id = format!("a{index}");
            r.verdict = Verdict::Accept;
            r.mass_kg = mass;
            r.modules = modules;
            let p = &mut r.task.as_mut().unwrap().points[0];
            p.torque_nm = Some(vec![0.0, tau1, 0.0]);
            p.manipulability = Some(manip);
            r.reach_margin_m = Some(reach);
            r
        };
        let mut rejected = mk(3, 1.0, 1, 0.0, 9.0, 9.0);
        rejected.verdict = Verdict::Reject;
        let results = vec![
            mk(0, 50.0, 10, 0.5 * rated, 0.1, 0.2),
            mk(1, 100.0, 8, 0.25 * rated, 0.2, 0.4),
            mk(2, 100.0, 10, -0.9 * rated, 0.05, 0.0),
            rejected,
        ];
        let r = rank_accepted(&results, &Weights::default());
        assert_eq!(r.ranked.len(), 3, "only accepted assemblies are ranked");
        let by = |i: u64| r.ranked.iter().find(|e| e.index == i).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // a0: mass 50/100, modules 10/10, torque 1 - 0.5, manip 1 - 0.1/0.2, reach 1 - 0.2/0.4.
        let a0 = by(0);
        assert!(close(a0.mass.cost, 0.5) && close(a0.modules.cost, 1.0));
        assert!(close(a0.torque.cost, 0.5) && close(a0.manipulability.cost, 0.5));
        assert!(close(a0.reach.cost, 0.5) && close(a0.cost, 3.0 / 5.0));
        // a1: 1, 0.8, 0.25, 0, 0 -> 2.05 / 5.
        assert!(close(by(1).cost, 2.05 / 5.0));
        // a2: 1, 1, torque 1 - (1 - 0.9) = 0.9, 0.75, 1 -> 4.65 / 5.
        assert!(close(by(2).torque.cost, 0.9) && close(by(2).cost, 4.65 / 5.0));
        let order: Vec<u64> = r.ranked.iter().map(|e| e.index).collect();
        assert_eq!(order, [1, 0, 2]);
        assert_eq!(
            r.ranked.iter().map(|e| e.rank).collect::<Vec<_>>(),
            [1, 2, 3]
        );
        // Mass alone: the lightest first; ties by index.
        let w: Weights = "mass=1,modules=0,torque=0,manipulability=0,reach=0"
            .parse()
            .unwrap();
        let order: Vec<u64> = rank_accepted(&results, &w)
            .ranked
            .iter()
            .map(|e| e.index)
            .collect();
        assert_eq!(order, [0, 1, 2]);
    }

    #[test]
    fn weights_parse_with_every_problem_named() {
        assert_eq!("".parse::<Weights>().unwrap(), Weights::default());
        let w: Weights = "torque=2, reach=0".parse().unwrap();
        assert_eq!((w.torque, w.reach, w.mass), (2.0, 0.0, 1.0));
        assert_eq!(w.to_string().parse::<Weights>().unwrap(), w);
        let e = "mass=-1,speed=2,reach".parse::<Weights>().unwrap_err();
        assert_eq!(e.problems.len(), 3, "{e}");
        assert!(e.to_string().contains("`speed` is not a term"), "{e}");
        let zero = "mass=0,modules=0,torque=0,manipulability=0,reach=0";
        assert!(zero.parse::<Weights>().is_err());
    }
}
