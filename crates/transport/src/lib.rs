//! The CAN transports that do I/O, each behind [`mrr_canopen::transport::CanBus`]:
//!
//! - [`socketcand`]: socketcand's ASCII protocol over TCP, with a client
//!   ([`socketcand::Client`], for `mrr bus serve` or a real socketcand
//!   daemon) and a virtual bus server ([`socketcand::serve`]) that relays
//!   frames between its clients, each taking its bit time;
//! - `socketcan` (feature `socketcan`, Linux): a raw SocketCAN socket on
//!   real hardware;
//! - [`rt`]: the real-time setup of a wall-clock node (memory lock,
//!   `SCHED_FIFO`, CPU pinning, timer slack).
//!
//! The I/O-free protocol (frames, CANopen, CiA 402) and the simulated bus
//! are in `mrr-canopen`. This crate knows nothing about robots.
//!
//! ```
//! use mrr_transport::socketcand::Msg;
//! let m = Msg::parse("< frame 181 0.000000 2700 >").unwrap();
//! assert!(matches!(m, Msg::Frame(..)));
//! ```

pub mod rt;
#[cfg(all(feature = "socketcan", target_os = "linux"))]
pub mod socketcan;
pub mod socketcand;
