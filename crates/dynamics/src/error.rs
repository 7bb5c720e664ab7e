//! Errors of the dynamics crate.

/// Why a dynamics operation failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A joint of the model is not a joint module of the catalog.
    #[error("joint `{joint}`: module `{module}` is not a joint module of the catalog")]
    NotAJoint {
        /// Joint instance.
        joint: String,
        /// Module name.
        module: String,
    },
    /// A CSV file is malformed.
    #[error("{file}:{line}: {message}")]
    Csv {
        /// File name.
        file: String,
        /// Line, from 1.
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// Data that cannot determine the fit.
    #[error("{what}: {why}")]
    Degenerate {
        /// Which fit.
        what: &'static str,
        /// Why.
        why: String,
    },
    /// A per-joint vector of the wrong length.
    #[error("{what}: {given} values for {joints} joints")]
    WrongLength {
        /// Which vector.
        what: &'static str,
        /// Values given.
        given: usize,
        /// Joints of the plant.
        joints: usize,
    },
    /// The state turned non-finite: the step was too long for the plant,
    /// or the inputs drove it beyond what it can represent.
    #[error("the simulated {what} turned non-finite at t = {t} s")]
    NonFinite {
        /// Which part of the state.
        what: &'static str,
        /// When, s.
        t: f64,
    },
}
