//! The automatic tuning procedure and the parameters it starts from.

use crate::{Error, Kind, Law, Run, RunResult, simulate};
use mrr_catalog::Catalog;
use mrr_control::{JointBounds, PID_POLE_HZ, PidGains, RobustParams};
use rayon::prelude::*;
use serde::Serialize;

/// The tunable parameters of joint `i` of `law`: PID `[kp, ki, kd, tf]`,
/// robust `[link_gain, k3, k4, k33]`.
fn params_of(law: &Law, i: usize) -> Vec<f64> {
    match law {
        Law::Pid(g) => vec![g[i].kp, g[i].ki, g[i].kd, g[i].tf],
        Law::Robust(p) => vec![p[i].link_gain, p[i].k3, p[i].k4, p[i].k33],
    }
}

fn set_param(law: &mut Law, i: usize, k: usize, v: f64) {
    match law {
        Law::Pid(g) => {
            let g = &mut g[i];
            *[&mut g.kp, &mut g.ki, &mut g.kd, &mut g.tf][k] = v;
        }
        Law::Robust(p) => {
            let p = &mut p[i];
            *[&mut p.link_gain, &mut p.k3, &mut p.k4, &mut p.k33][k] = v;
        }
    }
}

/// The PID's derivative filter in the experiment, s: the link encoder is
/// the feedback, so a slow filter is right.
const PID_FILTER_S: f64 = 0.05;

/// The starting point of the tuning, from each joint's bounds.
///
/// PID: [`PidGains::from_bounds`] at [`PID_POLE_HZ`] (poles of the largest
/// link inertia `J_max` at 4 Hz with damping 0.7), derivative filter 50 ms.
/// Robust: [`RobustParams::initial`] for `run`'s rate and encoders.
pub fn initial(kind: Kind, bounds: &[JointBounds], run: &Run) -> Law {
    match kind {
        Kind::Pid => Law::Pid(
            bounds
                .iter()
                .map(|b| PidGains::from_bounds(b, PID_POLE_HZ, PID_FILTER_S))
                .collect(),
        ),
        Kind::Robust => Law::Robust(
            bounds
                .iter()
                .map(|b| RobustParams::initial(b, &run.velocity_noise(b.ratio)))
                .collect(),
        ),
    }
}

/// `law` with the robust law's compensation term set to `d` (a PID is unchanged).
pub fn with_delta_f(law: Law, d: mrr_control::DeltaF) -> Law {
    match law {
        Law::Robust(p) => Law::Robust(
            p.into_iter()
                .map(|p| RobustParams { delta_f: d, ..p })
                .collect(),
        ),
        pid => pid,
    }
}

/// The outcome of [`tune`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tuning {
    /// The tuned parameters.
    pub law: Law,
    /// Per-joint MSE of the tuning scenario with them, deg^2 (`None`:
    /// unstable, or over the variation cap).
    pub mse_deg2: Option<Vec<f64>>,
    /// Per-joint torque variation of the tuning scenario with them, N m/s.
    pub torque_variation: Vec<f64>,
    /// Simulated runs the search took.
    pub runs: usize,
}

pub(crate) fn cost(r: &RunResult) -> Option<Vec<f64>> {
    r.stable.then(|| r.mse_deg2.clone())
}

/// [`cost`], with an infinite cost on each joint whose torque variation
/// exceeds its cap: the law is decentralized, so one joint's chatter rules
/// out that joint's candidate value, not the other joints'.
fn capped_cost(r: &RunResult, cap: Option<&[f64]>) -> Option<Vec<f64>> {
    let mut c = cost(r)?;
    if let Some(cap) = cap {
        for ((c, v), cap) in c.iter_mut().zip(&r.torque_variation).zip(cap) {
            if v > cap {
                *c = f64::INFINITY;
            }
        }
    }
    Some(c)
}

/// `a` is stable with every joint within its cap, and its mean per-joint
/// MSE ratio to `b` is below 1 (any finite cost beats one over the cap).
fn better(a: &Option<Vec<f64>>, b: &Option<Vec<f64>>) -> bool {
    match (a, b) {
        (None, _) => false,
        (Some(a), _) if a.iter().any(|x| !x.is_finite()) => false,
        (Some(_), None) => true,
        (Some(a), Some(b)) => {
            let r: f64 =
                a.iter().zip(b).map(|(x, y)| x / y.max(1e-12)).sum::<f64>() / a.len() as f64;
            r < 1.0
        }
    }
}

/// Most repeats of one round of factors.
const ROUNDS: usize = 3;

/// The search's state: the scenario, the law so far and its cost.
struct Search<'a> {
    catalog: &'a Catalog,
    run: &'a Run,
    bounds: &'a [JointBounds],
    law: Law,
    current: Option<Vec<f64>>,
    /// Table 5.7's K33 per joint: where a K33 at 0 is tried from.
    k33: Vec<f64>,
    /// Largest torque variation a candidate may have per joint, N m/s.
    cap: Option<&'a [f64]>,
    /// Largest spectral radius a robust candidate may have per joint
    /// ([`Search::judge`]).
    rho_cap: Vec<f64>,
    runs: usize,
}

