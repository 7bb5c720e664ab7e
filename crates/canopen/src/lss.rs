//! CiA 305 layer setting services (LSS), without I/O: the slave's state
//! machine ([`LssSlave`]) and the master's side ([`Request`], [`Response`]
//! and [`FastScan`], the search that finds one unconfigured slave by its
//! 128-bit LSS address in at most 133 exchanges).
//!
//! Every LSS frame carries 8 data bytes; byte 0 is the command specifier
//! ([`cs`]). The master sends on [`MASTER_TO_SLAVE`] (0x7E5), slaves answer
//! on [`SLAVE_TO_MASTER`] (0x7E4). A slave's LSS address is its identity
//! object (vendor id, product code, revision number, serial number), each
//! part 32-bit little endian in a frame. A node is unconfigured while its
//! node id is [`UNCONFIGURED`] (0xFF). The facts relied on are listed in
//! docs/canopen.md.
//!
//! ```
//! use mrr_canopen::lss::{Address, FastScan, LssSlave, Step};
//! let a = Address { vendor: 7, product: 3, revision: 1, serial: 42 };
//! let mut slave = LssSlave::new(a, None);
//! let mut scan = FastScan::new();
//! let found = loop {
//!     let request = scan.request();
//!     let answered = slave.receive(&request).reply.is_some();
//!     match scan.answer(answered) {
//!         Step::Continue => {}
//!         Step::Found(found) => break found,
//!         other => panic!("{other:?}"),
//!     }
//! };
//! assert_eq!(found, a);
//! assert!(slave.in_configuration());
//! ```

/// COB-ID of the master's LSS requests.
pub const MASTER_TO_SLAVE: u16 = 0x7E5;
/// COB-ID of the slaves' LSS answers.
pub const SLAVE_TO_MASTER: u16 = 0x7E4;
/// The node id of an unconfigured node.
pub const UNCONFIGURED: u8 = 0xFF;

/// The command specifiers (byte 0) this implementation speaks.
pub mod cs {
    /// Switch state global: byte 1 is 0 (waiting) or 1 (configuration). No answer.
    pub const SWITCH_STATE_GLOBAL: u8 = 0x04;
    /// Configure node id: byte 1 the id (1-127, or 0xFF); answers with
    /// the same cs and an error code in byte 1.
    pub const CONFIGURE_NODE_ID: u8 = 0x11;
    /// Store configuration; answers with the same cs and an error code.
    pub const STORE_CONFIGURATION: u8 = 0x17;
    /// Switch state selective, vendor id in bytes 1-4 (then 0x41 product,
    /// 0x42 revision, 0x43 serial).
    pub const SWITCH_SELECTIVE_VENDOR: u8 = 0x40;
    /// Switch state selective, serial number: the last of the four.
    pub const SWITCH_SELECTIVE_SERIAL: u8 = 0x43;
    /// The selected slave's answer to switch state selective.
    pub const SWITCH_SELECTIVE_RESPONSE: u8 = 0x44;
    /// A slave's answer to a fastscan request: "identify slave".
    pub const IDENTIFY_SLAVE: u8 = 0x4F;
    /// Fastscan: id number (bytes 1-4), bit checked (5), LSS sub (6), LSS next (7).
    pub const FASTSCAN: u8 = 0x51;
    /// Inquire vendor id (then 0x5B product, 0x5C revision, 0x5D serial):
    /// answered with the same cs and the value in bytes 1-4.
    pub const INQUIRE_VENDOR: u8 = 0x5A;
    /// Inquire serial number: the last of the four identity inquiries.
    pub const INQUIRE_SERIAL: u8 = 0x5D;
    /// Inquire node id: answered with the same cs and the id in byte 1.
    pub const INQUIRE_NODE_ID: u8 = 0x5E;
}

/// Error codes of configure node id and store configuration (byte 1 of
/// the answer).
pub mod error {
    /// Success.
    pub const OK: u8 = 0;
    /// Configure node id: the id is out of range (not 1-127 or 0xFF).
    /// Store configuration: storing is not supported.
    pub const OUT_OF_RANGE: u8 = 1;
}

