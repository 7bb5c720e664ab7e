//! An emulated CiA 402 drive node: NMT slave, SDO server on its object
//! dictionary, RPDO1 in and TPDO1 (and TPDO2 once mapped) out on every
//! SYNC, each by the mapping a master wrote into its dictionary (the
//! controller writes [`crate::pdo`]'s), heartbeat producer, EMCY on a
//! fault.
//!
//! Stale commands: a target torque takes effect at the SYNC after it
//! arrives and only for that cycle. A cycle without a fresh RPDO applies
//! zero torque; three in a row make the drive quick-stop on its own.
//!
//! LSS (CiA 305): every drive is an LSS slave with its identity as the
//! address. A drive built [`unconfigured`](DriveNode::unconfigured) has
//! node id 0xFF and speaks LSS only (no heartbeat, SDO, PDO or NMT) until a
//! master gives it a node id and switches it back to waiting; it then
//! resets communication with that id and sends its boot-up.

use embedded_can::Frame;
use mrr_canopen::cia402::{Drive, State};
use mrr_canopen::lss::{self, Address, LssSlave};
use mrr_canopen::od::entries::{
    ADDITIONAL_POSITION_ACTUAL_VALUE, COMMUNICATION_CYCLE_PERIOD, CONTROLWORD, ERROR_CODE,
    ERROR_REGISTER, IDENTITY, MODES_OF_OPERATION, MODES_OF_OPERATION_DISPLAY,
    POSITION_ACTUAL_VALUE, POSITION_ENCODER_RESOLUTION, RPDO, SOFTWARE_POSITION_LIMIT, STATUSWORD,
    TARGET_TORQUE, TORQUE_ACTUAL_VALUE, TPDO, VELOCITY_ACTUAL_VALUE, error_code,
};
use mrr_canopen::od::{ObjectDictionary, drive_dictionary};
use mrr_canopen::pdo::PdoMap;
use mrr_canopen::{CanFrame, HeartbeatState, Message, NmtCommand, cob};

/// Missed command cycles after which the drive quick-stops by itself, unless
/// set otherwise with [`DriveNode::with_missed_limit`].
pub const MISSED_LIMIT: u32 = 3;

/// The EMCY and [`ERROR_CODE`] code of an emulated overcurrent (CiA 301's
/// continuous over-current).
pub const EMCY_OVERCURRENT: u16 = error_code::CONTINUOUS_OVER_CURRENT;

/// The EMCY code a drive sends when its position leaves the software
/// position limits ([`SOFTWARE_POSITION_LIMIT`]) and it quick-stops (CiA
/// 402's reference limit).
pub const EMCY_POSITION_LIMIT: u16 = error_code::REFERENCE_LIMIT;

/// NMT state of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nmt {
    /// Pre-operational: SDO only.
    PreOperational,
    /// Operational: PDOs too.
    Operational,
    /// Stopped.
    Stopped,
}

/// One emulated drive.
#[derive(Debug, Clone)]
pub struct DriveNode {
    /// CANopen node id ([`lss::UNCONFIGURED`] while it has none).
    pub node: u8,
    /// Its LSS slave (CiA 305), addressed by its identity.
    pub lss: LssSlave,
    /// Its object dictionary.
    pub od: ObjectDictionary,
    /// CiA 402 state machine.
    pub cia402: Drive,
    /// NMT state.
    pub nmt: Nmt,
    rated_torque: f64,
    counts_per_rad: f64,
    fresh: bool,
    fresh_at: f64,
    last_sync: f64,
    /// The SYNC time and motor position (counts) of the last sample, from
    /// which [`VELOCITY_ACTUAL_VALUE`] is differenced.
    sampled: Option<(f64, i64)>,
    stale: u64,
    missed: u32,
    missed_limit: u32,
    bad_frames: u64,
    applied: f64,
    next_heartbeat: f64,
    heartbeat_period: f64,
    silent: bool,
    /// Whether it serves SDO (a faulty node may answer LSS only).
    sdo: bool,
    /// NMT reset node commands it has been sent.
    resets: u32,
}

