//! PDO mapping: the objects a PDO carries, and the one type, [`PdoMap`],
//! that writes a mapping (the SDO writes of a master's boot), reads it back
//! from a dictionary's mapping parameters ([`RPDO`](crate::od::entries::RPDO) and
//! [`TPDO`](crate::od::entries::TPDO); each entry `index << 16 | sub << 8 | bits`), and
//! encodes and decodes the frames, little endian.

use crate::DecodeError;
use crate::od::ObjectDictionary;
use crate::od::entries::{Object, PdoParameters};

/// One mapped object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Mapped {
    /// Object index.
    pub index: u16,
    /// Sub-index.
    pub sub: u8,
    /// Length, bits (8, 16 or 32).
    pub bits: u8,
}

impl Mapped {
    /// The mapping-entry value.
    pub fn entry(self) -> u32 {
        (u32::from(self.index) << 16) | (u32::from(self.sub) << 8) | u32::from(self.bits)
    }
    /// A named object, mapped whole.
    pub const fn of(object: Object) -> Self {
        Mapped {
            index: object.index,
            sub: object.sub,
            bits: object.bits(),
        }
    }
    /// From a mapping-entry value.
    pub fn from_entry(e: u32) -> Self {
        Mapped {
            index: (e >> 16) as u16,
            sub: (e >> 8) as u8,
            bits: e as u8,
        }
    }
}

/// Why a mapping is unusable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// The mapping parameter is not in the dictionary.
    #[error("no mapping parameter 0x{index:04X}")]
    NoParameter {
        /// The parameter's index.
        index: u16,
    },
    /// A mapped object is not in the dictionary, or not mappable.
    #[error(
        "mapping 0x{index:04X} entry {entry}: object 0x{object:04X}:{sub} is not a mappable object"
    )]
    NotMappable {
        /// Mapping parameter.
        index: u16,
        /// Entry number.
        entry: u8,
        /// Object.
        object: u16,
        /// Its sub-index.
        sub: u8,
    },
    /// The mapped length differs from the object's, or the PDO exceeds 64 bits.
    #[error("mapping 0x{index:04X}: {why}")]
    Length {
        /// Mapping parameter.
        index: u16,
        /// Why.
        why: String,
    },
}

/// A validated PDO mapping: at most 8 objects (64 bits of bytes), held in
/// place, so reading one at every SYNC allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PdoMap {
    objects: [Mapped; 8],
    count: usize,
}

impl PdoMap {
    /// The mapping of these objects, in frame order. Checked when built (a
    /// `const` fails to compile): at most 8 mappable objects of at most 64
    /// bits in all.
    pub const fn of(objects: &[Object]) -> PdoMap {
        assert!(objects.len() <= 8, "a PDO maps at most 8 objects");
        let mut mapped = [Mapped {
            index: 0,
            sub: 0,
            bits: 0,
        }; 8];
        let (mut k, mut bits) = (0, 0);
        while k < objects.len() {
            assert!(objects[k].pdo_mappable, "a PDO maps mappable objects");
            mapped[k] = Mapped::of(objects[k]);
            bits += objects[k].bits() as usize;
            k += 1;
        }
        assert!(bits <= 64, "a PDO carries at most 64 bits");
        PdoMap {
            objects: mapped,
            count: objects.len(),
        }
    }

    /// The SDO writes that configure this mapping as PDO `n` of `params`
    /// (CiA 301's order): disable it (0 entries), write each entry, then
    /// enable it with the count. Each is the object and its value.
    pub fn writes(&self, params: PdoParameters, n: u8) -> impl Iterator<Item = (Object, u32)> {
        let count = params.mapping_count(n);
        let entries = self
            .objects()
            .iter()
            .zip(1u8..)
            .map(move |(m, k)| (params.mapped(n, k), m.entry()));
        std::iter::once((count, 0))
            .chain(entries)
            .chain(std::iter::once((count, self.count as u32)))
    }

    /// Encode `values` (one per object, in frame order, little endian;
    /// each cut to its object's length) into `out`; returns the length.
    #[inline]
    pub fn encode(&self, values: &[u32], out: &mut [u8; 8]) -> usize {
        let mut at = 0;
        for (m, v) in self.objects().iter().zip(values) {
            at += put(out, at, m.bits, *v);
        }
        at
    }

    /// Decode a frame into its objects' values, in frame order (zero past
    /// the last); errors name the frame and byte.
    #[inline]
    pub fn decode(&self, cob_id: u32, data: &[u8]) -> Result<[u32; 8], DecodeError> {
        self.check_length(cob_id, data)?;
        let mut values = [0u32; 8];
        let mut at = 0;
        for (m, value) in self.objects().iter().zip(&mut values) {
            *value = take(data, at, m.bits);
            at += usize::from(m.bits / 8);
        }
        Ok(values)
    }