/// The fastscan "bit checked" value that resets the scan.
pub const FASTSCAN_RESET: u8 = 0x80;

/// A slave's LSS address: its identity object's four parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Address {
    /// Vendor id.
    pub vendor: u32,
    /// Product code.
    pub product: u32,
    /// Revision number.
    pub revision: u32,
    /// Serial number.
    pub serial: u32,
}

impl Address {
    /// The four parts in LSS-sub order (0 vendor .. 3 serial).
    pub fn parts(self) -> [u32; 4] {
        [self.vendor, self.product, self.revision, self.serial]
    }
    /// The address of four parts in LSS-sub order.
    pub fn from_parts(p: [u32; 4]) -> Address {
        Address {
            vendor: p[0],
            product: p[1],
            revision: p[2],
            serial: p[3],
        }
    }
}

/// The LSS state of a slave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Waiting: takes part in fastscan (when unconfigured) and switch state
    /// selective.
    Waiting,
    /// Configuration: configure, store and inquire are served.
    Configuration,
}

/// What a frame did to a slave: the answer to send on
/// [`SLAVE_TO_MASTER`], and whether the node must now perform NMT reset
/// communication with a new node id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Outcome {
    /// The 8-byte answer, if any.
    pub reply: Option<[u8; 8]>,
    /// The node id to reset communication with: the slave was
    /// unconfigured, was given this id, and was switched back to waiting.
    pub activate: Option<u8>,
}

/// The LSS slave of one node (CiA 305).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LssSlave {
    address: Address,
    state: State,
    /// The node id in use ([`UNCONFIGURED`] if none).
    active: u8,
    /// The node id configured, effective at the next reset communication.
    pending: u8,
    /// The node id stored (what a power cycle would boot with).
    stored: u8,
    /// Fastscan position: the LSS sub the slave compares next.
    fastscan_pos: u8,
    /// Switch state selective: how many parts in a row have matched.
    selective: u8,
}

impl LssSlave {
    /// A slave with LSS address `address`, booted with `node` (`None`:
    /// unconfigured).
    pub fn new(address: Address, node: Option<u8>) -> LssSlave {
        let id = node
            .filter(|n| (1..=127).contains(n))
            .unwrap_or(UNCONFIGURED);
        LssSlave {
            address,
            state: State::Waiting,
            active: id,
            pending: id,
            stored: id,
            fastscan_pos: 0,
            selective: 0,
        }
    }

    /// Its LSS address.
    pub fn address(&self) -> Address {
        self.address
    }
    /// The node id in use, `None` while unconfigured.
    pub fn node_id(&self) -> Option<u8> {
        (self.active != UNCONFIGURED).then_some(self.active)
    }
    /// The node id last stored by store configuration, `None` if unconfigured.
    pub fn stored_node_id(&self) -> Option<u8> {
        (self.stored != UNCONFIGURED).then_some(self.stored)
    }
    /// Its LSS state.
    pub fn state(&self) -> State {
        self.state
    }
    /// Whether it is in configuration state.
    pub fn in_configuration(&self) -> bool {
        self.state == State::Configuration
    }

    /// NMT reset communication (or reset node): the configured node id
    /// becomes the one in use. Returns it.
    pub fn reset_communication(&mut self) -> Option<u8> {
        self.active = self.pending;
        self.node_id()
    }

    /// Handle one frame from [`MASTER_TO_SLAVE`]. A frame that is not 8
    /// bytes, or a command not for this state, is ignored (no answer), as
    /// the standard has it.
    pub fn receive(&mut self, data: &[u8]) -> Outcome {
        let Ok(d) = <[u8; 8]>::try_from(data) else {
            return Outcome::default();
        };
        let value = u32::from_le_bytes([d[1], d[2], d[3], d[4]]);
        let mut out = Outcome::default();
        match d[0] {
            cs::SWITCH_STATE_GLOBAL => match d[1] {
                0 => out.activate = self.enter_waiting(),
                1 => self.state = State::Configuration,
                _ => {}
            },
            c @ cs::SWITCH_SELECTIVE_VENDOR..=cs::SWITCH_SELECTIVE_SERIAL => {
                out.reply = self.selective(c - cs::SWITCH_SELECTIVE_VENDOR, value);
            }
            cs::FASTSCAN => out.reply = self.fastscan(value, d[5], d[6], d[7]),
            _ if self.state == State::Configuration => out.reply = self.configure(&d),
            _ => {}
        }
        out
    }

