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

mod address;
mod fastscan;
mod request;
mod slave;
#[cfg(test)]
mod tests;

pub use address::Address;
pub use fastscan::{FastScan, Step};
pub use request::{Request, Response};
pub use slave::{LssSlave, Outcome, State};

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

/// An 8-byte LSS frame: `cs` then `rest`, zero-filled.
fn frame(c: u8, rest: &[u8]) -> [u8; 8] {
    let mut f = [0u8; 8];
    f[0] = c;
    f[1..1 + rest.len()].copy_from_slice(rest);
    f
}
