//! The automatic tuning procedure and the parameters it starts from.

use crate::{Error, Kind, Law, Run, RunResult, simulate};
use mrr_catalog::Catalog;
use mrr_control::{JointBounds, PID_POLE_HZ, PidGains, RobustParams};
use rayon::prelude::*;
use serde::Serialize;

/// The tunable parameters of joint `i` of `law`: PID `[kp, ki, kd, tf]`,
/// robust `[link_gain, k3, k4, k33, k32]`.
fn params_of(law: &Law, i: usize) -> Vec<f64> {
    match law {
        Law::Pid(g) => vec![g[i].kp, g[i].ki, g[i].kd, g[i].tf],
        Law::Robust(p) => vec![p[i].link_gain, p[i].k3, p[i].k4, p[i].k33, p[i].k32],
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
            *[
                &mut p.link_gain,
                &mut p.k3,
                &mut p.k4,
                &mut p.k33,
                &mut p.k32,
            ][k] = v;
        }
    }
}

/// The robust law's saturation term K33 is the fourth parameter.
const K33: usize = 3;

/// The PID's derivative filter in the experiment, s: the link encoder is
/// the feedback, so a slow filter is right.
const PID_FILTER_S: f64 = 0.05;

/// The starting point of the tuning, from each joint's bounds.
///
/// PID: [`PidGains::from_bounds`] at [`PID_POLE_HZ`] (poles of the largest
/// link inertia `J_max` at 4 Hz with damping 0.7), derivative filter 50 ms.
/// Robust: [`RobustParams::initial`] for `run`'s rate and encoders;
/// PD+FF: the same with K33 = 0; table 5.7: [`RobustParams::thesis_5_7`].
///
///
/// Each joint's start is made stable first: where its sampled loop, with
/// the run's delay and filter, has a spectral radius of 1 or more, the
/// start slows down (PID: its poles halved, from [`PID_POLE_HZ`] down to
/// 1/64 of it; robust: K4 halved with K3 = K4^2 / 2, and the link gain
/// doubled up to 16 at each K4) until the radius is below 1; where none
/// is, the slowest is kept, and the run is refused on its radius.
pub fn initial(kind: Kind, bounds: &[JointBounds], run: &Run) -> Law {
    let (rate, timing) = (run.rate_hz, run.timing());
    match kind {
        Kind::Pid => Law::Pid(
            bounds
                .iter()
                .map(|b| {
                    let mut hz = PID_POLE_HZ;
                    let mut g = PidGains::from_bounds(b, hz, PID_FILTER_S);
                    while mrr_control::worst_pid_spectral_radius(b, &g, rate, timing) >= 1.0
                        && hz > PID_POLE_HZ / 64.0
                    {
                        hz /= 2.0;
                        g = PidGains::from_bounds(b, hz, PID_FILTER_S);
                    }
                    g
                })
                .collect(),
        ),
        Kind::Thesis57 => Law::Robust(RobustParams::thesis_5_7(bounds.len())),
        Kind::PdFf | Kind::Robust => Law::Robust(
            bounds
                .iter()
                .map(|b| {
                    let mut p = RobustParams::initial(b, &run.velocity_noise(b.ratio));
                    if kind == Kind::PdFf {
                        p.k33 = 0.0;
                    }
                    stable_robust_start(b, p, run)
                })
                .collect(),
        ),
    }
}

/// [`initial`]'s search for a stable robust start from `p`.
fn stable_robust_start(b: &JointBounds, p: RobustParams, run: &Run) -> RobustParams {
    let (rate, timing) = (run.rate_hz, run.timing());
    let stable = |p: &RobustParams| mrr_control::worst_spectral_radius(b, p, rate, timing) < 1.0;
    let mut k4 = p.k4;
    for _ in 0..8 {
        for link_gain in [1.0, 2.0, 4.0, 8.0, 16.0] {
            let mut c = RobustParams {
                link_gain,
                k4,
                k3: k4 * k4 / 2.0,
                ..p
            };
            c.k32 = run
                .velocity_noise(b.ratio)
                .boundary_layer(b, c.link_gain, c.k33);
            if stable(&c) {
                return c;
            }
        }
        k4 /= 2.0;
    }
    RobustParams {
        k4,
        k3: k4 * k4 / 2.0,
        ..p
    }
}

