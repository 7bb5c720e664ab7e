//! The supervision of one drive: its limits, and the checks that turn a
//! breach into a reaction. Every check is a method of [`DriveLink`], so a
//! joint's supervision sits with its state.

use super::ReactionKind;
use super::drive_link::DriveLink;

/// What one drive's supervision allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Limits {
    /// The largest tracking error, deg.
    pub(super) max_error_deg: f64,
    /// The following-error window (deg) and how long the joint may be
    /// outside it (s).
    pub(super) following_error: (f64, f64),
    /// How long the drive may go without complete feedback before the
    /// watchdog reacts, s.
    pub(super) watchdog_s: f64,
    /// Heartbeat consumer timeout, s.
    pub(super) heartbeat_timeout: f64,
}

impl Limits {
    /// The watchdog window of `cycles` cycles of `period` s.
    pub(super) fn watchdog_window(cycles: u32, period: f64) -> f64 {
        // Less a microsecond, so exactly the configured cycles trips it in
        // virtual time despite rounding.
        f64::from(cycles) * period - 1e-6
    }
}

impl DriveLink {
    /// The tracking-error limit and the following-error window on this
    /// joint's error `err` (deg) at `now`: the reaction when either stops
    /// the loop.
    pub(super) fn supervise(&mut self, err: f64, now: f64) -> Result<(), ReactionKind> {
        if err > self.limits.max_error_deg {
            return Err(ReactionKind::TrackingError);
        }
        let (window, timeout) = self.limits.following_error;
        if err <= window {
            self.outside_since = None;
            return Ok(());
        }
        let since = *self.outside_since.get_or_insert(now);
        // Less a microsecond, as the watchdog, for rounding in virtual time.
        if now - since >= timeout - 1e-6 {
            return Err(ReactionKind::FollowingError);
        }
        Ok(())
    }

    /// The error tube on this cycle's errors `e` (position rad, velocity
    /// rad/s, acceleration rad/s^2; `None` where not measured this cycle):
    /// the largest excursion kept, and [`ReactionKind::TubeLeft`] once a
    /// measured error passes its half-width. Without a tube, only the
    /// excursion is kept.
    pub(super) fn supervise_tube(&mut self, e: [Option<f64>; 3]) -> Result<(), ReactionKind> {
        let e = e.map(|v| v.map_or(0.0, f64::abs));
        for (w, e) in self.excursion.iter_mut().zip(e) {
            *w = w.max(e);
        }
        match self.tube {
            Some(tube) if tube.ratio(e) > 1.0 => Err(ReactionKind::TubeLeft),
            _ => Ok(()),
        }
    }

    /// The largest excursion relative to the tube ([`mrr_control::Tube::ratio`]);
    /// `None` without a tube.
    pub(super) fn tube_ratio(&self) -> Option<f64> {
        self.tube.map(|t| t.ratio(self.excursion))
    }

    /// Whether the watchdog trips at `now`: no complete feedback used for
    /// its window.
    pub(super) fn starved(&self, now: f64) -> bool {
        now - self.fed_at >= self.limits.watchdog_s
    }

    /// Whether its heartbeat is overdue at `now`.
    pub(super) fn heartbeat_lost(&self, now: f64) -> bool {
        now - self.last_heartbeat > self.limits.heartbeat_timeout
    }
}