    /// Switch to waiting; an unconfigured node given an id activates it.
    fn enter_waiting(&mut self) -> Option<u8> {
        self.state = State::Waiting;
        self.selective = 0;
        if self.active == UNCONFIGURED && self.pending != UNCONFIGURED {
            self.reset_communication()
        } else {
            None
        }
    }

    /// Switch state selective, part `k` (0 vendor .. 3 serial): the parts
    /// must come in order and all match; the slave then answers and
    /// enters configuration. A mismatch or a part out of order starts over.
    fn selective(&mut self, k: u8, value: u32) -> Option<[u8; 8]> {
        if self.state != State::Waiting {
            return None;
        }
        let matches = self.address.parts()[usize::from(k)] == value;
        if k == 0 || k == self.selective {
            self.selective = if matches { k + 1 } else { 0 };
        } else {
            self.selective = 0;
        }
        if self.selective == 4 {
            self.selective = 0;
            self.state = State::Configuration;
            return Some(frame(cs::SWITCH_SELECTIVE_RESPONSE, &[]));
        }
        None
    }

    /// One fastscan step; only unconfigured slaves in waiting take part.
    fn fastscan(&mut self, id: u32, bit: u8, sub: u8, next: u8) -> Option<[u8; 8]> {
        if self.state != State::Waiting || self.active != UNCONFIGURED {
            return None;
        }
        if bit == FASTSCAN_RESET {
            self.fastscan_pos = 0;
            return Some(frame(cs::IDENTIFY_SLAVE, &[]));
        }
        if bit > 31 || sub > 3 || next > 3 || self.fastscan_pos != sub {
            return None;
        }
        let mask = u32::MAX << bit;
        if (self.address.parts()[usize::from(sub)] ^ id) & mask != 0 {
            return None;
        }
        self.fastscan_pos = next;
        if bit == 0 && next < sub {
            self.state = State::Configuration;
        }
        Some(frame(cs::IDENTIFY_SLAVE, &[]))
    }

    /// The services of configuration state.
    fn configure(&mut self, d: &[u8; 8]) -> Option<[u8; 8]> {
        match d[0] {
            cs::CONFIGURE_NODE_ID => {
                let id = d[1];
                let code = if (1..=127).contains(&id) || id == UNCONFIGURED {
                    self.pending = id;
                    error::OK
                } else {
                    error::OUT_OF_RANGE
                };
                Some(frame(cs::CONFIGURE_NODE_ID, &[code]))
            }
            cs::STORE_CONFIGURATION => {
                self.stored = self.pending;
                Some(frame(cs::STORE_CONFIGURATION, &[error::OK]))
            }
            c @ cs::INQUIRE_VENDOR..=cs::INQUIRE_SERIAL => {
                let v = self.address.parts()[usize::from(c - cs::INQUIRE_VENDOR)];
                Some(frame(c, &v.to_le_bytes()))
            }
            cs::INQUIRE_NODE_ID => Some(frame(cs::INQUIRE_NODE_ID, &[self.active])),
            _ => None,
        }
    }
}

/// An 8-byte LSS frame: `cs` then `rest`, zero-filled.
fn frame(c: u8, rest: &[u8]) -> [u8; 8] {
    let mut f = [0u8; 8];
    f[0] = c;
    f[1..1 + rest.len()].copy_from_slice(rest);
    f
}

