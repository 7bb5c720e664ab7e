//! An object dictionary, the expedited SDO protocol on it (server and
//! client), and its export as an EDS file (CiA 306).

use std::collections::BTreeMap;
use std::fmt::Write as _;

/// CANopen basic data types (CiA 301 table 44 codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    /// INTEGER8, 0x0002.
    I8,
    /// INTEGER16, 0x0003.
    I16,
    /// INTEGER32, 0x0004.
    I32,
    /// UNSIGNED8, 0x0005.
    U8,
    /// UNSIGNED16, 0x0006.
    U16,
    /// UNSIGNED32, 0x0007.
    U32,
}

impl DataType {
    /// Size in bytes.
    pub fn size(self) -> usize {
        match self {
            DataType::I8 | DataType::U8 => 1,
            DataType::I16 | DataType::U16 => 2,
            DataType::I32 | DataType::U32 => 4,
        }
    }
    /// The CiA 301 data type code.
    pub fn code(self) -> u16 {
        match self {
            DataType::I8 => 0x0002,
            DataType::I16 => 0x0003,
            DataType::I32 => 0x0004,
            DataType::U8 => 0x0005,
            DataType::U16 => 0x0006,
            DataType::U32 => 0x0007,
        }
    }
}

/// Access rights.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Read only.
    Ro,
    /// Read and write.
    Rw,
    /// Constant.
    Const,
}

impl Access {
    fn eds(self) -> &'static str {
        match self {
            Access::Ro => "ro",
            Access::Rw => "rw",
            Access::Const => "const",
        }
    }
}

/// One entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// Name.
    pub name: String,
    /// Type.
    pub data_type: DataType,
    /// Access.
    pub access: Access,
    /// Whether it may be mapped into a PDO.
    pub pdo_mappable: bool,
    /// Value, little endian, `data_type.size()` bytes.
    pub value: u32,
}

/// SDO abort codes used here (CiA 301 table 22).
pub mod abort {
    /// Object does not exist in the object dictionary.
    pub const NO_OBJECT: u32 = 0x0602_0000;
    /// Sub-index does not exist.
    pub const NO_SUBINDEX: u32 = 0x0609_0011;
    /// Attempt to write a read only object.
    pub const READ_ONLY: u32 = 0x0601_0002;
    /// Data type does not match, length of service parameter does not match.
    pub const LENGTH_MISMATCH: u32 = 0x0607_0010;
    /// Client/server command specifier not valid or unknown.
    pub const BAD_COMMAND: u32 = 0x0504_0001;
    /// Invalid value for parameter (download only).
    pub const VALUE_RANGE: u32 = 0x0609_0030;
}

/// An object dictionary.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ObjectDictionary {
    entries: BTreeMap<(u16, u8), Entry>,
    /// Objects a write may set only to one of these values.
    allowed: BTreeMap<(u16, u8), Vec<u32>>,
}

impl ObjectDictionary {
    /// An empty dictionary.
    pub fn new() -> Self {
        Self::default()
    }

    /// Let SDO writes set `index:sub` only to one of `values`; any other
    /// value is aborted with [`abort::VALUE_RANGE`].
    pub fn restrict(&mut self, index: u16, sub: u8, values: &[u32]) {
        self.allowed.insert((index, sub), values.to_vec());
    }

    /// Add or replace an entry.
    pub fn insert(&mut self, index: u16, sub: u8, entry: Entry) {
        self.entries.insert((index, sub), entry);
    }

    /// The entry at `index:sub`.
    pub fn get(&self, index: u16, sub: u8) -> Option<&Entry> {
        self.entries.get(&(index, sub))
    }

    /// Set a value as the device itself does (no access check).
    pub fn set(&mut self, index: u16, sub: u8, value: u32) -> bool {
        match self.entries.get_mut(&(index, sub)) {
            Some(e) => {
                e.value = value;
                true
            }
            None => false,
        }
    }