/// The spectral radius of each robust joint's sampled, linearized loop at
/// the run's rate ([`mrr_control::worst_spectral_radius`]); empty for a PID.
fn radii(law: &Law, bounds: &[JointBounds], rate_hz: f64) -> Vec<f64> {
    match law {
        Law::Robust(p) => p
            .iter()
            .zip(bounds)
            .map(|(p, b)| {
                mrr_control::worst_spectral_radius(b, p, rate_hz, mrr_control::Timing::Immediate)
            })
            .collect(),
        Law::Pid(_) => Vec::new(),
    }
}

impl Search<'_> {
    /// A candidate's capped cost, with an infinite cost on each robust
    /// joint whose linearized loop is less stable than allowed: a spectral
    /// radius below 1, or, where the start is already at 1 or above, no
    /// higher than the start's. The simulation's torque limit can hold an
    /// unstable loop in the tuning scenario and let it oscillate in
    /// another, so the tuning does not trade stability for error.
    fn judge(&self, law: &Law) -> Result<Option<Vec<f64>>, Error> {
        let mut c = capped_cost(
            &simulate(self.catalog, self.run, law, self.bounds)?,
            self.cap,
        );
        if let Some(c) = c.as_mut() {
            let rho = radii(law, self.bounds, self.run.rate_hz);
            for ((c, r), cap) in c.iter_mut().zip(&rho).zip(&self.rho_cap) {
                if r > cap {
                    *c = f64::INFINITY;
                }
            }
        }
        Ok(c)
    }

    fn cost_of(&mut self, law: &Law) -> Result<Option<Vec<f64>>, Error> {
        self.runs += 1;
        self.judge(law)
    }

    /// The robust law's boundary layers re-sized by their rule
    /// ([`mrr_control::VelocityNoise::boundary_layer`]) for the gains of
    /// `law`: the layer follows K1 and K33, it is not tuned.
    fn relayer(&self, law: &mut Law) {
        if let Law::Robust(p) = law {
            for (p, b) in p.iter_mut().zip(self.bounds) {
                p.k32 = self
                    .run
                    .velocity_noise(b.ratio)
                    .boundary_layer(b, p.link_gain, p.k33);
            }
        }
    }

    /// Keep `law` if it is [`better`] than the current one.
    fn offer(&mut self, law: Law) -> Result<(), Error> {
        let c = self.cost_of(&law)?;
        if better(&c, &self.current) {
            self.law = law;
            self.current = c;
        }
        Ok(())
    }

    /// The candidates for parameter `p`: every joint's value scaled by each
    /// factor (a value at 0, K33 off, is scaled from its table value), and
    /// for K33 also 0.
    fn candidates(&self, p: usize, factors: [f64; 2]) -> Vec<Law> {
        let m = self.run.controlled;
        let scaled = factors.iter().map(|f| {
            let mut l = self.law.clone();
            for i in 0..m {
                let v = params_of(&self.law, i)[p];
                let v = if v == 0.0 { self.k33[i] } else { v };
                set_param(&mut l, i, p, v * f);
            }
            self.relayer(&mut l);
            l
        });
        let off = (p == 3).then(|| {
            let mut l = self.law.clone();
            for i in 0..m {
                set_param(&mut l, i, p, 0.0);
            }
            self.relayer(&mut l);
            l
        });
        scaled.chain(off).collect()
    }

    /// One coordinate step on parameter `p`: the candidates run in
    /// parallel, each joint keeps its best value, and the mix is offered.
    fn step(&mut self, p: usize, factors: [f64; 2]) -> Result<(), Error> {
        let candidates = self.candidates(p, factors);
        let costs: Vec<Option<Vec<f64>>> = candidates
            .par_iter()
            .map(|l| self.judge(l))
            .collect::<Result<_, _>>()?;
        self.runs += candidates.len();
        let mut mixed = self.law.clone();
        let mut changed = false;
        for i in 0..self.run.controlled {
            let mut best = self.current.as_ref().map_or(f64::INFINITY, |c| c[i]);
            for (l, c) in candidates.iter().zip(&costs) {
                if let Some(c) = c
                    && c[i] < best
                {
                    best = c[i];
                    set_param(&mut mixed, i, p, params_of(l, i)[p]);
                    changed = true;
                }
            }
        }
        if changed {
            self.relayer(&mut mixed);
            self.offer(mixed)?;
        }
        Ok(())
    }
}