/// The robust law's start from a tuned PD+FF (`pd_ff`, K33 = 0): each
/// joint's K33 set to `k33[i]` (table 5.7's, the thesis's nonlinear
/// parameters) and its boundary layer by the rule
/// ([`mrr_control::VelocityNoise::boundary_layer`]), widened (doubled, at
/// most 30 times) until the sampled loop is stable: inside the layer the
/// term is a damping gain `K33 beta / K32`, which a delayed loop bounds.
pub fn robust_start(pd_ff: &Law, k33: &[f64], bounds: &[JointBounds], run: &Run) -> Law {
    let (rate, timing) = (run.rate_hz, run.timing());
    let mut law = pd_ff.clone();
    if let Law::Robust(p) = &mut law {
        for ((p, b), k) in p.iter_mut().zip(bounds).zip(k33) {
            p.k33 = *k;
            p.k32 = run
                .velocity_noise(b.ratio)
                .boundary_layer(b, p.link_gain, p.k33);
            for _ in 0..30 {
                if mrr_control::worst_spectral_radius(b, p, rate, timing) < 1.0 {
                    break;
                }
                p.k32 *= 2.0;
            }
        }
    }
    law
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

/// The spectral radius of each joint's sampled, linearized loop at the
/// run's rate, with its delay and velocity filter
/// ([`mrr_control::worst_spectral_radius`],
/// [`mrr_control::worst_pid_spectral_radius`]).
pub fn radii(law: &Law, bounds: &[JointBounds], run: &Run) -> Vec<f64> {
    let (rate, timing) = (run.rate_hz, run.timing());
    match law {
        Law::Robust(p) => p
            .iter()
            .zip(bounds)
            .map(|(p, b)| mrr_control::worst_spectral_radius(b, p, rate, timing))
            .collect(),
        Law::Pid(g) => g
            .iter()
            .zip(bounds)
            .map(|(g, b)| mrr_control::worst_pid_spectral_radius(b, g, rate, timing))
            .collect(),
    }
}

/// The search's state: the scenario, the law so far and its cost.
struct Search<'a> {
    catalog: &'a Catalog,
    run: &'a Run,
    bounds: &'a [JointBounds],
    law: Law,
    current: Option<Vec<f64>>,
    /// Largest torque variation a candidate may have per joint, N m/s.
    cap: Option<&'a [f64]>,
    /// The bounds of the other configurations the tuned parameters will
    /// run on unchanged: each joint's loop must be stable there too.
    also: &'a [&'a [JointBounds]],
    runs: usize,
}

