//! Wall-clock CAN transports behind one trait: socketcand over TCP
//! ([`crate::socketcand::Client`], for `mrr bus serve` or a real
//! socketcand daemon) and, with the `socketcan` feature on Linux, a
//! SocketCAN interface for real hardware. The simulated bus
//! ([`crate::bus::SimBus`]) runs in virtual time instead: it is driven by
//! `run_until`, not by waiting, so it is not one of these.

use crate::frame::CanFrame;
use std::time::Duration;

/// What one receive gave.
#[derive(Debug, Clone, PartialEq)]
pub enum Received {
    /// A frame.
    Frame(CanFrame),
    /// Something arrived that is not a usable frame (a malformed message,
    /// an error frame); what it was. Count it and go on.
    Bad(String),
    /// Nothing within the timeout.
    Timeout,
}

/// A CAN bus in wall-clock time.
pub trait CanBus {
    /// A failure of the transport itself (the connection is gone).
    type Error: std::error::Error + Send + Sync + 'static;
    /// Send one frame.
    fn send(&mut self, frame: &CanFrame) -> Result<(), Self::Error>;
    /// Wait at most `timeout` for the next frame.
    fn recv(&mut self, timeout: Duration) -> Result<Received, Self::Error>;
}

impl CanBus for crate::socketcand::Client {
    type Error = crate::socketcand::Error;
    fn send(&mut self, frame: &CanFrame) -> Result<(), Self::Error> {
        crate::socketcand::Client::send(self, frame)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Received, Self::Error> {
        match crate::socketcand::Client::recv(self, timeout.max(Duration::from_micros(1))) {
            Ok(Some((f, _))) => Ok(Received::Frame(f)),
            Ok(None) => Ok(Received::Timeout),
            Err(e @ crate::socketcand::Error::Parse { .. }) => Ok(Received::Bad(e.to_string())),
            Err(e) => Err(e),
        }
    }
}

/// SocketCAN on Linux (feature `socketcan`): a raw CAN socket on an
/// interface such as `can0` or `vcan0`.
#[cfg(all(feature = "socketcan", target_os = "linux"))]
pub mod socketcan_bus {
    use super::{CanBus, Received};
    use crate::frame::CanFrame;
    use embedded_can::Frame as _;
    use socketcan::Socket as _;
    use std::time::Duration;

    /// A SocketCAN interface.
    #[derive(Debug)]
    pub struct SocketCan {
        socket: socketcan::CanSocket,
    }

    impl SocketCan {
        /// Open interface `ifname`.
        pub fn open(ifname: &str) -> std::io::Result<SocketCan> {
            Ok(SocketCan {
                socket: socketcan::CanSocket::open(ifname)?,
            })
        }
    }

    impl CanBus for SocketCan {
        type Error = std::io::Error;
        fn send(&mut self, frame: &CanFrame) -> Result<(), Self::Error> {
            let f = socketcan::CanFrame::new(frame.id(), frame.data())
                .ok_or_else(|| std::io::Error::other("frame does not fit SocketCAN"))?;
            self.socket.write_frame(&f)
        }
        fn recv(&mut self, timeout: Duration) -> Result<Received, Self::Error> {
            match self
                .socket
                .read_frame_timeout(timeout.max(Duration::from_micros(1)))
            {
                Ok(f) => Ok(match CanFrame::new(f.id(), f.data()) {
                    Some(ours) if !f.is_remote_frame() => Received::Frame(ours),
                    _ => Received::Bad(format!("{f:?}")),
                }),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    Ok(Received::Timeout)
                }
                Err(e) => Err(e),
            }
        }
    }
}
