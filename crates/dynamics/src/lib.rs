//! Dynamics of modular robots: rigid-body dynamics of any assembly's model
//! ([`Rigid`]: RNEA, CRBA, gravity, Coriolis, forward dynamics, with a
//! payload at the tool), the harmonic-drive flexible joint of thesis
//! chapter 3 ([`FlexJoint`]), a fixed-step RK4 simulator of the whole
//! coupled robot ([`Simulator`]), and the calibration fits of section 3.2
//! ([`calib`]). Nothing here allocates per call of the dynamics.
//!
//! ```
//! use mrr_dynamics::{Payload, Rigid};
//! let catalog = mrr_catalog::embedded().unwrap();
//! let asm = mrr_assembly::resolve(&catalog, "puma").unwrap();
//! let model = mrr_kinematics::Model::new(&asm).unwrap();
//! let mut dynamics = Rigid::new(&model, Some(&Payload::point(Payload::THESIS_WRIST_KG)));
//! let mut g = [0.0; 3];
//! dynamics.gravity_torques(&[0.0, 0.5, 0.0], &mut g);
//! assert!(g[1].abs() > 10.0); // the shoulder holds the arm and the wrist
//! ```

pub mod calib;
mod error;
mod flex;
mod rigid;
mod sim;

pub use error::Error;
pub use flex::{FlexJoint, Friction, LINK_V_SMOOTH, MOTOR_V_SMOOTH};
pub use rigid::{G0, Payload, Rigid, cholesky_solve};
pub use sim::{
    END_STOP_DAMPING_RATIO, EndStop, Energy, OpenLoop, RK4_RADIUS, Reading, SensorConfig,
    SimConfig, Simulator, StepLimit, invert_spring,
};

use mrr_catalog::Catalog;
use mrr_kinematics::Model;

/// The flexible joints of a model, from the catalog's joint modules.
pub fn flex_joints(model: &Model, catalog: &Catalog) -> Result<Vec<FlexJoint>, Error> {
    model
        .joints
        .iter()
        .map(|j| {
            catalog
                .module(&j.module)
                .and_then(FlexJoint::from_module)
                .ok_or_else(|| Error::NotAJoint {
                    joint: j.name.clone(),
                    module: j.module.clone(),
                })
        })
        .collect()
}