    /// Read and check the mapping stored at `param` (a mapping record of
    /// [`RPDO`](crate::od::entries::RPDO) or [`TPDO`](crate::od::entries::TPDO)).
    pub fn from_dictionary(od: &ObjectDictionary, param: u16) -> Result<PdoMap, MapError> {
        let count = od
            .get(param, 0)
            .ok_or(MapError::NoParameter { index: param })?
            .value as u8;
        if count > 8 {
            return Err(MapError::Length {
                index: param,
                why: format!("{count} entries: at most 8 objects fit 8 bytes"),
            });
        }
        let mut objects = [Mapped::default(); 8];
        let mut total = 0u32;
        for e in 1..=count {
            let raw = od
                .get(param, e)
                .ok_or(MapError::NoParameter { index: param })?
                .value;
            let m = Mapped::from_entry(raw);
            let obj =
                od.get(m.index, m.sub)
                    .filter(|o| o.pdo_mappable)
                    .ok_or(MapError::NotMappable {
                        index: param,
                        entry: e,
                        object: m.index,
                        sub: m.sub,
                    })?;
            if usize::from(m.bits) != 8 * obj.data_type.size() {
                return Err(MapError::Length {
                    index: param,
                    why: format!(
                        "entry {e} maps {} bits of a {}-bit object",
                        m.bits,
                        8 * obj.data_type.size()
                    ),
                });
            }
            total += u32::from(m.bits);
            objects[usize::from(e) - 1] = m;
        }
        if total > 64 {
            return Err(MapError::Length {
                index: param,
                why: format!("{total} bits do not fit 8 bytes"),
            });
        }
        Ok(PdoMap {
            objects,
            count: usize::from(count),
        })
    }

    /// How many objects it maps.
    pub const fn count(&self) -> usize {
        self.count
    }

    /// The objects, in frame order.
    #[inline]
    pub fn objects(&self) -> &[Mapped] {
        &self.objects[..self.count]
    }

    /// Bytes of the PDO.
    #[inline]
    pub fn len(&self) -> usize {
        self.objects().iter().map(|m| usize::from(m.bits / 8)).sum()
    }

    /// Whether it maps nothing.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Pack the objects' current values from the dictionary into `out`;
    /// returns the length.
    pub fn pack(&self, od: &ObjectDictionary, out: &mut [u8; 8]) -> usize {
        let mut at = 0;
        for m in self.objects() {
            at += put(
                out,
                at,
                m.bits,
                od.get(m.index, m.sub).map_or(0, |e| e.value),
            );
        }
        at
    }

    /// Unpack a received PDO into the dictionary; errors name the frame and byte.
    pub fn unpack(
        &self,
        cob_id: u32,
        data: &[u8],
        od: &mut ObjectDictionary,
    ) -> Result<(), DecodeError> {
        self.check_length(cob_id, data)?;
        let mut at = 0;
        for m in self.objects() {
            od.set(m.index, m.sub, take(data, at, m.bits));
            at += usize::from(m.bits / 8);
        }
        Ok(())
    }

    /// A frame of this mapping's length, or the error naming the byte.
    #[inline]
    fn check_length(&self, cob_id: u32, data: &[u8]) -> Result<(), DecodeError> {
        if data.len() == self.len() {
            return Ok(());
        }
        Err(DecodeError {
            cob_id,
            byte: data.len().min(self.len()),
            message: format!("PDO maps {} bytes, frame has {}", self.len(), data.len()),
        })
    }
}

/// Write the low `bits` of `v` at `out[at..]`, little endian; the bytes written.
#[inline]
fn put(out: &mut [u8; 8], at: usize, bits: u8, v: u32) -> usize {
    let n = usize::from(bits / 8);
    match n {
        1 => out[at] = v as u8,
        2 => out[at..at + 2].copy_from_slice(&(v as u16).to_le_bytes()),
        _ => out[at..at + 4].copy_from_slice(&v.to_le_bytes()),
    }
    n
}

/// The `bits`-bit little-endian value at `data[at..]`, zero-extended.
#[inline]
fn take(data: &[u8], at: usize, bits: u8) -> u32 {
    match bits / 8 {
        1 => u32::from(data[at]),
        2 => u32::from(u16::from_le_bytes([data[at], data[at + 1]])),
        _ => u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]]),
    }
}
