//! The boot: each drive is read (rated torque, encoder resolution) and
//! configured by SDO, one request outstanding per drive, each asked again
//! on a timeout; then NMT start.

use super::drive_link::DriveLink;
use super::{Controller, Phase, ReactionKind};
use crate::pdo::{RPDO1, TPDO1, TPDO2};
use embedded_can::Frame;
use mrr_canopen::od::entries::{
    COMMUNICATION_CYCLE_PERIOD, MODES_OF_OPERATION, MOTOR_RATED_TORQUE, Object,
    POSITION_ENCODER_RESOLUTION, PRODUCER_HEARTBEAT_TIME, RPDO, SOFTWARE_POSITION_LIMIT, TPDO,
};
use mrr_canopen::od::{SdoResponse, sdo_decode_response, sdo_download_request, sdo_upload_request};
use mrr_canopen::{CanFrame, Message, NmtCommand, cob};

/// How long the controller waits for an SDO response before asking again,
/// s, unless configured: the emulated drives answer within a frame time.
pub const SDO_TIMEOUT: f64 = 0.01;
/// Requests per SDO before the boot fails.
pub(super) const SDO_TRIES: u8 = 5;
/// How long the drives may take from NMT start to operation enabled, s.
pub(super) const ENABLE_TIMEOUT: f64 = 0.5;

/// Cyclic synchronous torque, the mode of operation the boot sets.
const CST: u32 = 10;

/// One step of the boot: read a drive's object, or write one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum BootStep {
    Read(Object),
    Write(Object, u32),
}

impl BootStep {
    fn object(self) -> Object {
        let (BootStep::Read(o) | BootStep::Write(o, _)) = self;
        o
    }

    /// This step, as a failure to report.
    fn failure(self) -> super::BootFailure {
        let o = self.object();
        match self {
            BootStep::Read(_) => super::BootFailure::SdoRead(o.index, o.sub),
            BootStep::Write(..) => super::BootFailure::SdoWrite(o.index, o.sub),
        }
    }

    /// The SDO request of this step.
    fn request(self) -> [u8; 8] {
        match self {
            BootStep::Read(o) => sdo_upload_request(o.index, o.sub),
            BootStep::Write(o, v) => sdo_download_request(o.index, o.sub, v, o.data_type.size())
                .expect("boot objects are of 1, 2 or 4 bytes"),
        }
    }
}

/// How far one drive's boot has got.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct BootProgress {
    /// The step under way.
    pub(super) step: usize,
    /// Its request is out, unanswered.
    pub(super) sent: bool,
    /// When to ask again, s.
    pub(super) deadline: f64,
    /// Requests of this step so far.
    pub(super) tries: u8,
}

/// What the boot reads before it configures: the rated torque that target
/// torques are per mille of (mN m) and the encoder counts per motor
/// revolution.
const READS: [Object; 2] = [MOTOR_RATED_TORQUE, POSITION_ENCODER_RESOLUTION[1]];

/// Boot steps: the reads; CST mode; RPDO1 and TPDO1 mapped; the heartbeat;
/// TPDO2 (the link encoder, or as many writes disabling it); the software
/// position limits; the cycle period.
pub(super) const BOOT_STEPS: usize =
    READS.len() + 1 + RPDO1.count() + 2 + TPDO1.count() + 2 + 1 + TPDO2.count() + 2 + 3;

impl DriveLink {
    /// Boot step `k` of this drive: the reads, the fixed configuration,
    /// then the cycle period (`period` s, written in us), so each drive can
    /// refuse a command that missed its SYNC.
    pub(super) fn boot_step(&self, k: usize, period: f64) -> BootStep {
        if let Some(&o) = READS.get(k) {
            return BootStep::Read(o);
        }
        let link = self.link;
        let [_, min, max] = SOFTWARE_POSITION_LIMIT;
        let heartbeat_ms = u32::from(crate::HEARTBEAT_MS);
        let (object, value) = std::iter::once((MODES_OF_OPERATION, CST))
            .chain(RPDO1.writes(RPDO, 0))
            .chain(TPDO1.writes(TPDO, 0))
            .chain(std::iter::once((PRODUCER_HEARTBEAT_TIME, heartbeat_ms)))
            // Without the link encoder, TPDO2 is left unmapped by as many
            // writes, so every drive boots in as many steps.
            .chain(TPDO2.writes(TPDO, 1).map(move |w| match link {
                true => w,
                false => (TPDO.mapping_count(1), 0),
            }))
            .chain([
                (min, self.soft_limit(0) as u32),
                (max, self.soft_limit(1) as u32),
                (COMMUNICATION_CYCLE_PERIOD, (period * 1e6).round() as u32),
            ])
            .nth(k - READS.len())
            .expect("a boot step below BOOT_STEPS");
        BootStep::Write(object, value)
    }