impl DriveNode {
    /// A drive for a motor of `rated_torque` N m with a `counts_per_rev` encoder.
    pub fn new(node: u8, rated_torque: f64, counts_per_rev: u32) -> Self {
        let mut od = drive_dictionary(node, (rated_torque * 1000.0).round() as u32);
        od.set_value(POSITION_ENCODER_RESOLUTION[1], counts_per_rev);
        let lss = LssSlave::new(identity_of(&od), Some(node));
        DriveNode {
            node,
            lss,
            od,
            cia402: Drive::new(),
            nmt: Nmt::PreOperational,
            rated_torque,
            counts_per_rad: f64::from(counts_per_rev) / std::f64::consts::TAU,
            fresh: false,
            fresh_at: 0.0,
            last_sync: 0.0,
            sampled: None,
            stale: 0,
            missed: 0,
            missed_limit: MISSED_LIMIT,
            bad_frames: 0,
            applied: 0.0,
            next_heartbeat: 0.0,
            heartbeat_period: 0.1,
            silent: false,
            sdo: true,
            resets: 0,
        }
    }

    /// The drive with identity `address` (its [`IDENTITY`] object and its
    /// LSS address).
    pub fn with_identity(mut self, address: Address) -> Self {
        let [_, vendor, product, revision, serial] = IDENTITY;
        for (o, v) in [vendor, product, revision, serial]
            .into_iter()
            .zip(address.parts())
        {
            self.od.set_value(o, v);
        }
        self.lss = LssSlave::new(address, self.lss.node_id());
        self
    }

    /// The drive booted without a node id (0xFF): LSS only until a master
    /// configures it.
    pub fn unconfigured(mut self) -> Self {
        self.lss = LssSlave::new(self.lss.address(), None);
        self.node = lss::UNCONFIGURED;
        self
    }

    /// A faulty drive that answers LSS but never SDO (to test a master's
    /// refusal of it).
    pub fn without_sdo(mut self) -> Self {
        self.sdo = false;
        self
    }

    /// Whether it has a node id.
    pub fn configured(&self) -> bool {
        self.lss.node_id().is_some()
    }

    /// Take node id `node` (reset communication): the PDOs' COB-IDs follow
    /// it, NMT is pre-operational, and the boot-up message goes out.
    fn take_node_id(&mut self, node: u8, out: &mut Vec<CanFrame>) {
        for (params, cobs) in [(RPDO, cob::RPDO), (TPDO, cob::TPDO)] {
            for (p, base) in (0..4u8).zip(cobs) {
                self.od.set_value(params.cob_id(p), base + u32::from(node));
            }
        }
        self.node = node;
        self.nmt = Nmt::PreOperational;
        out.push(
            Message::Heartbeat {
                node,
                state: HeartbeatState::BootUp,
            }
            .encode(),
        );
    }

    /// An LSS request: the answer, and the node id it activates.
    fn receive_lss(&mut self, f: &CanFrame, out: &mut Vec<CanFrame>) {
        let o = self.lss.receive(f.data());
        if let Some(reply) = o.reply {
            out.push(CanFrame::standard(lss::SLAVE_TO_MASTER, &reply).expect("valid LSS frame"));
        }
        if let Some(id) = o.activate {
            self.take_node_id(id, out);
        }
    }

    /// Quick-stop after `cycles` SYNCs without a fresh command (at least 1).
    /// Match the controller's watchdog, so neither side gives up first on a
    /// lossy bus.
    pub fn with_missed_limit(mut self, cycles: u32) -> Self {
        self.missed_limit = cycles.max(1);
        self
    }

    /// Commands refused at a SYNC as older than one cycle period.
    pub fn stale_commands(&self) -> u64 {
        self.stale
    }

    /// RPDOs received that did not fit the mapping.
    pub fn bad_frames(&self) -> u64 {
        self.bad_frames
    }

