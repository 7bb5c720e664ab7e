//! The slave's LSS state machine.

use super::{Address, FASTSCAN_RESET, UNCONFIGURED, cs, error, frame};
#[cfg(doc)]
use super::{MASTER_TO_SLAVE, SLAVE_TO_MASTER};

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