    /// The software position limit (`end` 0: min, 1: max) in the drive's
    /// motor counts: [`super::SOFT_LIMIT_DEG`] inside the range, times the
    /// ratio (the position counts the motor, `N (q + delta)`); the widest
    /// value without a range, or with one too narrow for the margin.
    fn soft_limit(&self, end: usize) -> i32 {
        let widest = [i32::MIN, i32::MAX][end];
        let Some([lo, hi]) = self.range else {
            return widest;
        };
        let m = super::SOFT_LIMIT_DEG.to_radians();
        if hi - lo <= 2.0 * m || self.counts_per_rad <= 0.0 {
            return widest;
        }
        let q = [lo + m, hi - m][end];
        let counts = (q * self.ratio * self.counts_per_rad).round();
        counts.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
    }
}

impl Controller {
    /// The boot at `now`: each drive's next request, the repeats of those
    /// unanswered, and NMT start once every drive is configured.
    pub(super) fn boot_tick(&mut self, now: f64, out: &mut Vec<CanFrame>) {
        for (i, d) in self.drives.iter_mut().enumerate() {
            if !d.boot.sent && d.boot.step < BOOT_STEPS {
                let req = d.boot_step(d.boot.step, self.period).request();
                out.push(
                    CanFrame::standard((cob::SDO_RX + i as u32 + 1) as u16, &req)
                        .expect("valid SDO"),
                );
                d.boot.sent = true;
                d.boot.tries += 1;
                d.boot.deadline = now + self.sdo_timeout;
            }
        }
        // An unanswered request is sent again (an expedited download
        // is idempotent), up to SDO_TRIES times in all.
        for i in 0..self.drives.len() {
            let d = &mut self.drives[i];
            if d.boot.sent && now > d.boot.deadline {
                if d.boot.tries < SDO_TRIES {
                    d.boot.sent = false;
                } else {
                    let step = d.boot_step(d.boot.step, self.period).failure();
                    self.react_at(ReactionKind::BootFailed, i as u8 + 1, now, Some(step));
                }
            }
        }
        if self.drives.iter().all(|d| d.boot.step == BOOT_STEPS) {
            out.push(
                Message::Nmt {
                    command: NmtCommand::Start,
                    node: 0,
                }
                .encode(),
            );
            self.phase = Phase::Enable;
            self.enable_since = now;
            self.next_sync = now + self.period;
            self.drives.iter_mut().for_each(|d| d.last_heartbeat = now);
        }
    }

    /// Drive `i`'s SDO answer `f` at `now`, during the boot.
    pub(super) fn on_sdo(&mut self, i: usize, f: &CanFrame, now: f64) {
        let d = &mut self.drives[i];
        if !d.boot.sent {
            // A late answer to a request already repeated: ignored.
            return;
        }
        let step = d.boot_step(d.boot.step.min(BOOT_STEPS - 1), self.period);
        let o = step.object();
        let next = |d: &mut DriveLink| {
            d.boot.step += 1;
            d.boot.sent = false;
            d.boot.tries = 0;
        };
        match (
            step,
            sdo_decode_response(f.raw_id(), f.data(), o.index, o.sub),
        ) {
            (BootStep::Write(..), Ok(SdoResponse::Downloaded)) => next(d),
            (BootStep::Read(o), Ok(SdoResponse::Uploaded(v, _)))
                if o == MOTOR_RATED_TORQUE && v > 0 =>
            {
                d.rated = f64::from(v) / 1000.0;
                next(d);
            }
            (BootStep::Read(o), Ok(SdoResponse::Uploaded(v, _)))
                if o == POSITION_ENCODER_RESOLUTION[1] && v > 0 =>
            {
                d.counts_per_rad = f64::from(v) / std::f64::consts::TAU;
                next(d);
            }
            // The drive refused, or gave a value we cannot use (a zero
            // rated torque or resolution): configuration cannot go on.
            (_, Ok(_)) => {
                let node = d.node;
                self.react_at(ReactionKind::BootFailed, node, now, Some(step.failure()));
            }
            // Not an answer to the outstanding request (a stale or
            // garbled frame): ignored; the timeout asks again.
            (_, Err(_)) => self.bad_frames += 1,
        }
    }
}