    /// Serve one SDO request (8 bytes from 0x600 + node); the response for
    /// 0x580 + node. Expedited transfers only; anything else aborts.
    pub fn serve_sdo(&mut self, req: &[u8]) -> [u8; 8] {
        let mut resp = [0u8; 8];
        if req.len() != 8 {
            return abort_frame(0, 0, abort::BAD_COMMAND);
        }
        let index = u16::from_le_bytes([req[1], req[2]]);
        let sub = req[3];
        resp[1..4].copy_from_slice(&req[1..4]);
        let exists = |od: &Self| -> Result<(), u32> {
            if od.get(index, sub).is_some() {
                Ok(())
            } else if od.entries.keys().any(|(i, _)| *i == index) {
                Err(abort::NO_SUBINDEX)
            } else {
                Err(abort::NO_OBJECT)
            }
        };
        match req[0] & 0xE0 {
            // Initiate upload (read).
            0x40 => {
                if let Err(code) = exists(self) {
                    return abort_frame(index, sub, code);
                }
                let e = &self.entries[&(index, sub)];
                let n = e.data_type.size();
                resp[0] = 0x43 | (((4 - n) as u8) << 2);
                resp[4..8].copy_from_slice(&e.value.to_le_bytes());
                resp
            }
            // Initiate download (write), expedited with size.
            0x20 if req[0] & 0x03 == 0x03 => {
                if let Err(code) = exists(self) {
                    return abort_frame(index, sub, code);
                }
                let size = 4 - usize::from((req[0] >> 2) & 0x03);
                let e = self.entries.get_mut(&(index, sub)).expect("checked above");
                if e.access != Access::Rw {
                    return abort_frame(index, sub, abort::READ_ONLY);
                }
                if size != e.data_type.size() {
                    return abort_frame(index, sub, abort::LENGTH_MISMATCH);
                }
                let mut v = [0u8; 4];
                v[..size].copy_from_slice(&req[4..4 + size]);
                let v = u32::from_le_bytes(v);
                if self
                    .allowed
                    .get(&(index, sub))
                    .is_some_and(|ok| !ok.contains(&v))
                {
                    return abort_frame(index, sub, abort::VALUE_RANGE);
                }
                let e = self.entries.get_mut(&(index, sub)).expect("checked above");
                e.value = v;
                resp[0] = 0x60;
                resp
            }
            _ => abort_frame(index, sub, abort::BAD_COMMAND),
        }
    }

    /// The dictionary as an EDS file (CiA 306), for configuration tools.
    pub fn eds(&self, product: &str, vendor: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "[FileInfo]\nFileName=mrr-drive.eds\nFileVersion=1\nFileRevision=0\nEDSVersion=4.0\nDescription={product}\n"
        );
        let _ = writeln!(
            s,
            "[DeviceInfo]\nVendorName={vendor}\nProductName={product}\nBaudRate_1000=1\nSimpleBootUpSlave=1\nGranularity=8\nNrOfRXPDO=4\nNrOfTXPDO=4\n"
        );
        let indices: Vec<u16> = {
            let mut v: Vec<u16> = self.entries.keys().map(|(i, _)| *i).collect();
            v.dedup();
            v
        };
        let mandatory: Vec<u16> = indices
            .iter()
            .copied()
            .filter(|i| [0x1000, 0x1001, 0x1018].contains(i))
            .collect();
        let optional: Vec<u16> = indices
            .iter()
            .copied()
            .filter(|i| !mandatory.contains(i) && *i < 0x2000)
            .collect();
        let profile: Vec<u16> = indices.iter().copied().filter(|i| *i >= 0x6000).collect();
        for (title, list) in [
            ("MandatoryObjects", &mandatory),
            ("OptionalObjects", &optional),
            ("ManufacturerObjects", &Vec::new()),
            ("DeviceProfileObjects", &profile),
        ] {
            let _ = writeln!(s, "[{title}]\nSupportedObjects={}", list.len());
            for (k, i) in list.iter().enumerate() {
                let _ = writeln!(s, "{}=0x{i:04X}", k + 1);
            }
            s.push('\n');
        }
        for &i in &indices {
            let subs: Vec<(&(u16, u8), &Entry)> = self.entries.range((i, 0)..=(i, 255)).collect();
            if subs.len() == 1 && *subs[0].0 == (i, 0) {
                write_var(&mut s, &format!("{i:04X}"), subs[0].1);
            } else {
                let _ = writeln!(
                    s,
                    "[{i:04X}]\nParameterName={}\nObjectType=0x9\nSubNumber={}\n",
                    subs[0].1.name,
                    subs.len()
                );
                for ((_, sub), e) in subs {
                    write_var(&mut s, &format!("{i:04X}sub{sub:X}"), e);
                }
            }
        }
        s
    }
}