    /// The motor torque the drive applies now, N m.
    pub fn applied_torque(&self) -> f64 {
        self.applied
    }

    /// NMT reset node commands it has been sent (each restarts its
    /// application: power stage off, no torque).
    pub fn resets(&self) -> u32 {
        self.resets
    }

    /// A fault in the drive (an overcurrent, say): EMCY and fault reaction.
    pub fn fail(&mut self, out: &mut Vec<CanFrame>) {
        self.fault(EMCY_OVERCURRENT, out);
    }

    /// Enter fault with error `code`: torque off, the code in
    /// [`ERROR_CODE`], the [`ERROR_REGISTER`] set, and an EMCY with the code.
    fn fault(&mut self, code: u16, out: &mut Vec<CanFrame>) {
        self.cia402.fault();
        self.cia402.fault_reaction_done();
        self.applied = 0.0;
        self.od.set_value(ERROR_CODE, u32::from(code));
        self.od.set_value(ERROR_REGISTER, 0x01);
        self.show_state();
        out.push(
            Message::Emcy {
                node: self.node,
                code,
                register: 0x01,
            }
            .encode(),
        );
    }

    /// Apply a controlword, from an RPDO or an SDO write alike, and show
    /// the state it leads to in the [`STATUSWORD`] at once. Leaving fault clears the
    /// error code and register.
    fn control(&mut self, cw: u16) {
        let was_fault = self.cia402.state() == State::Fault;
        self.cia402.apply(cw);
        if was_fault && self.cia402.state() != State::Fault {
            self.od.set_value(ERROR_CODE, 0);
            self.od.set_value(ERROR_REGISTER, 0);
        }
        self.show_state();
    }

    /// The state machine's state in the statusword.
    fn show_state(&mut self) {
        self.od
            .set_value(STATUSWORD, u32::from(self.cia402.state().statusword()));
    }

    /// The actual values a master reads: statusword, position, torque and
    /// the link encoder, as they are now.
    fn refresh(&mut self, (motor_angle, link_angle): (f64, f64)) {
        self.show_state();
        self.od.set_value(
            POSITION_ACTUAL_VALUE,
            ((motor_angle * self.counts_per_rad).round() as i64 as i32) as u32,
        );
        self.od.set_value(
            TORQUE_ACTUAL_VALUE,
            u32::from((self.applied / self.rated_torque * 1000.0).round() as i16 as u16),
        );
        self.od.set_value(
            ADDITIONAL_POSITION_ACTUAL_VALUE[1],
            ((link_angle * self.counts_per_rad).round() as i64 as i32) as u32,
        );
    }

    /// The node goes silent (unplugged): it neither answers nor sends.
    pub fn go_silent(&mut self) {
        self.silent = true;
        self.applied = 0.0;
    }

