//! The CiA 301 predefined connection set and the NMT, SYNC, EMCY and
//! heartbeat messages, encoded and decoded. Decoding never panics; an error
//! names the frame (COB-ID) and the byte at fault.

use crate::frame::CanFrame;
use embedded_can::Frame;

/// COB-IDs of the predefined connection set.
pub mod cob {
    /// NMT.
    pub const NMT: u32 = 0x000;
    /// SYNC.
    pub const SYNC: u32 = 0x080;
    /// EMCY of node n: 0x080 + n.
    pub const EMCY: u32 = 0x080;
    /// TPDO1..4 of node n: 0x180 / 0x280 / 0x380 / 0x480 + n (drive to master).
    pub const TPDO: [u32; 4] = [0x180, 0x280, 0x380, 0x480];
    /// RPDO1..4 of node n: 0x200 / 0x300 / 0x400 / 0x500 + n (master to drive).
    pub const RPDO: [u32; 4] = [0x200, 0x300, 0x400, 0x500];
    /// SDO drive to master: 0x580 + n.
    pub const SDO_TX: u32 = 0x580;
    /// SDO master to drive: 0x600 + n.
    pub const SDO_RX: u32 = 0x600;
    /// Heartbeat of node n: 0x700 + n.
    pub const HEARTBEAT: u32 = 0x700;
    /// The function-code bits of an 11-bit COB-ID (the constants above).
    pub const FUNCTION_MASK: u32 = 0x780;
    /// The node-id bits of an 11-bit COB-ID.
    pub const NODE_MASK: u32 = 0x07F;
}

/// NMT commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NmtCommand {
    /// 0x01.
    Start,
    /// 0x02.
    Stop,
    /// 0x80.
    PreOperational,
    /// 0x81.
    ResetNode,
    /// 0x82.
    ResetCommunication,
}

impl NmtCommand {
    /// The command byte.
    pub fn byte(self) -> u8 {
        match self {
            NmtCommand::Start => 0x01,
            NmtCommand::Stop => 0x02,
            NmtCommand::PreOperational => 0x80,
            NmtCommand::ResetNode => 0x81,
            NmtCommand::ResetCommunication => 0x82,
        }
    }
    fn from_byte(b: u8) -> Option<Self> {
        [
            NmtCommand::Start,
            NmtCommand::Stop,
            NmtCommand::PreOperational,
            NmtCommand::ResetNode,
            NmtCommand::ResetCommunication,
        ]
        .into_iter()
        .find(|c| c.byte() == b)
    }
}

/// Heartbeat states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeartbeatState {
    /// 0x00.
    BootUp,
    /// 0x04.
    Stopped,
    /// 0x05.
    Operational,
    /// 0x7F.
    PreOperational,
}

impl HeartbeatState {
    /// The state byte.
    pub fn byte(self) -> u8 {
        match self {
            HeartbeatState::BootUp => 0x00,
            HeartbeatState::Stopped => 0x04,
            HeartbeatState::Operational => 0x05,
            HeartbeatState::PreOperational => 0x7F,
        }
    }
}

/// A decoded network-management message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Message {
    /// NMT command to a node (0: all nodes).
    Nmt {
        /// Command.
        command: NmtCommand,
        /// Node id, 0 for all.
        node: u8,
    },
    /// SYNC.
    Sync,
    /// Heartbeat of a node.
    Heartbeat {
        /// Node id.
        node: u8,
        /// State.
        state: HeartbeatState,
    },
    /// Emergency of a node: error code and error register.
    Emcy {
        /// Node id.
        node: u8,
        /// Error code (bytes 0-1, little endian).
        code: u16,
        /// Error register (byte 2).
        register: u8,
    },
}

/// A frame that does not decode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("frame 0x{cob_id:03X}, byte {byte}: {message}")]
pub struct DecodeError {
    /// The frame's COB-ID.
    pub cob_id: u32,
    /// The byte at fault (the data length when the frame is too short).
    pub byte: usize,
    /// What is wrong.
    pub message: String,
}

impl Message {
    /// Encode as a frame.
    pub fn encode(&self) -> CanFrame {
        let f = |id: u32, d: &[u8]| {
            CanFrame::standard(id as u16, d)
                .expect("predefined COB-IDs and short payloads are valid")
        };
        match *self {
            Message::Nmt { command, node } => f(cob::NMT, &[command.byte(), node]),
            Message::Sync => f(cob::SYNC, &[]),
            Message::Heartbeat { node, state } => {
                f(cob::HEARTBEAT + u32::from(node), &[state.byte()])
            }
            Message::Emcy {
                node,
                code,
                register,
            } => {
                let c = code.to_le_bytes();
                f(
                    cob::EMCY + u32::from(node),
                    &[c[0], c[1], register, 0, 0, 0, 0, 0],
                )
            }
        }
    }

    /// Decode an NMT, SYNC, EMCY or heartbeat frame; `Ok(None)` for other
    /// COB-IDs (PDOs, SDOs).
    pub fn decode(frame: &CanFrame) -> Result<Option<Message>, DecodeError> {
        let id = frame.raw_id();
        let d = frame.data();
        let err = |byte: usize, message: String| DecodeError {
            cob_id: id,
            byte,
            message,
        };
        if frame.is_extended() || frame.is_remote_frame() {
            return Ok(None);
        }
        let node = |base: u32| -> Result<u8, DecodeError> {
            let n = id - base;
            if (1..=127).contains(&n) {
                Ok(n as u8)
            } else {
                Err(err(0, format!("node id {n} is not in 1..=127")))
            }
        };
        match id {
            cob::NMT => {
                if d.len() != 2 {
                    return Err(err(
                        d.len(),
                        format!("NMT carries 2 bytes, this one {}", d.len()),
                    ));
                }
                let command = NmtCommand::from_byte(d[0])
                    .ok_or_else(|| err(0, format!("0x{:02X} is not an NMT command", d[0])))?;
                if d[1] > 127 {
                    return Err(err(1, format!("node id {} is not in 0..=127", d[1])));
                }
                Ok(Some(Message::Nmt {
                    command,
                    node: d[1],
                }))
            }
            cob::SYNC => Ok(Some(Message::Sync)),
            0x081..=0x0FF => {
                let node = node(cob::EMCY)?;
                if d.len() != 8 {
                    return Err(err(
                        d.len(),
                        format!("EMCY carries 8 bytes, this one {}", d.len()),
                    ));
                }
                Ok(Some(Message::Emcy {
                    node,
                    code: u16::from_le_bytes([d[0], d[1]]),
                    register: d[2],
                }))
            }
            0x701..=0x77F => {
                let node = node(cob::HEARTBEAT)?;
                if d.len() != 1 {
                    return Err(err(
                        d.len(),
                        format!("heartbeat carries 1 byte, this one {}", d.len()),
                    ));
                }
                let state = match d[0] {
                    0x00 => HeartbeatState::BootUp,
                    0x04 => HeartbeatState::Stopped,
                    0x05 => HeartbeatState::Operational,
                    0x7F => HeartbeatState::PreOperational,
                    b => return Err(err(0, format!("0x{b:02X} is not a heartbeat state"))),
                };
                Ok(Some(Message::Heartbeat { node, state }))
            }
            _ => Ok(None),
        }
    }
}
