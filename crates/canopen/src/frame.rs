//! Classical CAN 2.0 frames and their exact length on the wire.
//!
//! [`CanFrame::bit_count`] builds the frame's bit sequence (SOF, identifier,
//! control, data, CRC-15), counts the stuff bits the transmitter inserts
//! after every five equal bits from SOF to the end of the CRC, and adds the
//! fixed tail: CRC delimiter, ACK slot and delimiter, 7 EOF bits and the
//! 3-bit interframe space (13 bits). Without stuffing an 11-bit-id data
//! frame is `47 + 8 s` bits; the worst case is `g + 8 s + 13 + floor((g + 8 s
//! - 1) / 4)` with g = 34 (Davis et al. 2007).

use embedded_can::{ExtendedId, Frame, Id, StandardId};

/// A classical CAN data or remote frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CanFrame {
    id: Id,
    remote: bool,
    dlc: u8,
    data: [u8; 8],
}

impl Frame for CanFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        if data.len() > 8 {
            return None;
        }
        let mut d = [0u8; 8];
        d[..data.len()].copy_from_slice(data);
        Some(CanFrame {
            id: id.into(),
            remote: false,
            dlc: data.len() as u8,
            data: d,
        })
    }

    fn new_remote(id: impl Into<Id>, dlc: usize) -> Option<Self> {
        (dlc <= 8).then(|| CanFrame {
            id: id.into(),
            remote: true,
            dlc: dlc as u8,
            data: [0; 8],
        })
    }

    fn is_extended(&self) -> bool {
        matches!(self.id, Id::Extended(_))
    }

    fn is_remote_frame(&self) -> bool {
        self.remote
    }

    fn id(&self) -> Id {
        self.id
    }

    fn dlc(&self) -> usize {
        usize::from(self.dlc)
    }

    fn data(&self) -> &[u8] {
        if self.remote {
            &[]
        } else {
            &self.data[..usize::from(self.dlc)]
        }
    }
}

/// CRC-15 of CAN (polynomial 0x4599) over a bit sequence.
pub fn crc15(bits: &[bool]) -> u16 {
    let mut crc: u16 = 0;
    for &b in bits {
        let next = b ^ ((crc >> 14) & 1 == 1);
        crc = (crc << 1) & 0x7FFF;
        if next {
            crc ^= 0x4599;
        }
    }
    crc
}

fn push(bits: &mut Vec<bool>, value: u32, n: u32) {
    for i in (0..n).rev() {
        bits.push((value >> i) & 1 == 1);
    }
}

impl CanFrame {
    /// An 11-bit data frame; `None` for an id above 0x7FF or more than 8 bytes.
    pub fn standard(id: u16, data: &[u8]) -> Option<Self> {
        Frame::new(StandardId::new(id)?, data)
    }

    /// The raw identifier.
    pub fn raw_id(&self) -> u32 {
        match self.id {
            Id::Standard(s) => u32::from(s.as_raw()),
            Id::Extended(e) => e.as_raw(),
        }
    }

    /// The bits from SOF to the end of the CRC, before stuffing.
    pub fn unstuffed_bits(&self) -> Vec<bool> {
        let mut b = Vec::with_capacity(128);
        b.push(false); // SOF, dominant
        let rtr = self.remote;
        match self.id {
            Id::Standard(s) => {
                push(&mut b, u32::from(s.as_raw()), 11);
                b.push(rtr);
                b.push(false); // IDE
                b.push(false); // r0
            }
            Id::Extended(e) => {
                let raw = e.as_raw();
                push(&mut b, raw >> 18, 11);
                b.push(true); // SRR
                b.push(true); // IDE
                push(&mut b, raw & 0x3FFFF, 18);
                b.push(rtr);
                b.push(false); // r1
                b.push(false); // r0
            }
        }
        push(&mut b, u32::from(self.dlc), 4);
        if !rtr {
            for byte in &self.data[..usize::from(self.dlc)] {
                push(&mut b, u32::from(*byte), 8);
            }
        }
        let crc = crc15(&b);
        push(&mut b, u32::from(crc), 15);
        b
    }

    /// Stuff bits the transmitter inserts: one after every five equal bits
    /// (counting inserted bits), from SOF to the end of the CRC.
    pub fn stuff_bits(&self) -> u32 {
        let bits = self.unstuffed_bits();
        let (mut run, mut last, mut stuffed) = (0u32, None, 0u32);
        for &b in &bits {
            if Some(b) == last {
                run += 1;
            } else {
                last = Some(b);
                run = 1;
            }
            if run == 5 {
                stuffed += 1;
                // The stuff bit is the complement and starts a new run.
                last = Some(!b);
                run = 1;
            }
        }
        stuffed
    }

    /// The frame's length on the wire, stuff bits and the 3-bit interframe
    /// space included.
    pub fn bit_count(&self) -> u32 {
        self.unstuffed_bits().len() as u32 + self.stuff_bits() + 13
    }

    /// Its duration at `bitrate` bit/s, s.
    pub fn duration(&self, bitrate: f64) -> f64 {
        f64::from(self.bit_count()) / bitrate
    }
}

/// Worst-case bits of a frame with `s` data bytes (Davis et al. 2007); `g`
/// is 34 for 11-bit and 54 for 29-bit identifiers.
pub fn worst_case_bits(s: u32, extended: bool) -> u32 {
    let g = if extended { 54 } else { 34 };
    g + 8 * s + 13 + (g + 8 * s - 1) / 4
}

/// Bits of an 11-bit-id frame with `s` data bytes and no stuff bits,
/// interframe space included (can.md): the least any such frame takes.
pub fn min_bits(s: u32) -> u32 {
    47 + 8 * s
}

/// An extended id, for callers that need 29 bits.
pub fn extended_id(raw: u32) -> Option<Id> {
    ExtendedId::new(raw).map(Id::Extended)
}
