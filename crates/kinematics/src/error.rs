//! Errors of model construction.

/// Why a kinematic model could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A module the model cannot represent (a prismatic joint, a joint
    /// off the serial chain).
    #[error("assembly `{assembly}`: module `{module}`: {reason}")]
    Unsupported {
        /// Assembly id.
        assembly: String,
        /// The module.
        module: String,
        /// Why.
        reason: String,
    },
    /// The assembly branches: kinematic chains, DH tables and a single tool
    /// need a serial chain from the base to one tool flange.
    #[error(
        "assembly `{assembly}` is not a serial chain: instance `{instance}` carries {children} children"
    )]
    NotSerial {
        /// Assembly id.
        assembly: String,
        /// The branching instance.
        instance: String,
        /// How many it carries.
        children: usize,
    },
    /// The chain does not end in a tool flange.
    #[error("assembly `{assembly}` does not end in a tool flange (it ends in `{instance}`)")]
    NoTool {
        /// Assembly id.
        assembly: String,
        /// The last instance.
        instance: String,
    },
    /// The chain has no joint.
    #[error("assembly `{assembly}` has no joint")]
    NoJoint {
        /// Assembly id.
        assembly: String,
    },
    /// A module with the joint role carries no joint data (a hand-built
    /// catalog; the loader never makes one).
    #[error("assembly `{assembly}`: module `{module}` has the joint role but no joint data")]
    NotAJointModule {
        /// Assembly id.
        assembly: String,
        /// Module name.
        module: String,
    },
    /// A joint's used output port has no range.
    #[error("joint `{joint}` of assembly `{assembly}`: output port `{port}` has no range")]
    NoRange {
        /// Assembly id.
        assembly: String,
        /// Joint instance.
        joint: String,
        /// Port name.
        port: String,
    },
    /// A joint value outside its range (a request, not a model fault).
    #[error(
        "joint {joint} = {value:.6} rad is outside its range [{lower:.6}, {upper:.6}] rad ({kind} joint)"
    )]
    OutsideRange {
        /// Joint instance.
        joint: String,
        /// The value, rad.
        value: f64,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
        /// `rotational` or `pivotal`.
        kind: &'static str,
    },
    /// A joint vector of the wrong length.
    #[error("{given} joint values given, the assembly has {dof} joints")]
    WrongLength {
        /// Values given.
        given: usize,
        /// The model's joints.
        dof: usize,
    },
}