fn write_var(s: &mut String, section: &str, e: &Entry) {
    let _ = writeln!(
        s,
        "[{section}]\nParameterName={}\nObjectType=0x7\nDataType=0x{:04X}\nAccessType={}\nDefaultValue=0x{:X}\nPDOMapping={}\n",
        e.name,
        e.data_type.code(),
        e.access.eds(),
        e.value,
        u8::from(e.pdo_mappable)
    );
}

fn abort_frame(index: u16, sub: u8, code: u32) -> [u8; 8] {
    let i = index.to_le_bytes();
    let c = code.to_le_bytes();
    [0x80, i[0], i[1], sub, c[0], c[1], c[2], c[3]]
}

/// Client side: an expedited read request.
pub fn sdo_upload_request(index: u16, sub: u8) -> [u8; 8] {
    let i = index.to_le_bytes();
    [0x40, i[0], i[1], sub, 0, 0, 0, 0]
}

/// Client side: an expedited write request of `size` (1, 2 or 4) bytes.
pub fn sdo_download_request(index: u16, sub: u8, value: u32, size: usize) -> Option<[u8; 8]> {
    if !matches!(size, 1 | 2 | 4) {
        return None;
    }
    let i = index.to_le_bytes();
    let v = value.to_le_bytes();
    let mut r = [
        0x23 | (((4 - size) as u8) << 2),
        i[0],
        i[1],
        sub,
        0,
        0,
        0,
        0,
    ];
    r[4..4 + size].copy_from_slice(&v[..size]);
    Some(r)
}

/// What an SDO response says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SdoResponse {
    /// The write was accepted.
    Downloaded,
    /// The value read, and its size in bytes.
    Uploaded(u32, usize),
    /// The server aborted with this code.
    Aborted(u32),
}

/// Client side: decode a response for `index:sub`; errors name the byte.
pub fn sdo_decode_response(
    cob_id: u32,
    resp: &[u8],
    index: u16,
    sub: u8,
) -> Result<SdoResponse, crate::DecodeError> {
    let err = |byte: usize, message: String| crate::DecodeError {
        cob_id,
        byte,
        message,
    };
    if resp.len() != 8 {
        return Err(err(
            resp.len(),
            format!("an SDO carries 8 bytes, this one {}", resp.len()),
        ));
    }
    let (i, s) = (u16::from_le_bytes([resp[1], resp[2]]), resp[3]);
    if i != index {
        return Err(err(1, format!("index 0x{i:04X}, expected 0x{index:04X}")));
    }
    if s != sub {
        return Err(err(3, format!("sub-index {s}, expected {sub}")));
    }
    match resp[0] {
        0x60 => Ok(SdoResponse::Downloaded),
        0x80 => Ok(SdoResponse::Aborted(u32::from_le_bytes([
            resp[4], resp[5], resp[6], resp[7],
        ]))),
        c if c & 0xE3 == 0x43 => {
            let size = 4 - usize::from((c >> 2) & 0x03);
            let mut v = [0u8; 4];
            v[..size].copy_from_slice(&resp[4..4 + size]);
            Ok(SdoResponse::Uploaded(u32::from_le_bytes(v), size))
        }
        c => Err(err(
            0,
            format!("0x{c:02X} is not an expedited SDO response"),
        )),
    }
}

