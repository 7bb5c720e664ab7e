//! The plant's energy and its flows: the balance a run is checked by.

/// Energy of the plant and its flows since the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Link kinetic energy `q'^T M q' / 2`.
    pub link_kinetic: f64,
    /// Motor kinetic energy `sum J_m theta_m'^2 / 2`.
    pub motor_kinetic: f64,
    /// Gravity potential energy.
    pub potential: f64,
    /// Spring energy of the flexsplines.
    pub spring: f64,
    /// Energy stored in end-stop contacts.
    pub end_stop: f64,
    /// Work done by the motors.
    pub motor_work: f64,
    /// Energy dissipated by friction.
    pub dissipated: f64,
    /// Work done against the disturbance torques.
    pub disturbance_work: f64,
}

impl Energy {
    /// Stored energy.
    pub fn stored(&self) -> f64 {
        self.link_kinetic + self.motor_kinetic + self.potential + self.spring + self.end_stop
    }

    /// How far the run from `start` to `self` misses the energy balance
    /// `E(t) - E(0) = W_motor - W_friction - W_disturbance`, J: zero up to
    /// the integrator's error.
    pub fn balance_error(&self, start: &Energy) -> f64 {
        self.stored() - start.stored() - (self.motor_work - self.dissipated - self.disturbance_work)
    }
}