/// The automatic tuning procedure, on one scenario (the thesis tuned on
/// configuration 1 without load): a decentralized coordinate search.
///
/// For each parameter in turn, every joint's value is scaled by each
/// factor of the round (x1/4 and x4, then x1/2 and x2, then x0.7 and
/// x1.4) in one run per factor; each joint keeps the value that gave its
/// own lowest MSE; the combination is run and kept only if it is stable and
/// the joints' mean MSE ratio to the current one is below 1. The robust
/// law is tuned as section 5.3 says: first its linear gains with the
/// nonlinear term off (K33 = 0), then K33 from table 5.7's value, with 0
/// among its candidates. With `variation_cap`, a candidate whose torque
/// variation exceeds the cap on any joint counts as unstable: the tuning
/// lowers the error only as far as the command stays that smooth. A
/// robust candidate must also keep each joint's sampled, linearized loop
/// stable (spectral radius below 1), or no less stable than the start
/// where the start is not.
pub fn tune(
    catalog: &Catalog,
    run: &Run,
    start: Law,
    bounds: &[JointBounds],
    variation_cap: Option<&[f64]>,
) -> Result<Tuning, Error> {
    let m = run.controlled;
    let stages: Vec<Vec<usize>> = match start {
        Law::Pid(_) => vec![vec![0, 1, 2, 3]],
        Law::Robust(_) => vec![vec![0, 1, 2], vec![3]],
    };
    let k33: Vec<f64> = (0..m)
        .map(|i| params_of(&start, i).get(3).copied().unwrap_or(0.0))
        .collect();
    let mut law = start;
    if matches!(law, Law::Robust(_)) {
        for i in 0..m {
            set_param(&mut law, i, 3, 0.0);
        }
    }
    let mut s = Search {
        catalog,
        run,
        bounds,
        law,
        current: None,
        k33,
        cap: variation_cap,
        rho_cap: Vec::new(),
        runs: 0,
    };
    let mut start = s.law.clone();
    s.relayer(&mut start);
    s.rho_cap = radii(&start, bounds, run.rate_hz)
        .into_iter()
        .map(|r| r.max(1.0 - 1e-9))
        .collect();
    s.law = start.clone();
    s.current = s.cost_of(&start)?;
    for (stage, params) in stages.iter().enumerate() {
        if stage == 1 {
            // K33 back at its table value, before its own search.
            let mut with = s.law.clone();
            for i in 0..m {
                set_param(&mut with, i, 3, s.k33[i]);
            }
            s.relayer(&mut with);
            s.offer(with)?;
        }
        for factors in [[0.25, 4.0], [0.5, 2.0], [0.7, 1.4]] {
            // A round repeats while it still lowers the error (at most
            // ROUNDS times), so the search can travel as far as it needs.
            for _ in 0..ROUNDS {
                let before = s.current.clone();
                for &p in params {
                    s.step(p, factors)?;
                }
                if s.current == before {
                    break;
                }
            }
        }
    }
    let last = simulate(catalog, run, &s.law, bounds)?;
    Ok(Tuning {
        law: s.law,
        mse_deg2: s.current.filter(|c| c.iter().all(|x| x.is_finite())),
        torque_variation: last.torque_variation,
        runs: s.runs + 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stability rule rules out what the simulation alone would take:
    /// at 50 Hz, the 1 kHz starting gains (spectral radius 8 to 13 there)
    /// stay on track, held by the torque limit, so their capped cost is
    /// finite; the rule, with the 50 Hz start's radii as its caps, makes
    /// every joint's cost infinite. The 50 Hz start itself (K33 off, as the
    /// tuning starts) passes.
    #[test]
    fn the_stability_rule_rejects_a_loop_the_torque_limit_holds() {
        let catalog = mrr_catalog::embedded().unwrap();
        let run = Run {
            duration: 4.0,
            ..Run::esi("esi-config1", 0.0, 50.0, 0)
        };
        let model =
            mrr_kinematics::Model::new(&mrr_assembly::resolve(&catalog, &run.assembly).unwrap())
                .unwrap();
        let bounds = crate::bounds_for(&catalog, &model, &run.trajectory, 3, 13.6).unwrap();
        // As the tuning starts: the saturation term off.
        let mut start = initial(Kind::Robust, &bounds[..3], &run);
        for i in 0..3 {
            set_param(&mut start, i, 3, 0.0);
        }
        let fast = initial(
            Kind::Robust,
            &bounds[..3],
            &Run {
                rate_hz: 1000.0,
                ..run.clone()
            },
        );
        let s = Search {
            catalog: &catalog,
            run: &run,
            bounds: &bounds,
            law: start.clone(),
            current: None,
            k33: vec![0.0; 3],
            cap: None,
            rho_cap: radii(&start, &bounds, run.rate_hz)
                .into_iter()
                .map(|r| r.max(1.0 - 1e-9))
                .collect(),
            runs: 0,
        };
        let plain = capped_cost(&simulate(&catalog, &run, &fast, &bounds).unwrap(), None)
            .expect("the torque limit keeps it on track");
        assert!(plain.iter().all(|c| c.is_finite()), "{plain:?}");
        let judged = s.judge(&fast).unwrap().unwrap();
        assert!(judged.iter().all(|c| c.is_infinite()), "{judged:?}");
        let own = s.judge(&start).unwrap().unwrap();
        assert!(own.iter().all(|c| c.is_finite()), "{own:?}");
    }
}