/// The object dictionary of an emulated CiA 402 servo drive in cyclic
/// synchronous modes (8, 9, 10), with its `rated_torque` (mN m) in 0x6076.
pub fn drive_dictionary(node: u8, rated_torque_mnm: u32) -> ObjectDictionary {
    use Access::*;
    use DataType::*;
    let mut od = ObjectDictionary::new();
    let mut put = |index: u16,
                   sub: u8,
                   name: &str,
                   data_type: DataType,
                   access: Access,
                   pdo_mappable: bool,
                   value: u32| {
        od.insert(
            index,
            sub,
            Entry {
                name: name.into(),
                data_type,
                access,
                pdo_mappable,
                value,
            },
        );
    };
    // 0x1000: CiA 402 device profile (0x0192), servo drive (0x0002 in the upper word).
    put(0x1000, 0, "Device type", U32, Const, false, 0x0002_0192);
    put(0x1001, 0, "Error register", U8, Ro, true, 0);
    // 0x1006: the SYNC period in us; 0 = not checked. A drive uses it to
    // refuse a command older than one cycle (a SYNC was lost in between).
    put(0x1006, 0, "Communication cycle period", U32, Rw, false, 0);
    put(0x1017, 0, "Producer heartbeat time", U16, Rw, false, 100);
    for (sub, name, v) in [
        (0, "Highest sub-index supported", 4),
        (1, "Vendor-ID", 0),
        (2, "Product code", 0x0402),
        (3, "Revision number", 1),
        (4, "Serial number", u32::from(node)),
    ] {
        put(
            0x1018,
            sub,
            name,
            if sub == 0 { U8 } else { U32 },
            Ro,
            false,
            v,
        );
    }
    for p in 0..4u16 {
        let n = u32::from(node);
        put(
            0x1400 + p,
            0,
            "RPDO communication parameter",
            U8,
            Ro,
            false,
            2,
        );
        put(
            0x1400 + p,
            1,
            "COB-ID used by RPDO",
            U32,
            Rw,
            false,
            [0x200, 0x300, 0x400, 0x500][p as usize] + n,
        );
        put(0x1400 + p, 2, "Transmission type", U8, Rw, false, 1);
        put(
            0x1800 + p,
            0,
            "TPDO communication parameter",
            U8,
            Ro,
            false,
            2,
        );
        put(
            0x1800 + p,
            1,
            "COB-ID used by TPDO",
            U32,
            Rw,
            false,
            [0x180, 0x280, 0x380, 0x480][p as usize] + n,
        );
        put(0x1800 + p, 2, "Transmission type", U8, Rw, false, 1);
        put(0x1600 + p, 0, "RPDO mapping entries", U8, Rw, false, 0);
        put(0x1A00 + p, 0, "TPDO mapping entries", U8, Rw, false, 0);
        for s in 1..=8u8 {
            put(0x1600 + p, s, "RPDO mapped object", U32, Rw, false, 0);
            put(0x1A00 + p, s, "TPDO mapped object", U32, Rw, false, 0);
        }
    }
    put(0x603F, 0, "Error code", U16, Ro, true, 0);
    put(0x6040, 0, "Controlword", U16, Rw, true, 0);
    put(0x6041, 0, "Statusword", U16, Ro, true, 0x40);
    put(0x6060, 0, "Modes of operation", I8, Rw, true, 0);
    put(0x6061, 0, "Modes of operation display", I8, Ro, true, 0);
    put(0x6064, 0, "Position actual value", I32, Ro, true, 0);
    put(0x606C, 0, "Velocity actual value", I32, Ro, true, 0);
    put(0x6071, 0, "Target torque", I16, Rw, true, 0);
    put(
        0x6076,
        0,
        "Motor rated torque",
        U32,
        Rw,
        false,
        rated_torque_mnm,
    );
    put(0x6077, 0, "Torque actual value", I16, Ro, true, 0);
    // 0x60E4: additional position actual value; sub 1 is the link-side
    // (secondary) encoder, in 0x608F:1 increments per link revolution.
    put(
        0x60E4,
        0,
        "Highest sub-index supported",
        U8,
        Const,
        false,
        1,
    );
    put(
        0x60E4,
        1,
        "Additional position actual value",
        I32,
        Ro,
        true,
        0,
    );
    // 0x608F: position counts per motor revolution, so a master can scale
    // 0x6064 without knowing the encoder (the emulated drive's 20 bits).
    put(
        0x608F,
        0,
        "Highest sub-index supported",
        U8,
        Const,
        false,
        2,
    );
    put(0x608F, 1, "Encoder increments", U32, Ro, false, 1 << 20);
    put(0x608F, 2, "Motor revolutions", U32, Ro, false, 1);
    put(0x607A, 0, "Target position", I32, Rw, true, 0);
    // 0x607D: software position limits, in 0x6064's counts; the defaults
    // are the widest, so no limit until a master writes them.
    put(
        0x607D,
        0,
        "Highest sub-index supported",
        U8,
        Const,
        false,
        2,
    );
    put(
        0x607D,
        1,
        "Min position limit",
        I32,
        Rw,
        false,
        i32::MIN as u32,
    );
    put(
        0x607D,
        2,
        "Max position limit",
        I32,
        Rw,
        false,
        i32::MAX as u32,
    );
    put(0x60FF, 0, "Target velocity", I32, Rw, true, 0);
    put(
        0x6502,
        0,
        "Supported drive modes",
        U32,
        Ro,
        false,
        (1 << 7) | (1 << 8) | (1 << 9),
    );
    // Modes of operation: none (0), CSP (8), CSV (9), CST (10); anything
    // else is refused, not stored.
    od.restrict(0x6060, 0, &[0, 8, 9, 10]);
    od
}