/// A master's LSS request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// Switch state global: all slaves to configuration (`true`) or waiting.
    SwitchGlobal(bool),
    /// Switch state selective, part `k` (0 vendor .. 3 serial) of an address.
    SwitchSelective(u8, u32),
    /// Configure node id (1-127, or 0xFF to unconfigure).
    ConfigureNodeId(u8),
    /// Store configuration.
    StoreConfiguration,
    /// Inquire identity part `k` (0 vendor .. 3 serial).
    Inquire(u8),
    /// Inquire node id.
    InquireNodeId,
    /// A fastscan step.
    FastScan {
        /// Id number.
        id: u32,
        /// Bit checked (0-31, or [`FASTSCAN_RESET`]).
        bit: u8,
        /// LSS sub.
        sub: u8,
        /// LSS next.
        next: u8,
    },
}

impl Request {
    /// Its 8 data bytes.
    pub fn encode(self) -> [u8; 8] {
        match self {
            Request::SwitchGlobal(c) => frame(cs::SWITCH_STATE_GLOBAL, &[u8::from(c)]),
            Request::SwitchSelective(k, v) => {
                frame(cs::SWITCH_SELECTIVE_VENDOR + (k & 3), &v.to_le_bytes())
            }
            Request::ConfigureNodeId(id) => frame(cs::CONFIGURE_NODE_ID, &[id]),
            Request::StoreConfiguration => frame(cs::STORE_CONFIGURATION, &[]),
            Request::Inquire(k) => frame(cs::INQUIRE_VENDOR + (k & 3), &[]),
            Request::InquireNodeId => frame(cs::INQUIRE_NODE_ID, &[]),
            Request::FastScan { id, bit, sub, next } => {
                let v = id.to_le_bytes();
                frame(cs::FASTSCAN, &[v[0], v[1], v[2], v[3], bit, sub, next])
            }
        }
    }

    /// Whether a slave answers it.
    pub fn answered(self) -> bool {
        !matches!(
            self,
            Request::SwitchGlobal(_) | Request::SwitchSelective(0..3, _)
        )
    }

    /// Whether `r` is the answer to it.
    pub fn is_answered_by(self, r: Response) -> bool {
        matches!(
            (self, r),
            (Request::SwitchSelective(3, _), Response::Selected)
                | (Request::ConfigureNodeId(_), Response::Configured(_))
                | (Request::StoreConfiguration, Response::Stored(_))
                | (Request::InquireNodeId, Response::NodeId(_))
                | (Request::FastScan { .. }, Response::Identify)
        ) || matches!((self, r), (Request::Inquire(k), Response::Identity(j, _)) if k == j)
    }
}

/// A slave's LSS answer, decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Response {
    /// Switch state selective matched (cs 0x44).
    Selected,
    /// Identify slave (cs 0x4F), the answer to a fastscan step.
    Identify,
    /// Configure node id, with its error code.
    Configured(u8),
    /// Store configuration, with its error code.
    Stored(u8),
    /// Identity part `k` (0 vendor .. 3 serial) and its value.
    Identity(u8, u32),
    /// The node id in use.
    NodeId(u8),
}

impl Response {
    /// Decode a frame from [`SLAVE_TO_MASTER`]; an error names the byte.
    pub fn decode(data: &[u8]) -> Result<Response, crate::DecodeError> {
        let err = |byte, message: String| crate::DecodeError {
            cob_id: u32::from(SLAVE_TO_MASTER),
            byte,
            message,
        };
        let Ok(d) = <[u8; 8]>::try_from(data) else {
            return Err(err(
                data.len(),
                format!("an LSS frame carries 8 bytes, this one {}", data.len()),
            ));
        };
        Ok(match d[0] {
            cs::SWITCH_SELECTIVE_RESPONSE => Response::Selected,
            cs::IDENTIFY_SLAVE => Response::Identify,
            cs::CONFIGURE_NODE_ID => Response::Configured(d[1]),
            cs::STORE_CONFIGURATION => Response::Stored(d[1]),
            c @ cs::INQUIRE_VENDOR..=cs::INQUIRE_SERIAL => Response::Identity(
                c - cs::INQUIRE_VENDOR,
                u32::from_le_bytes([d[1], d[2], d[3], d[4]]),
            ),
            cs::INQUIRE_NODE_ID => Response::NodeId(d[1]),
            c => {
                return Err(err(
                    0,
                    format!("0x{c:02X} is not an LSS answer this master knows"),
                ));
            }
        })
    }
}

