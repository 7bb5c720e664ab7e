//! Fastscan: the master's search for one unconfigured slave.

use super::{Address, FASTSCAN_RESET, Request};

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
