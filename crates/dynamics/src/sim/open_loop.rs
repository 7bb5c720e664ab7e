//! Open-loop runs: motor torques that do not depend on the state.

use super::simulator::Simulator;

/// Motor torques that do not depend on the state: constant, or modulated
/// by `sin(2 pi f t)`, on top of an optional hold of the start's spring
/// torques (which balances gravity at rest).
#[derive(Debug, Clone, PartialEq)]
pub struct OpenLoop {
    /// Motor torques, motor side, N m.
    pub torque: Vec<f64>,
    /// Modulation frequency, Hz; `None`: constant.
    pub sine_hz: Option<f64>,
    /// Add the spring torque at the start over the ratio (motor side).
    pub hold: bool,
}

impl OpenLoop {
    /// Run `steps` steps of `sim` under these torques. `sample` sees the
    /// simulator, with this step's command applied, at every `every`-th
    /// step and at the last one (`steps` itself, after the last step).
    /// Refused: a torque vector that is not one value per joint.
    pub fn run(
        &self,
        sim: &mut Simulator,
        steps: u64,
        every: u64,
        mut sample: impl FnMut(&Simulator),
    ) -> Result<(), crate::Error> {
        let n = self.torque.len();
        if n != sim.joints().len() {
            return Err(crate::Error::WrongLength {
                what: "open-loop torques",
                given: n,
                joints: sim.joints().len(),
            });
        }
        let hold: Vec<f64> = (0..n)
            .map(|i| {
                if self.hold {
                    sim.spring_torque(i) / sim.joints()[i].ratio
                } else {
                    0.0
                }
            })
            .collect();
        let every = every.max(1);
        let mut cmd = vec![0.0; n];
        for k in 0..=steps {
            let t = sim.time();
            let m = self
                .sine_hz
                .map_or(1.0, |f| (std::f64::consts::TAU * f * t).sin());
            for i in 0..n {
                cmd[i] = hold[i] + self.torque[i] * m;
            }
            sim.set_motor_torque(&cmd);
            if k % every == 0 || k == steps {
                sample(sim);
            }
            if k < steps {
                sim.step();
                if let Some(what) = sim.non_finite() {
                    return Err(crate::Error::NonFinite {
                        what,
                        t: sim.time(),
                    });
                }
            }
        }
        Ok(())
    }
}
