//! The simulator's settings and its sensors' readings.

/// Encoders and their noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Motor encoder counts per motor revolution.
    pub motor_counts_per_rev: u32,
    /// Link encoder counts per link revolution, if the joint has one.
    pub link_counts_per_rev: Option<u32>,
    /// Standard deviation of the noise added to each angle before it is
    /// quantised, rad.
    pub noise_std: f64,
}

impl SensorConfig {
    /// The default motor encoder's counts per revolution (20 bits).
    pub const DEFAULT_MOTOR_COUNTS_PER_REV: u32 = 1 << 20;
}

impl Default for SensorConfig {
    /// assumed: a 20-bit motor encoder (AKM motors ship with high-resolution
    /// feedback; the thesis does not say which), no link encoder, no noise.
    fn default() -> Self {
        SensorConfig {
            motor_counts_per_rev: Self::DEFAULT_MOTOR_COUNTS_PER_REV,
            link_counts_per_rev: None,
            noise_std: 0.0,
        }
    }
}

/// Simulator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Integration rate, Hz (RK4 step = 1 / rate).
    pub rate_hz: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Sensors.
    pub sensors: SensorConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            rate_hz: 10_000.0,
            seed: 0,
            sensors: SensorConfig::default(),
        }
    }
}

/// One sensor reading, preallocated by [`Reading::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// Simulation time, s.
    pub time: f64,
    /// Motor encoder counts, per joint.
    pub motor_counts: Vec<i64>,
    /// Link encoder counts, per joint (empty without link encoders).
    pub link_counts: Vec<i64>,
}

impl Reading {
    /// A reading for `n` joints.
    pub fn new(n: usize) -> Self {
        Reading {
            time: 0.0,
            motor_counts: vec![0; n],
            link_counts: Vec::with_capacity(n),
        }
    }
}
