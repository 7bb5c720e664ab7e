//! What the control cycle asks of the bus, and the refusal of a rate it
//! cannot carry.
//!
//! One cycle is a SYNC (0 bytes), one TPDO1 per drive (statusword,
//! position, torque, 8 bytes) and, for a drive under the robust law, a
//! TPDO2 (the link encoder, 4 bytes): the feedback, which must all arrive
//! before the controller computes at [`COMPUTE_AT`] of the period; then one
//! RPDO1 per drive (controlword and target torque, 4 bytes), which must all
//! arrive before the next SYNC. A rate is refused when either phase's
//! frames cannot fit in its window even without a single stuff bit
//! (can.md's lower bound): no bus can carry it. The worst case with full
//! stuffing is reported beside it. Heartbeats (1 byte per drive every
//! [`HEARTBEAT_S`]) are left out of the windows: they can delay one cycle,
//! which the deadline count then shows.

use crate::Error;
use mrr_canopen::{min_bits, worst_case_bits};

/// The heartbeat period the boot writes to
/// [`PRODUCER_HEARTBEAT_TIME`](mrr_canopen::od::entries::PRODUCER_HEARTBEAT_TIME), s.
pub const HEARTBEAT_S: f64 = 0.1;

/// When in the period the controller computes, as a fraction of it: the
/// feedback window is `[0, COMPUTE_AT)`, the command window the rest.
pub const COMPUTE_AT: f64 = 0.7;

/// The bits of one control cycle's two phases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleLoad {
    /// Frames per cycle.
    pub frames: usize,
    /// SYNC and feedback bits: without stuffing, and at worst.
    pub feedback_bits: (u32, u32),
    /// Command bits: without stuffing, and at worst.
    pub command_bits: (u32, u32),
}

impl CycleLoad {
    /// The cycle of `drives` drives, `link` of them also sending TPDO2.
    pub fn of(drives: usize, link: usize) -> CycleLoad {
        let (d, l) = (drives as u32, link as u32);
        let worst = |s| worst_case_bits(s, false);
        CycleLoad {
            frames: 1 + 2 * drives + link,
            feedback_bits: (
                min_bits(0) + d * min_bits(8) + l * min_bits(4),
                worst(0) + d * worst(8) + l * worst(4),
            ),
            command_bits: (d * min_bits(4), d * worst(4)),
        }
    }

    /// The highest control rate whose phases fit their windows at
    /// `bitrate` without stuffing, Hz.
    pub fn max_rate(&self, bitrate: f64) -> f64 {
        let fb = COMPUTE_AT * bitrate / f64::from(self.feedback_bits.0);
        let cmd = (1.0 - COMPUTE_AT) * bitrate / f64::from(self.command_bits.0.max(1));
        fb.min(cmd)
    }

    /// Refuse `rate_hz` if a phase's frames cannot fit its window at
    /// `bitrate`, naming the bus time each needs and the highest rate that
    /// fits.
    pub fn check(&self, rate_hz: f64, bitrate: f64) -> Result<(), Error> {
        let max = self.max_rate(bitrate);
        if rate_hz <= max {
            return Ok(());
        }
        let us = |bits: u32| f64::from(bits) / bitrate * 1e6;
        let period = 1e6 / rate_hz;
        Err(Error::Config {
            name: "rate_hz",
            why: format!(
                "{rate_hz} Hz does not fit the bus at {bitrate} bit/s: SYNC and feedback need {:.0} us ({:.0} us with worst-case stuffing) of the {:.0} us before the controller computes, the commands {:.0} us ({:.0} us) of the {:.0} us after; the highest rate that fits is {:.0} Hz",
                us(self.feedback_bits.0),
                us(self.feedback_bits.1),
                COMPUTE_AT * period,
                us(self.command_bits.0),
                us(self.command_bits.1),
                (1.0 - COMPUTE_AT) * period,
                max.floor()
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thesis_cycle_matches_can_md_and_six_drives_do_not_fit_1_khz() {
        // can.md: SYNC + 3 commands of 4 bytes + 3 feedbacks of 8 bytes,
        // worst case 55 + 3 x 95 + 3 x 135 = 745 us at 1 Mbit/s.
        let c = CycleLoad::of(3, 0);
        assert_eq!(c.feedback_bits.1 + c.command_bits.1, 745);
        assert_eq!(c.feedback_bits.0 + c.command_bits.0, 47 + 3 * 79 + 3 * 111);
        assert_eq!(c.frames, 7);
        assert!(c.check(1000.0, 1e6).is_ok());
        // The robust law adds three TPDO2: 617 us of feedback still fits
        // the 700 us window.
        assert!(CycleLoad::of(3, 3).check(1000.0, 1e6).is_ok());
        // Six drives: 474 us of commands do not fit 300 us; the window of
        // 0.3 / 474 us holds up to 632 Hz.
        let six = CycleLoad::of(6, 0);
        let e = six.check(1000.0, 1e6).unwrap_err().to_string();
        assert!(
            e.contains("commands 474 us") && e.contains("highest rate that fits is 632 Hz"),
            "{e}"
        );
        assert!(six.check(632.0, 1e6).is_ok() && six.check(633.0, 1e6).is_err());
    }
}