impl Search<'_> {
    /// A candidate's capped cost, with an infinite cost on each joint
    /// whose sampled, linearized loop (with the run's delay and filter) is
    /// not stable, its spectral radius 1 or more ([`radii`]), and on every
    /// joint of a run that ended in a supervision reaction (a joint left
    /// its tube). The simulation's torque limit can hold an unstable loop
    /// in the tuning scenario and let it oscillate in another, so the
    /// tuning does not trade stability for error.
    fn judge(&self, law: &Law) -> Result<Option<Vec<f64>>, Error> {
        let r = simulate(self.catalog, self.run, law, self.bounds)?;
        if r.reaction.is_some() {
            return Ok(None);
        }
        let mut c = capped_cost(&r, self.cap);
        if let Some(c) = c.as_mut() {
            for b in std::iter::once(self.bounds).chain(self.also.iter().copied()) {
                for (c, rho) in c.iter_mut().zip(radii(law, b, self.run)) {
                    if rho >= 1.0 {
                        *c = f64::INFINITY;
                    }
                }
            }
        }
        Ok(c)
    }

    fn cost_of(&mut self, law: &Law) -> Result<Option<Vec<f64>>, Error> {
        self.runs += 1;
        self.judge(law)
    }

    /// The robust law's boundary layers kept at or above the noise's
    /// floor ([`mrr_control::VelocityNoise::noise_layer`]): below it,
    /// noise alone flips the saturation term from sample to sample.
    fn floor_layers(&self, law: &mut Law) {
        if let Law::Robust(p) = law {
            for (p, b) in p.iter_mut().zip(self.bounds) {
                let floor = self.run.velocity_noise(b.ratio).noise_layer(b, p.link_gain);
                p.k32 = p.k32.max(floor);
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
    /// factor.
    fn candidates(&self, p: usize, factors: [f64; 2]) -> Vec<Law> {
        let m = self.run.controlled;
        factors
            .iter()
            .map(|f| {
                let mut l = self.law.clone();
                for i in 0..m {
                    let v = params_of(&self.law, i)[p];
                    set_param(&mut l, i, p, v * f);
                }
                self.floor_layers(&mut l);
                l
            })
            .collect()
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
            self.floor_layers(&mut mixed);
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
/// the joints' mean MSE ratio to the current one is below 1.
///
/// What is tuned depends on the start, as section 5.3 tuned the robust
/// law in two steps:
/// - a PID: kp, ki, kd and the derivative filter;
/// - the robust law with K33 = 0 on every joint (PD+FF): its linear part,
///   the link gain, K3 and K4;
/// - the robust law with K33 > 0 (from [`robust_start`] on a tuned
///   PD+FF): its nonlinear term alone, K33 and the boundary layer K32
///   (never below the noise's floor); K33 is only ever scaled, so it stays
///   above 0: a tuning that would switch the term off is the PD+FF's.
///
/// With `variation_cap`, a candidate whose torque variation exceeds the
/// cap on a joint costs infinity there: the tuning lowers the error only
/// as far as the command stays that smooth. Every candidate must keep
/// every joint's sampled, linearized loop stable ([`radii`] below 1) and
/// every joint in its tube (`run.tube`).
pub fn tune(
    catalog: &Catalog,
    run: &Run,
    start: Law,
    bounds: &[JointBounds],
    variation_cap: Option<&[f64]>,
) -> Result<Tuning, Error> {
    tune_on(catalog, run, start, bounds, &[], variation_cap)
}

/// [`tune`], with every candidate's loops also stable on the bounds of
/// `also`: the other configurations the parameters run on unchanged.
pub fn tune_on(
    catalog: &Catalog,
    run: &Run,
    start: Law,
    bounds: &[JointBounds],
    also: &[&[JointBounds]],
    variation_cap: Option<&[f64]>,
) -> Result<Tuning, Error> {
    let m = run.controlled;
    let params: Vec<usize> = match &start {
        Law::Pid(_) => vec![0, 1, 2, 3],
        Law::Robust(p) if p[..m].iter().all(|p| p.k33 == 0.0) => vec![0, 1, 2],
        Law::Robust(_) => vec![K33, K33 + 1],
    };
    let mut s = Search {
        catalog,
        run,
        bounds,
        law: start.clone(),
        current: None,
        cap: variation_cap,
        also,
        runs: 0,
    };
    let mut first = start;
    s.floor_layers(&mut first);
    s.current = s.cost_of(&first)?;
    s.law = first;
    for factors in [[0.25, 4.0], [0.5, 2.0], [0.7, 1.4]] {
        // A round repeats while it still lowers the error (at most
        // ROUNDS times), so the search can travel as far as it needs.
        for _ in 0..ROUNDS {
            let before = s.current.clone();
            for &p in &params {
                s.step(p, factors)?;
            }
            if s.current == before {
                break;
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
    /// at 50 Hz, the 1 kHz starting gains (spectral radius far above 1
    /// there) stay on track, held by the torque limit, so their capped cost
    /// is finite; the rule makes every joint's cost infinite. The 50 Hz
    /// start itself (K33 off, as the tuning starts) passes.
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
        let start = initial(Kind::PdFf, &bounds[..3], &run);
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
            cap: None,
            also: &[],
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
