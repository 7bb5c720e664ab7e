//! The master's requests and the slaves' responses, as frames.

#[cfg(doc)]
use super::FASTSCAN_RESET;
use super::{SLAVE_TO_MASTER, cs, frame};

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
