//! SocketCAN on Linux (feature `socketcan`): a raw CAN socket on an
//! interface such as `can0` or `vcan0`, behind [`CanBus`].

use embedded_can::Frame as _;
use mrr_canopen::CanFrame;
use mrr_canopen::transport::{CanBus, Received};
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
