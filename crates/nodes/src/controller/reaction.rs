//! What made the controller stop the drives, and the boot step that failed.

use super::boot::ENABLE_TIMEOUT;
use serde::Serialize;

/// What made the watchdog act.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReactionKind {
    /// Feedback missing for the configured number of cycles.
    MissingFeedback,
    /// A heartbeat was not seen within the timeout.
    HeartbeatLost,
    /// An EMCY arrived.
    Emergency,
    /// A drive reported fault.
    DriveFault,
    /// A drive left operation enabled by itself (its own watchdog, or a
    /// quick stop the controller did not ask for).
    DriveStopped,
    /// An SDO of the boot was aborted or unanswered.
    BootFailed,
    /// A joint's tracking error stayed outside the following-error window
    /// (CiA 402's [`FOLLOWING_ERROR_WINDOW`](mrr_canopen::od::entries::FOLLOWING_ERROR_WINDOW)) for longer than its time-out
    /// ([`FOLLOWING_ERROR_TIME_OUT`](mrr_canopen::od::entries::FOLLOWING_ERROR_TIME_OUT)). In cyclic
    /// synchronous torque mode the drive has no position demand, so the
    /// controller, which has it, watches the window.
    FollowingError,
    /// A joint's tracking error passed the largest allowed
    /// (`supervision.max_error_deg`).
    TrackingError,
    /// A drive's position left its software position limits
    /// ([`SOFTWARE_POSITION_LIMIT`](mrr_canopen::od::entries::SOFTWARE_POSITION_LIMIT)) and it quick-stopped (EMCY
    /// [`REFERENCE_LIMIT`](mrr_canopen::od::entries::error_code::REFERENCE_LIMIT)).
    PositionLimit,
    /// A joint's error (position, velocity or acceleration, as the
    /// controller measures them at its rate) left the error tube its
    /// bounds were proven over ([`ControlledJoint::tube`](crate::ControlledJoint::tube)):
    /// the law's bounds no longer hold.
    TubeLeft,
}

/// The watchdog's reaction: quick stop of every drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reaction {
    /// Why.
    pub kind: ReactionKind,
    /// The node that caused it.
    pub node: u8,
    /// When, s.
    pub at: f64,
    /// For a failed boot: the step that failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<BootFailure>,
}

/// The boot step a drive failed at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BootFailure {
    /// An SDO read of this object (index, subindex).
    SdoRead(u16, u8),
    /// An SDO write of this object.
    SdoWrite(u16, u8),
    /// The CiA 402 enable sequence did not reach operation enabled in time.
    Enable,
}

impl std::fmt::Display for BootFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BootFailure::SdoRead(i, s) => write!(f, "SDO read of 0x{i:04X}:{s:02X}"),
            BootFailure::SdoWrite(i, s) => write!(f, "SDO write of 0x{i:04X}:{s:02X}"),
            BootFailure::Enable => write!(
                f,
                "the CiA 402 enable sequence (not operation enabled within {ENABLE_TIMEOUT} s)"
            ),
        }
    }
}

impl std::fmt::Display for Reaction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match self.kind {
            ReactionKind::MissingFeedback => "feedback missing",
            ReactionKind::HeartbeatLost => "heartbeat lost",
            ReactionKind::Emergency => "EMCY received",
            ReactionKind::DriveFault => "drive fault",
            ReactionKind::DriveStopped => "drive left operation enabled",
            ReactionKind::BootFailed => "boot failed",
            ReactionKind::FollowingError => "following error",
            ReactionKind::TrackingError => "tracking error over the limit",
            ReactionKind::PositionLimit => "software position limit reached",
            ReactionKind::TubeLeft => "error tube left",
        };
        write!(f, "{kind} at node {} at {:.4} s", self.node, self.at)?;
        if let Some(step) = self.step {
            write!(f, " ({step})")?;
        }
        Ok(())
    }
}