    /// Handle a frame received at `now` (s); replies go to `out`.
    /// `angles` are the plant's current motor and link angles (rad) for the TPDOs.
    pub fn receive(&mut self, f: &CanFrame, now: f64, angles: (f64, f64), out: &mut Vec<CanFrame>) {
        if self.silent {
            return;
        }
        let id = f.raw_id();
        if id == u32::from(lss::MASTER_TO_SLAVE) {
            return self.receive_lss(f, out);
        }
        if !self.configured() {
            return;
        }
        let n = u32::from(self.node);
        match Message::decode(f) {
            Ok(Some(Message::Nmt { command, node })) if node == 0 || node == self.node => {
                self.nmt = match command {
                    NmtCommand::Start => Nmt::Operational,
                    NmtCommand::Stop => Nmt::Stopped,
                    NmtCommand::PreOperational => Nmt::PreOperational,
                    NmtCommand::ResetNode | NmtCommand::ResetCommunication => {
                        if command == NmtCommand::ResetNode {
                            // The application restarts: power stage off,
                            // no torque, as a drive comes out of reset.
                            self.resets += 1;
                            self.applied = 0.0;
                            self.cia402
                                .apply(mrr_canopen::cia402::controlword::DISABLE_VOLTAGE);
                        }
                        // A node id configured by LSS takes effect now.
                        match self.lss.reset_communication() {
                            Some(new) if new != self.node => self.take_node_id(new, out),
                            Some(_) => {}
                            // Unconfigured by LSS: back to LSS only.
                            None => self.node = lss::UNCONFIGURED,
                        }
                        Nmt::PreOperational
                    }
                };
            }
            Ok(Some(Message::Sync)) if self.nmt == Nmt::Operational => {
                self.on_sync(now, angles, out)
            }
            _ => {}
        }
        if id == cob::SDO_RX + n && self.nmt != Nmt::Stopped && self.sdo {
            // A master reads the values as they are now, not as of the last
            // SYNC; a controlword it writes takes effect at once.
            self.refresh(angles);
            let before = self.od.value(CONTROLWORD).unwrap_or(0);
            let r = self.od.serve_sdo(f.data());
            let [lo, hi] = CONTROLWORD.index.to_le_bytes();
            let wrote_cw = f.data().first().is_some_and(|c| c & 0xE0 == 0x20)
                && f.data().get(1..4) == Some(&[lo, hi, CONTROLWORD.sub][..])
                && r[0] == 0x60;
            if wrote_cw {
                let cw = self.od.value(CONTROLWORD).unwrap_or(before) as u16;
                self.control(cw);
            }
            // The mode written (checked: 0, 8, 9 or 10) is the mode in
            // effect, which the display shows.
            let mode = self.od.value(MODES_OF_OPERATION).unwrap_or(0);
            self.od.set_value(MODES_OF_OPERATION_DISPLAY, mode);
            out.push(CanFrame::standard((cob::SDO_TX + n) as u16, &r).expect("valid SDO frame"));
        } else if id == cob::RPDO[0] + n && self.nmt == Nmt::Operational {
            match PdoMap::from_dictionary(&self.od, RPDO.mapping_index(0)) {
                Ok(map) if map.unpack(id, f.data(), &mut self.od).is_ok() => {
                    let cw = self.od.value(CONTROLWORD).unwrap_or(0) as u16;
                    self.control(cw);
                    self.fresh = true;
                    self.fresh_at = now;
                }
                // Wrong length for the mapping: ignored, counted; the cycle
                // goes without a fresh command.
                _ => self.bad_frames += 1,
            }
        }
    }

    fn on_sync(
        &mut self,
        now: f64,
        (motor_angle, link_angle): (f64, f64),
        out: &mut Vec<CanFrame>,
    ) {
        // The command of the last cycle takes effect now, once. With a cycle
        // period configured, a command older than one period was meant
        // for a SYNC this drive never heard: it is stale, and refused.
        let period = self.od.value(COMMUNICATION_CYCLE_PERIOD).unwrap_or(0);
        self.last_sync = now;
        if self.fresh && period > 0 && now - self.fresh_at > f64::from(period) * 1e-6 {
            self.fresh = false;
            self.stale += 1;
        }
        if self.cia402.state() == State::QuickStopActive {
            self.cia402.quick_stop_done();
        }
        let counts = (motor_angle * self.counts_per_rad).round() as i64;
        self.sample_velocity(now, counts);
        // Software position limits on the position this SYNC
        // samples: outside them, quick stop before the end stop, with an
        // EMCY saying why; no torque from this SYNC on.
        let limit =
            |end: usize| i64::from(self.od.value(SOFTWARE_POSITION_LIMIT[end]).unwrap_or(0) as i32);
        if self.cia402.torque_enabled() && (counts < limit(1) || counts > limit(2)) {
            self.control(mrr_canopen::cia402::controlword::QUICK_STOP);
            self.fresh = false;
            out.push(
                Message::Emcy {
                    node: self.node,
                    code: EMCY_POSITION_LIMIT,
                    register: 0x01,
                }
                .encode(),
            );
        }
        if self.cia402.torque_enabled() && self.fresh {
            let per_mille = self.od.value(TARGET_TORQUE).unwrap_or(0) as u16 as i16;
            self.applied = f64::from(per_mille) / 1000.0 * self.rated_torque;
            self.missed = 0;
        } else {
            self.applied = 0.0;
            if self.cia402.torque_enabled() {
                self.missed += 1;
                if self.missed >= self.missed_limit {
                    self.control(mrr_canopen::cia402::controlword::QUICK_STOP);
                }
            }
        }
        self.fresh = false;
        self.refresh((motor_angle, link_angle));
        self.send_tpdos(out);
    }

