//! An object dictionary, the expedited SDO protocol on it (server and
//! client), and its export as an EDS file (CiA 306).

use std::collections::BTreeMap;
use std::fmt::Write as _;

mod drive;
pub mod entries;

pub use drive::drive_dictionary;
use entries::Object;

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
    pub const fn size(self) -> usize {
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

    /// Add or replace the entry of a named object, holding `value`.
    pub fn insert_object(&mut self, object: Object, value: u32) {
        self.insert(
            object.index,
            object.sub,
            Entry {
                name: object.name.into(),
                data_type: object.data_type,
                access: object.access,
                pdo_mappable: object.pdo_mappable,
                value,
            },
        );
    }

    /// The value of a named object; `None` if the dictionary lacks it.
    #[inline]
    pub fn value(&self, object: Object) -> Option<u32> {
        self.get(object.index, object.sub).map(|e| e.value)
    }

    /// Set a named object's value as the device itself does (no access
    /// check); `false` if the dictionary lacks it.
    #[inline]
    pub fn set_value(&mut self, object: Object, value: u32) -> bool {
        self.set(object.index, object.sub, value)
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
        let (mandatory, optional, manufacturer, profile) = eds_object_lists(&indices);
        for (title, list) in [
            ("MandatoryObjects", &mandatory),
            ("OptionalObjects", &optional),
            ("ManufacturerObjects", &manufacturer),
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

/// The EDS's object lists (CiA 306): mandatory (device type, error
/// register, identity), the other communication objects, the
/// manufacturer-specific and the device profile objects.
fn eds_object_lists(indices: &[u16]) -> (Vec<u16>, Vec<u16>, Vec<u16>, Vec<u16>) {
    use entries::{DEVICE_TYPE, ERROR_REGISTER, IDENTITY, MANUFACTURER_AREA, PROFILE_AREA};
    let mandatory = [DEVICE_TYPE.index, ERROR_REGISTER.index, IDENTITY[0].index];
    let pick = |f: &dyn Fn(u16) -> bool| indices.iter().copied().filter(|i| f(*i)).collect();
    (
        pick(&|i| mandatory.contains(&i)),
        pick(&|i| !mandatory.contains(&i) && i < MANUFACTURER_AREA),
        pick(&|i| (MANUFACTURER_AREA..PROFILE_AREA).contains(&i)),
        pick(&|i| i >= PROFILE_AREA),
    )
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