/// What a fastscan step led to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Send [`FastScan::request`] again and report its answer.
    Continue,
    /// The slave with this address is found and now in configuration state.
    Found(Address),
    /// No unconfigured slave answered the reset: none is left.
    NoneLeft,
    /// A confirmation of LSS sub `sub` went unanswered: the slave being
    /// scanned left the bus (or was never one slave), and the scan is over.
    Lost {
        /// The LSS sub (0 vendor .. 3 serial) whose confirmation failed.
        sub: u8,
    },
}

/// The master's side of fastscan, as CiA 305 and python-canopen's
/// `LssMaster.fast_scan` run it: a reset, then for each LSS sub the 32
/// bits from the highest down (an unanswered bit is a 1), then that sub's
/// confirmation with LSS next the following sub; the serial's
/// confirmation, with LSS next 0, puts the slave in configuration state.
/// It finds the unconfigured slave with the lowest address, compared part
/// by part from the vendor id.
///
/// [`FastScan::with_hints`] first tries the values a master expects for a
/// part (the vendor id, the product codes and the revision of the drives
/// it knows): a request with bit checked 0 compares all 32 bits, so a
/// slave whose part is the hint answers it and moves on to the next part
/// (CiA 305's rule for a complete match), and a silence changes no
/// slave's state. Only a part no hint matched is searched bit by bit. As
/// the bit search costs one timeout per 1 bit of the part, a hint saves
/// up to 32 timeouts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FastScan {
    id: [u32; 4],
    /// The bit checked now, or [`FASTSCAN_RESET`] before the reset is answered.
    bit: u8,
    sub: u8,
    /// Whether the current request is the confirmation of `sub`.
    confirming: bool,
    steps: u32,
    /// The values to try for each part before its bit search.
    hints: [Vec<u32>; 4],
    /// The hint of `sub` being tried, if any.
    trying: Option<usize>,
}

impl Default for FastScan {
    fn default() -> Self {
        FastScan::new()
    }
}

impl FastScan {
    /// A scan that starts with the reset.
    pub fn new() -> FastScan {
        FastScan::with_hints([Vec::new(), Vec::new(), Vec::new(), Vec::new()])
    }

    /// A scan that tries `hints[k]` for part `k` (vendor id, product code,
    /// revision, serial), in their order, before searching that part bit
    /// by bit. The slave found is then not always the lowest address, but
    /// every slave is found: one whose part no hint names is searched for.
    pub fn with_hints(hints: [Vec<u32>; 4]) -> FastScan {
        FastScan {
            id: [0; 4],
            bit: FASTSCAN_RESET,
            sub: 0,
            confirming: false,
            steps: 0,
            hints,
            trying: None,
        }
    }

    /// Part `sub` from its start: its first hint, or its bit search.
    fn start_part(&mut self, sub: u8) {
        self.sub = sub;
        self.bit = 31;
        self.confirming = false;
        self.trying = (!self.hints[usize::from(sub)].is_empty()).then_some(0);
    }

    /// Requests sent so far.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The LSS sub and bit now checked, for a message naming the step
    /// (bit [`FASTSCAN_RESET`] is the reset).
    pub fn position(&self) -> (u8, u8) {
        (self.sub, self.bit)
    }

    /// The request to send now.
    pub fn request(&self) -> [u8; 8] {
        let sub = self.sub;
        if let Some(k) = self.trying {
            // A hint: all 32 bits compared, and on a match the next part.
            return Request::FastScan {
                id: self.hints[usize::from(sub)][k],
                bit: 0,
                sub,
                next: (sub + 1) & 3,
            }
            .encode();
        }
        let next = if self.confirming { (sub + 1) & 3 } else { sub };
        Request::FastScan {
            id: self.id[usize::from(sub)],
            bit: self.bit,
            sub,
            next,
        }
        .encode()
    }

