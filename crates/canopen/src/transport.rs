//! The one bus trait, [`CanBus`], and its I/O-free implementation: the
//! simulated bus ([`sim::SimPort`] on a [`crate::bus::SimBus`]), whose time
//! is virtual: waiting runs the bus forward instead of the clock. The
//! transports that do I/O (the socketcand client and server, SocketCAN)
//! live in `mrr-transport` and implement the same trait.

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

/// The simulated bus behind the same trait: one [`SimPort`](sim::SimPort) per node on a
/// shared [`crate::bus::SimBus`], single-threaded. Time is virtual: a
/// port's `recv` runs the whole bus forward by at most its timeout, and
/// every frame delivered meanwhile lands in the other ports' inboxes, so
/// code written against [`CanBus`] runs unchanged and deterministically on
/// the simulated bus, faults included.
pub mod sim {
    use super::{CanBus, Received};
    use crate::bus::{NodeId, SimBus};
    use crate::frame::CanFrame;
    use std::cell::RefCell;
    use std::collections::VecDeque;
    use std::rc::Rc;
    use std::time::Duration;

    type Inboxes = Rc<RefCell<Vec<(NodeId, VecDeque<(CanFrame, f64)>)>>>;

    /// A node's connection to a shared simulated bus.
    #[derive(Debug, Clone)]
    pub struct SimPort {
        bus: Rc<RefCell<SimBus>>,
        inboxes: Inboxes,
        node: NodeId,
    }

    /// A simulated bus and its ports.
    #[derive(Debug, Clone)]
    pub struct SimNetwork {
        bus: Rc<RefCell<SimBus>>,
        inboxes: Inboxes,
    }

    impl SimNetwork {
        /// Share `bus` among ports.
        pub fn new(bus: SimBus) -> Self {
            SimNetwork {
                bus: Rc::new(RefCell::new(bus)),
                inboxes: Rc::new(RefCell::new(Vec::new())),
            }
        }

        /// A port for `node` (its frames are not delivered back to it).
        pub fn port(&self, node: NodeId) -> SimPort {
            self.inboxes.borrow_mut().push((node, VecDeque::new()));
            SimPort {
                bus: Rc::clone(&self.bus),
                inboxes: Rc::clone(&self.inboxes),
                node,
            }
        }

        /// The bus (statistics, faults, virtual time).
        pub fn bus(&self) -> std::cell::RefMut<'_, SimBus> {
            self.bus.borrow_mut()
        }
    }

    impl SimPort {
        fn pop(&self) -> Option<(CanFrame, f64)> {
            let mut boxes = self.inboxes.borrow_mut();
            boxes
                .iter_mut()
                .find(|(n, _)| *n == self.node)
                .and_then(|(_, q)| q.pop_front())
        }

        /// The next frame and its delivery time (virtual s).
        pub fn recv_timed(&mut self, timeout: Duration) -> Option<(CanFrame, f64)> {
            if let Some(f) = self.pop() {
                return Some(f);
            }
            // Forward in steps of ten bit times, so the wait ends soon after
            // a frame arrives rather than at the timeout.
            let until = self.bus.borrow().now() + timeout.as_secs_f64();
            let step = 10.0 / self.bus.borrow().bitrate();
            let inboxes = Rc::clone(&self.inboxes);
            loop {
                let now = self.bus.borrow().now();
                if now >= until {
                    return None;
                }
                self.bus
                    .borrow_mut()
                    .run_until((now + step).min(until), |d| {
                        for (n, q) in inboxes.borrow_mut().iter_mut() {
                            if *n != d.from {
                                q.push_back((d.frame, d.delivered));
                            }
                        }
                    });
                if let Some(f) = self.pop() {
                    return Some(f);
                }
            }
        }
    }

    impl CanBus for SimPort {
        type Error = std::convert::Infallible;
        fn send(&mut self, frame: &CanFrame) -> Result<(), Self::Error> {
            self.bus.borrow_mut().send(self.node, *frame);
            Ok(())
        }
        fn recv(&mut self, timeout: Duration) -> Result<Received, Self::Error> {
            Ok(self
                .recv_timed(timeout)
                .map_or(Received::Timeout, |(f, _)| Received::Frame(f)))
        }
    }
}
