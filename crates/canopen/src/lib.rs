//! CAN and CANopen for the closed loop, without I/O: classical CAN frames
//! with their exact wire length (stuff bits counted from the CRC'd bit
//! sequence), the CiA 301 predefined connection set and NMT/heartbeat
//! messages with decoders that name the frame and byte of any problem, and
//! the CiA 402 drive state machine, and a CAN bus simulated in virtual time
//! (arbitration, exact frame times, load and latency, injected faults), the
//! SDO and PDO layers, and the [`transport::CanBus`] trait that every
//! transport implements. The transports that open sockets live in
//! `mrr-transport`. This crate knows nothing about robots or sockets.
//!
//! ```
//! use mrr_canopen::{CanFrame, worst_case_bits};
//! let sync = CanFrame::standard(0x080, &[]).unwrap();
//! assert!(sync.bit_count() >= 47 && sync.bit_count() <= worst_case_bits(0, false));
//! ```

pub mod bus;
pub mod cia402;
mod frame;
pub mod lss;
mod nmt;
pub mod od;
pub mod pdo;
pub mod transport;

pub use frame::{CanFrame, crc15, extended_id, min_bits, worst_case_bits};
pub use nmt::{DecodeError, HeartbeatState, Message, NmtCommand, cob};