    /// Velocity actual value, counts/s: the encoder (at `counts` now)
    /// differenced between SYNCs, as a drive estimates it; 0 at the first
    /// sample.
    fn sample_velocity(&mut self, now: f64, counts: i64) {
        let velocity = match self.sampled {
            Some((t, c)) if now > t => (counts - c) as f64 / (now - t),
            _ => 0.0,
        };
        self.sampled = Some((now, counts));
        let velocity = velocity
            .round()
            .clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32;
        self.od.set_value(VELOCITY_ACTUAL_VALUE, velocity as u32);
    }

    /// TPDO1 always; TPDO2 once a mapping is configured (the link encoder).
    fn send_tpdos(&mut self, out: &mut Vec<CanFrame>) {
        for k in 0..2u8 {
            match PdoMap::from_dictionary(&self.od, TPDO.mapping_index(k)) {
                Ok(map)
                    if k == 0 || self.od.value(TPDO.mapping_count(k)).is_some_and(|n| n > 0) =>
                {
                    let mut data = [0u8; 8];
                    let len = map.pack(&self.od, &mut data);
                    out.push(
                        CanFrame::standard(
                            (cob::TPDO[usize::from(k)] + u32::from(self.node)) as u16,
                            &data[..len],
                        )
                        .expect("valid PDO"),
                    );
                }
                _ => {}
            }
        }
    }

    /// Produce the heartbeat when due.
    pub fn tick(&mut self, now: f64, out: &mut Vec<CanFrame>) {
        // SYNC loss: no SYNC for 1.5 cycle periods, the torque held since
        // the last one is stale. Off until the next SYNC brings a command.
        let period = self.od.value(COMMUNICATION_CYCLE_PERIOD).unwrap_or(0);
        if self.applied != 0.0 && period > 0 && now - self.last_sync > 1.5e-6 * f64::from(period) {
            self.applied = 0.0;
        }
        // The master is gone (no SYNC for the watchdog's cycles): quick stop,
        // as for missed commands, rather than stay enabled with no torque.
        if period > 0
            && self.cia402.torque_enabled()
            && now - self.last_sync > f64::from(self.missed_limit) * 1e-6 * f64::from(period)
        {
            self.cia402
                .apply(mrr_canopen::cia402::controlword::QUICK_STOP);
            self.cia402.quick_stop_done();
        }
        if self.silent || !self.configured() || now < self.next_heartbeat {
            return;
        }
        self.next_heartbeat = now + self.heartbeat_period;
        let state = match self.nmt {
            Nmt::Operational => HeartbeatState::Operational,
            Nmt::PreOperational => HeartbeatState::PreOperational,
            Nmt::Stopped => HeartbeatState::Stopped,
        };
        out.push(
            Message::Heartbeat {
                node: self.node,
                state,
            }
            .encode(),
        );
    }

    /// Motor angle of an encoder count.
    pub fn angle_of(&self, counts: i32) -> f64 {
        f64::from(counts) / self.counts_per_rad
    }
}

/// The LSS address a dictionary's identity object holds.
fn identity_of(od: &ObjectDictionary) -> Address {
    let [_, vendor, product, revision, serial] = IDENTITY;
    Address::from_parts([vendor, product, revision, serial].map(|o| od.value(o).unwrap_or(0)))
}
