//! The run itself: the control cycles and the plant held between them.

use super::sensing::Sensing;
use super::setup::{check, laws, plant, trial_joints};
use super::tally::Tally;
use super::{Run, RunResult, TracePoint, VelocitySource};
use crate::{Error, Law, PLANT_HZ};
use mrr_catalog::Catalog;
use mrr_control::{JointBounds, JointLaw, JointState, Observer, Sinusoid, Trajectory, Tube};
use mrr_dynamics::Simulator;
use mrr_kinematics::Model;

/// Brake of a load joint: motor-side hold, N m per motor rad and per motor rad/s.
const BRAKE: (f64, f64) = (2.0, 0.02);

/// Simulate `run` with `law` and `bounds` (one per joint of the assembly).
pub fn simulate(
    catalog: &Catalog,
    run: &Run,
    law: &Law,
    bounds: &[JointBounds],
) -> Result<RunResult, Error> {
    let asm = mrr_assembly::resolve(catalog, &run.assembly)?;
    let model = Model::new(&asm)?;
    let n = model.dof();
    check(run, law, n, bounds)?;
    let m = run.controlled;
    let per = (PLANT_HZ / run.rate_hz).round() as usize;
    let dt = 1.0 / run.rate_hz;
    let joints = trial_joints(&model, catalog, run)?;
    let ratios: Vec<f64> = joints.iter().map(|j| j.ratio).collect();
    let mut sim = plant(&model, joints, run);
    let mut trial = Trial {
        run,
        bounds,
        m,
        laws: laws(law, bounds, &ratios, m, dt),
        observers: (0..m)
            .map(|_| match run.velocity {
                VelocitySource::Observer(k) => Observer::new(k, dt),
                VelocitySource::Difference => Observer::new(0.0, dt),
            })
            .collect(),
        sensing: Sensing::new(&sim, ratios, run, dt),
        tally: Tally::new(bounds, m),
        tau: vec![0.0; n],
    };
    // The torque applied over the coming period (the last instant's, with
    // one period of delay; none before the first).
    let mut applied = vec![0.0; n];
    let cycles = (run.duration * run.rate_hz).round() as usize;
    let mut watch = Watch::new(sim.qd(), m);
    // The cycles that ran: a diverged run's figures are over these only.
    let mut ran = 0;
    for j in 0..cycles {
        ran += 1;
        let t = j as f64 * dt;
        let d = trial.compute(&mut sim, j, t);
        let tau = &trial.tau;
        if run.trace_every > 0 && j % run.trace_every == 0 {
            let point = trace_point(&sim, t, &d, &tau[..m]);
            trial.tally.out.trace.push(point);
        }
        // The first command applies at once: the drives enable on it
        // (with one period of delay, a loop's first period would otherwise
        // run with no torque, the motors let go).
        if run.delay_periods == 0 || j == 0 {
            applied[..m].copy_from_slice(&tau[..m]);
        }
        let hold = Hold {
            theta0: &trial.sensing.theta0,
            m,
            per,
            t0: t,
            trajectory: &run.trajectory,
            tube: &run.tube,
        };
        let left = hold.run(&mut sim, &mut applied, &mut watch);
        if run.delay_periods > 0 {
            applied[..m].copy_from_slice(&tau[..m]);
        }
        if let Some(why) = left {
            trial.tally.out.reaction = Some(why);
            break;
        }
        if !on_track(&sim, run, m, t + dt) {
            trial.tally.out.stable = false;
            break;
        }
    }
    Ok(trial.finish(&watch, ran, dt))
}

/// A simulation's controllers, what they sense and what they are scored
/// by, cycle by cycle.
struct Trial<'a> {
    run: &'a Run,
    bounds: &'a [JointBounds],
    /// The joints controlled, from the base.
    m: usize,
    laws: Vec<JointLaw>,
    observers: Vec<Observer>,
    sensing: Sensing,
    tally: Tally,
    /// The torque computed this instant.
    tau: Vec<f64>,
}

