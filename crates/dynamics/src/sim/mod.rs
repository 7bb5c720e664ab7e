//! A simulator of the whole robot with flexible joints: the coupled rigid
//! multibody on the link side, one motor per joint, fixed-step RK4.
//!
//! State per joint: link angle and velocity `q, q'`, motor angle and
//! velocity `theta_m, theta_m'` (motor side). Three more states integrate
//! the energy flows: work of the motors, energy dissipated by friction, and
//! work of the disturbance; so `E(t) - E(0) = W_motor - W_friction - W_dist`
//! is an identity that the integration error alone can break.
//!
//! Inputs (motor torques, disturbance torques) are held between calls, as a
//! zero-order hold between control updates. Motor torques are saturated at
//! each joint's peak torque when set.

mod config;
mod energy;
mod open_loop;
mod plant;
mod rk4;
mod simulator;
mod step_limit;
#[cfg(test)]
mod tests;

pub use config::{Reading, SensorConfig, SimConfig};
pub use energy::Energy;
pub use open_loop::OpenLoop;
pub use plant::{END_STOP_DAMPING_RATIO, EndStop, invert_spring};
pub use simulator::Simulator;
pub use step_limit::{RK4_RADIUS, StepLimit};