    /// Report whether any slave answered [`request`](Self::request)
    /// within the master's timeout.
    pub fn answer(&mut self, answered: bool) -> Step {
        self.steps += 1;
        let sub = usize::from(self.sub);
        if self.bit == FASTSCAN_RESET {
            if !answered {
                return Step::NoneLeft;
            }
            self.start_part(0);
            return Step::Continue;
        }
        if let Some(k) = self.trying {
            if !answered {
                // No slave has this value: the next hint, or the search.
                let more = k + 1 < self.hints[sub].len();
                self.trying = more.then_some(k + 1);
                return Step::Continue;
            }
            self.id[sub] = self.hints[sub][k];
            self.confirming = true;
            self.trying = None;
        }
        if self.confirming {
            if !answered {
                return Step::Lost { sub: self.sub };
            }
            if self.sub == 3 {
                return Step::Found(Address::from_parts(self.id));
            }
            self.start_part(self.sub + 1);
            return Step::Continue;
        }
        if !answered {
            self.id[sub] |= 1 << self.bit;
        }
        if self.bit == 0 {
            self.confirming = true;
        } else {
            self.bit -= 1;
        }
        Step::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn addr(serial: u32) -> Address {
        Address {
            vendor: 0x4D,
            product: 0x2A,
            revision: 1,
            serial,
        }
    }

    /// A bus of slaves on which identical answers sent together merge
    /// into one frame, as they do on CAN: whether any slave answered.
    fn exchange(slaves: &mut [LssSlave], request: &[u8; 8]) -> (bool, Vec<u8>) {
        let mut answered = false;
        let mut activated = Vec::new();
        for s in slaves.iter_mut() {
            let o = s.receive(request);
            answered |= o.reply.is_some();
            activated.extend(o.activate);
        }
        (answered, activated)
    }

    fn scan(slaves: &mut [LssSlave]) -> Step {
        let mut f = FastScan::new();
        loop {
            let (answered, _) = exchange(slaves, &f.request());
            match f.answer(answered) {
                Step::Continue => assert!(f.steps() < 140, "a scan takes at most 133 steps"),
                done => return done,
            }
        }
    }

    #[test]
    fn fastscan_finds_every_slave_lowest_address_first_and_numbers_them() {
        let mut addresses = [
            addr((1 << 31) | 1),
            addr(7),
            Address {
                vendor: 0x4C,
                ..addr(u32::MAX)
            },
            addr(6),
        ];
        let mut slaves: Vec<LssSlave> = addresses.iter().map(|a| LssSlave::new(*a, None)).collect();
        addresses.sort();
        for (k, expected) in addresses.iter().enumerate() {
            assert_eq!(scan(&mut slaves), Step::Found(*expected));
            let id = k as u8 + 1;
            // Only the found slave is in configuration state.
            let chosen: Vec<_> = slaves.iter().filter(|s| s.in_configuration()).collect();
            assert_eq!(chosen.len(), 1);
            assert_eq!(chosen[0].address(), *expected);
            let mut answers = Vec::new();
            for s in &mut slaves {
                answers.extend(s.receive(&Request::ConfigureNodeId(id).encode()).reply);
            }
            assert_eq!(answers, [frame(cs::CONFIGURE_NODE_ID, &[error::OK])]);
            let (_, activated) = exchange(&mut slaves, &Request::SwitchGlobal(false).encode());
            assert_eq!(activated, [id]);
        }
        assert_eq!(scan(&mut slaves), Step::NoneLeft);
        for s in &slaves {
            let rank = addresses.iter().position(|a| *a == s.address()).unwrap();
            assert_eq!(s.node_id(), Some(rank as u8 + 1));
        }
    }

    /// Every slave found, each once, and the scans' unanswered requests
    /// (each a timeout on a real bus), with `hints`.
    fn scan_all(slaves: &mut [LssSlave], hints: &[Vec<u32>; 4]) -> (Vec<Address>, u32) {
        let (mut found, mut silent) = (Vec::new(), 0);
        loop {
            let mut f = FastScan::with_hints(hints.clone());
            let step = loop {
                let (answered, _) = exchange(slaves, &f.request());
                silent += u32::from(!answered);
                match f.answer(answered) {
                    Step::Continue => assert!(f.steps() < 160),
                    done => break done,
                }
            };
            match step {
                Step::Found(a) => {
                    let id = found.len() as u8 + 1;
                    for s in slaves.iter_mut() {
                        s.receive(&Request::ConfigureNodeId(id).encode());
                    }
                    exchange(slaves, &Request::SwitchGlobal(false).encode());
                    found.push(a);
                }
                Step::NoneLeft => return (found, silent),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn hints_find_every_slave_with_fewer_timeouts_and_miss_none_they_do_not_name() {
        // Product codes with many 1 bits, as hashes have; small serials.
        let drive = |product: u32, serial: u32| Address {
            product,
            ..addr(serial)
        };
        let mut addresses = vec![
            drive(3_405_705_229, 3),
            drive(2_343_432_205, 1),
            drive(3_405_705_229, 2),
            // A foreign drive: a vendor id and product no hint names.
            Address {
                vendor: 0x4C,
                product: 0x99,
                ..addr(5)
            },
        ];
        let slaves = |a: &[Address]| -> Vec<LssSlave> {
            a.iter().map(|a| LssSlave::new(*a, None)).collect()
        };
        let hints = [
            vec![0x4D],
            vec![3_405_705_229, 2_343_432_205],
            vec![1],
            Vec::new(),
        ];
        let (mut plain, plain_silent) = scan_all(&mut slaves(&addresses), &Default::default());
        let (mut hinted, hinted_silent) = scan_all(&mut slaves(&addresses), &hints);
        // Without hints, lowest first; with them, the hinted ones first.
        let mut sorted = addresses.clone();
        sorted.sort();
        assert_eq!(plain, sorted);
        assert_eq!(hinted.last(), Some(&addresses[3]));
        plain.sort();
        hinted.sort();
        addresses.sort();
        assert_eq!((&plain, &hinted), (&addresses, &addresses));
        assert!(
            hinted_silent * 2 < plain_silent,
            "{hinted_silent} timeouts with hints, {plain_silent} without"
        );
    }

    #[test]
    fn configured_slaves_take_no_part_in_fastscan() {
        let mut slaves = [LssSlave::new(addr(1), Some(5))];
        assert_eq!(scan(&mut slaves), Step::NoneLeft);
    }

    #[test]
    fn a_slave_that_leaves_mid_scan_is_reported_lost_at_its_sub() {
        let mut slaves = vec![LssSlave::new(addr(3), None)];
        let mut f = FastScan::new();
        let mut step = Step::Continue;
        while step == Step::Continue {
            if f.position() == (1, 31) {
                slaves.clear();
            }
            let (answered, _) = exchange(&mut slaves, &f.request());
            step = f.answer(answered);
        }
        assert_eq!(step, Step::Lost { sub: 1 });
    }

    #[test]
    fn requests_encode_as_python_canopen_packs_them() {
        // struct.pack('<BIBBB', 0x51, id, bit, sub, next)
        let f = Request::FastScan {
            id: 0x0102_0304,
            bit: 5,
            sub: 2,
            next: 3,
        };
        assert_eq!(f.encode(), [0x51, 4, 3, 2, 1, 5, 2, 3]);
        assert_eq!(
            Request::SwitchGlobal(true).encode(),
            [4, 1, 0, 0, 0, 0, 0, 0]
        );
        assert_eq!(
            Request::SwitchSelective(3, 9).encode(),
            [0x43, 9, 0, 0, 0, 0, 0, 0]
        );
        assert_eq!(Request::Inquire(1).encode()[0], 0x5B);
    }

    #[test]
    fn switch_state_selective_needs_all_four_parts_in_order() {
        let a = addr(77);
        let mut s = LssSlave::new(a, None);
        let send =
            |s: &mut LssSlave, k: u8, v: u32| s.receive(&Request::SwitchSelective(k, v).encode());
        // Wrong serial: no answer, still waiting.
        for (k, v) in a.parts().into_iter().enumerate().take(3) {
            assert_eq!(send(&mut s, k as u8, v).reply, None);
        }
        assert_eq!(send(&mut s, 3, 78).reply, None);
        assert_eq!(s.state(), State::Waiting);
        // Out of order: vendor, then serial.
        send(&mut s, 0, a.vendor);
        assert_eq!(send(&mut s, 3, a.serial).reply, None);
        // All four.
        for (k, v) in a.parts().into_iter().enumerate() {
            let o = send(&mut s, k as u8, v);
            assert_eq!(o.reply.is_some(), k == 3);
        }
        assert!(s.in_configuration());
        assert_eq!(
            Response::decode(&frame(cs::SWITCH_SELECTIVE_RESPONSE, &[])),
            Ok(Response::Selected)
        );
    }

    #[test]
    fn configuration_services_and_their_error_replies() {
        let a = addr(3_735_928_559);
        let mut s = LssSlave::new(a, None);
        let ask = |s: &mut LssSlave, r: Request| {
            s.receive(&r.encode())
                .reply
                .map(|b| Response::decode(&b).unwrap())
        };
        // In waiting, configuration services are not served.
        assert_eq!(ask(&mut s, Request::InquireNodeId), None);
        assert_eq!(ask(&mut s, Request::ConfigureNodeId(3)), None);
        s.receive(&Request::SwitchGlobal(true).encode());
        for k in 0..4 {
            assert_eq!(
                ask(&mut s, Request::Inquire(k)),
                Some(Response::Identity(k, a.parts()[usize::from(k)]))
            );
        }
        assert_eq!(
            ask(&mut s, Request::InquireNodeId),
            Some(Response::NodeId(UNCONFIGURED))
        );
        for bad in [0u8, 128, 200, 0xFE] {
            assert_eq!(
                ask(&mut s, Request::ConfigureNodeId(bad)),
                Some(Response::Configured(error::OUT_OF_RANGE))
            );
        }
        assert_eq!(
            ask(&mut s, Request::ConfigureNodeId(9)),
            Some(Response::Configured(0))
        );
        // Pending, not active, until back to waiting.
        assert_eq!(
            ask(&mut s, Request::InquireNodeId),
            Some(Response::NodeId(UNCONFIGURED))
        );
        assert_eq!(
            ask(&mut s, Request::StoreConfiguration),
            Some(Response::Stored(0))
        );
        assert_eq!(s.stored_node_id(), Some(9));
        let o = s.receive(&Request::SwitchGlobal(false).encode());
        assert_eq!((o.reply, o.activate), (None, Some(9)));
        assert_eq!(s.node_id(), Some(9));
        // A configured node given a new id keeps its own until reset
        // communication.
        s.receive(&Request::SwitchGlobal(true).encode());
        assert_eq!(
            ask(&mut s, Request::ConfigureNodeId(12)),
            Some(Response::Configured(0))
        );
        assert_eq!(
            s.receive(&Request::SwitchGlobal(false).encode()).activate,
            None
        );
        assert_eq!(s.node_id(), Some(9));
        assert_eq!(s.reset_communication(), Some(12));
        // Short frames and unknown commands are ignored.
        assert_eq!(s.receive(&[cs::INQUIRE_NODE_ID]), Outcome::default());
        assert!(Response::decode(&[0x4F, 0, 0]).is_err());
        assert!(Response::decode(&[0x99, 0, 0, 0, 0, 0, 0, 0]).is_err());
    }

    #[test]
    fn fastscan_requests_out_of_range_are_ignored() {
        let mut s = LssSlave::new(addr(1), None);
        s.receive(
            &Request::FastScan {
                id: 0,
                bit: FASTSCAN_RESET,
                sub: 0,
                next: 0,
            }
            .encode(),
        );
        for (bit, sub, next) in [(32, 0, 0), (5, 4, 0), (5, 0, 4)] {
            let r = Request::FastScan {
                id: 0,
                bit,
                sub,
                next,
            }
            .encode();
            assert_eq!(s.receive(&r).reply, None, "{bit} {sub} {next}");
        }
    }
}