impl Trial<'_> {
    /// Cycle `j` at `t`: the encoders read, and each controlled joint's
    /// law stepped on the desired motion from its sensed state, its error,
    /// robust term and torque tallied. Returns the desired motion.
    #[inline]
    fn compute(&mut self, sim: &mut Simulator, j: usize, t: f64) -> [f64; 4] {
        let (run, m) = (self.run, self.m);
        sim.read(&mut self.sensing.reading);
        let d = run.trajectory.sample(t);
        for i in 0..self.tau.len() {
            let (q, qd, theta, theta_d) = self.sensing.joint(sim, i, j == 0);
            if i >= m {
                continue;
            }
            self.tally.error(i, (d[0] - sim.q()[i]).to_degrees());
            let qd = match run.velocity {
                VelocitySource::Difference => qd,
                VelocitySource::Observer(_) => d[1] - self.observers[i].update(d[0] - q),
            };
            let s = JointState {
                q,
                qd,
                theta,
                theta_d,
            };
            let (command, robust) = self.laws[i].step_parts(&d, &s);
            self.tau[i] = command;
            if let Some(parts) = robust {
                self.tally.robust_term(i, command, parts.u1, parts.beta);
            }
            self.tally
                .torque(i, self.tau[i], self.bounds[i].torque_limit);
        }
        d
    }

    /// The result of the `ran` cycles, with the true motion's largest
    /// excursions `watch` saw and each joint's against its tube.
    fn finish(mut self, watch: &Watch, ran: usize, dt: f64) -> RunResult {
        let (run, m) = (self.run, self.m);
        let tally = &mut self.tally;
        tally.out.excursion = watch.largest.clone();
        tally.out.tube_ratio = (0..m)
            .map(|i| run.tube.get(i).map(|t| t.ratio(watch.largest[i])))
            .collect();
        self.tally.finish(ran, dt)
    }
}

/// The true link motion's largest errors against the desired, watched at
/// every plant step (the accelerations by differences of the true
/// velocities over one step).
struct Watch {
    last_qd: Vec<f64>,
    largest: Vec<[f64; 3]>,
}

impl Watch {
    fn new(qd: &[f64], m: usize) -> Self {
        Watch {
            last_qd: qd.to_vec(),
            largest: vec![[0.0; 3]; m],
        }
    }
}

/// One control period of the plant.
struct Hold<'a> {
    theta0: &'a [f64],
    m: usize,
    per: usize,
    t0: f64,
    trajectory: &'a Sinusoid,
    tube: &'a [Tube],
}

impl Hold<'_> {
    /// The commands held (zero-order hold), the load joints `m..` braked at
    /// their start, `per` plant steps, each joint's errors watched; the
    /// first joint to leave its tube stops the period with the reason.
    fn run(&self, sim: &mut Simulator, tau: &mut [f64], watch: &mut Watch) -> Option<String> {
        let h = sim.dt();
        for k in 0..self.per {
            for i in self.m..tau.len() {
                let e = self.theta0[i] - sim.theta()[i];
                tau[i] = BRAKE.0 * e - BRAKE.1 * sim.theta_d()[i];
            }
            sim.set_motor_torque(tau);
            sim.step();
            let t = self.t0 + (k + 1) as f64 * h;
            let d = self.trajectory.sample(t);
            for i in 0..self.m {
                let qd = sim.qd()[i];
                let e = [
                    d[0] - sim.q()[i],
                    d[1] - qd,
                    d[2] - (qd - watch.last_qd[i]) / h,
                ];
                watch.last_qd[i] = qd;
                let w = &mut watch.largest[i];
                for (w, e) in w.iter_mut().zip(e) {
                    *w = w.max(e.abs());
                }
                if let Some(tube) = self.tube.get(i)
                    && tube.ratio(e) > 1.0
                {
                    return Some(format!(
                        "joint {} left its error tube at {t:.4} s: error {:.4} rad, {:.4} rad/s, \
                         {:.3} rad/s^2 against {:.4}, {:.4}, {:.3}",
                        i + 1,
                        e[0].abs(),
                        e[1].abs(),
                        e[2].abs(),
                        tube.position,
                        tube.velocity,
                        tube.acceleration
                    ));
                }
            }
        }
        None
    }
}

fn trace_point(sim: &Simulator, t: f64, d: &[f64; 4], tau: &[f64]) -> TracePoint {
    let m = tau.len();
    TracePoint {
        t,
        position_error: (0..m).map(|i| d[0] - sim.q()[i]).collect(),
        velocity_error: (0..m).map(|i| d[1] - sim.qd()[i]).collect(),
        torque: tau.to_vec(),
        deflection: (0..m).map(|i| sim.deflection(i)).collect(),
    }
}

/// Every state finite and every controlled joint within 90 deg of the
/// desired angle at `t`; otherwise the run diverged.
fn on_track(sim: &Simulator, run: &Run, m: usize, t: f64) -> bool {
    let (q, want) = (sim.q(), run.trajectory.sample(t)[0]);
    q.iter().all(|v| v.is_finite())
        && q[..m]
            .iter()
            .all(|qi| (want - qi).abs() <= 90f64.to_radians())
}
