//! The CiA 301 and CiA 402 objects by name: the one table of object
//! indices in the toolkit. Code elsewhere names an entry (`CONTROLWORD`),
//! never its index, so an index is written once, here, with its
//! sub-index, type, access, mappability and the name an EDS file gives it.
//!
//! Adding an object is one `pub const` (a record: one per sub-index, or a
//! `const fn` of the sub-index); a dictionary that holds it lists it with
//! its default value (see [`super::drive_dictionary`]).
//!
//! ```
//! use mrr_canopen::od::entries::{CONTROLWORD, TARGET_TORQUE};
//! assert_eq!((CONTROLWORD.index, CONTROLWORD.sub, CONTROLWORD.bits()), (0x6040, 0, 16));
//! assert_eq!(TARGET_TORQUE.mapping(), 0x6071_0010);
//! ```

use super::{Access, DataType};
use Access::{Const, Ro, Rw};
use DataType::{I8, I16, I32, U8, U16, U32};

/// One entry of an object dictionary, by name: where it sits and what it
/// holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Object {
    /// Object index.
    pub index: u16,
    /// Sub-index (0 for a variable).
    pub sub: u8,
    /// Data type.
    pub data_type: DataType,
    /// Access rights.
    pub access: Access,
    /// Whether it may be mapped into a PDO.
    pub pdo_mappable: bool,
    /// Its name (the EDS file's `ParameterName`).
    pub name: &'static str,
}

impl Object {
    const fn new(
        index: u16,
        sub: u8,
        data_type: DataType,
        access: Access,
        pdo_mappable: bool,
        name: &'static str,
    ) -> Object {
        Object {
            index,
            sub,
            data_type,
            access,
            pdo_mappable,
            name,
        }
    }

    /// Length, bits.
    pub const fn bits(self) -> u8 {
        8 * self.data_type.size() as u8
    }

    /// Its PDO mapping-entry value (CiA 301): `index << 16 | sub << 8 | bits`.
    pub const fn mapping(self) -> u32 {
        ((self.index as u32) << 16) | ((self.sub as u32) << 8) | self.bits() as u32
    }
}

/// The first index of the manufacturer-specific area (CiA 301).
pub const MANUFACTURER_AREA: u16 = 0x2000;
/// The first index of the standardized device profile area (CiA 301).
pub const PROFILE_AREA: u16 = 0x6000;

// ---- CiA 301 communication profile area ---------------------------------

/// 0x1000: device type (profile number in the low word, the profile's
/// device class in the high one).
pub const DEVICE_TYPE: Object = Object::new(0x1000, 0, U32, Const, false, "Device type");
/// 0x1001: error register.
pub const ERROR_REGISTER: Object = Object::new(0x1001, 0, U8, Ro, true, "Error register");
/// 0x1006: the SYNC period, us; 0 = not checked.
pub const COMMUNICATION_CYCLE_PERIOD: Object =
    Object::new(0x1006, 0, U32, Rw, false, "Communication cycle period");
/// 0x1017: producer heartbeat time, ms.
pub const PRODUCER_HEARTBEAT_TIME: Object =
    Object::new(0x1017, 0, U16, Rw, false, "Producer heartbeat time");

/// The identity object 0x1018, its sub-indices 0 (count) to 4.
pub const IDENTITY: [Object; 5] = [
    Object::new(0x1018, 0, U8, Ro, false, "Highest sub-index supported"),
    Object::new(0x1018, 1, U32, Ro, false, "Vendor-ID"),
    Object::new(0x1018, 2, U32, Ro, false, "Product code"),
    Object::new(0x1018, 3, U32, Ro, false, "Revision number"),
    Object::new(0x1018, 4, U32, Ro, false, "Serial number"),
];

/// The parameters of one direction's PDOs (CiA 301): the communication
/// record of PDO `n` (0-based) at `communication + n`, its mapping record at
/// `mapping + n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PdoParameters {
    communication: u16,
    mapping: u16,
    /// "RPDO" or "TPDO", for the entries' names.
    kind: Kind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Receive,
    Transmit,
}

/// The RPDOs' parameters: communication 0x1400 + n, mapping 0x1600 + n.
pub const RPDO: PdoParameters = PdoParameters {
    communication: 0x1400,
    mapping: 0x1600,
    kind: Kind::Receive,
};
/// The TPDOs' parameters: communication 0x1800 + n, mapping 0x1A00 + n.
pub const TPDO: PdoParameters = PdoParameters {
    communication: 0x1800,
    mapping: 0x1A00,
    kind: Kind::Transmit,
};

impl PdoParameters {
    const fn rx(self) -> bool {
        matches!(self.kind, Kind::Receive)
    }

    /// Sub 0 of PDO `n`'s communication record.
    pub const fn communication_count(self, n: u8) -> Object {
        let name = if self.rx() {
            "RPDO communication parameter"
        } else {
            "TPDO communication parameter"
        };
        Object::new(self.communication + n as u16, 0, U8, Ro, false, name)
    }
    /// PDO `n`'s COB-ID.
    pub const fn cob_id(self, n: u8) -> Object {
        let name = if self.rx() {
            "COB-ID used by RPDO"
        } else {
            "COB-ID used by TPDO"
        };
        Object::new(self.communication + n as u16, 1, U32, Rw, false, name)
    }
    /// PDO `n`'s transmission type.
    pub const fn transmission_type(self, n: u8) -> Object {
        Object::new(
            self.communication + n as u16,
            2,
            U8,
            Rw,
            false,
            "Transmission type",
        )
    }
    /// The index of PDO `n`'s mapping record.
    pub const fn mapping_index(self, n: u8) -> u16 {
        self.mapping + n as u16
    }
    /// Sub 0 of PDO `n`'s mapping: how many objects it maps.
    pub const fn mapping_count(self, n: u8) -> Object {
        let name = if self.rx() {
            "RPDO mapping entries"
        } else {
            "TPDO mapping entries"
        };
        Object::new(self.mapping_index(n), 0, U8, Rw, false, name)
    }
    /// Entry `k` (1..=8) of PDO `n`'s mapping.
    pub const fn mapped(self, n: u8, k: u8) -> Object {
        let name = if self.rx() {
            "RPDO mapped object"
        } else {
            "TPDO mapped object"
        };
        Object::new(self.mapping_index(n), k, U32, Rw, false, name)
    }
}

// ---- Manufacturer-specific area -----------------------------------------

/// 0x2100: the mated port on the drive's input side (towards the base), as
/// a connector id line would report it: sub 0 (count); 1 the serial number
/// of the nearest drive that way (0: none, the base flange); 2 that drive's
/// port, by its letter (`A` axial, `R` radial, ASCII; the base flange's
/// port when there is no drive); 3 this drive's own port, likewise; 4 the
/// key twist of the mate, in whole degrees (0 to 359).
pub const MATED_PORT_INPUT: [Object; 5] = mated_port(0x2100, "Mated port, input side");
/// 0x2101: the mated port on the drive's output side (towards the tool),
/// with the sub-indices of [`MATED_PORT_INPUT`] (a serial of 0: no drive
/// further on, the tool flange's port).
pub const MATED_PORT_OUTPUT: [Object; 5] = mated_port(0x2101, "Mated port, output side");

const fn mated_port(index: u16, name: &'static str) -> [Object; 5] {
    [
        Object::new(index, 0, U8, Const, false, name),
        Object::new(index, 1, U32, Ro, false, "Neighbour serial number"),
        Object::new(index, 2, U8, Ro, false, "Neighbour port"),
        Object::new(index, 3, U8, Ro, false, "Own port"),
        Object::new(index, 4, U16, Ro, false, "Key twist, deg"),
    ]
}

// ---- CiA 402 drive profile ----------------------------------------------

/// 0x603F: the code of the last error.
pub const ERROR_CODE: Object = Object::new(0x603F, 0, U16, Ro, true, "Error code");
/// 0x6040: controlword.
pub const CONTROLWORD: Object = Object::new(0x6040, 0, U16, Rw, true, "Controlword");
/// 0x6041: statusword.
pub const STATUSWORD: Object = Object::new(0x6041, 0, U16, Ro, true, "Statusword");
/// 0x6060: modes of operation (8 CSP, 9 CSV, 10 CST).
pub const MODES_OF_OPERATION: Object = Object::new(0x6060, 0, I8, Rw, true, "Modes of operation");
/// 0x6061: the mode in effect.
pub const MODES_OF_OPERATION_DISPLAY: Object =
    Object::new(0x6061, 0, I8, Ro, true, "Modes of operation display");
/// 0x6064: position actual value, encoder counts.
pub const POSITION_ACTUAL_VALUE: Object =
    Object::new(0x6064, 0, I32, Ro, true, "Position actual value");
/// 0x6065: following-error window (not in the emulated drive: the
/// controller watches it in cyclic synchronous torque mode).
pub const FOLLOWING_ERROR_WINDOW: Object =
    Object::new(0x6065, 0, U32, Rw, false, "Following error window");
/// 0x6066: following-error time-out, ms (see [`FOLLOWING_ERROR_WINDOW`]).
pub const FOLLOWING_ERROR_TIME_OUT: Object =
    Object::new(0x6066, 0, U16, Rw, false, "Following error time out");
/// 0x606C: velocity actual value, counts/s.
pub const VELOCITY_ACTUAL_VALUE: Object =
    Object::new(0x606C, 0, I32, Ro, true, "Velocity actual value");
/// 0x6071: target torque, per mille of the motor rated torque.
pub const TARGET_TORQUE: Object = Object::new(0x6071, 0, I16, Rw, true, "Target torque");
/// 0x6076: motor rated torque, mN m.
pub const MOTOR_RATED_TORQUE: Object = Object::new(0x6076, 0, U32, Rw, false, "Motor rated torque");
/// 0x6077: torque actual value, per mille of the rated torque.
pub const TORQUE_ACTUAL_VALUE: Object =
    Object::new(0x6077, 0, I16, Ro, true, "Torque actual value");
/// 0x607A: target position.
pub const TARGET_POSITION: Object = Object::new(0x607A, 0, I32, Rw, true, "Target position");
/// 0x607D: software position limits, in [`POSITION_ACTUAL_VALUE`]'s counts:
/// sub 0 (count), 1 (min), 2 (max).
pub const SOFTWARE_POSITION_LIMIT: [Object; 3] = [
    Object::new(0x607D, 0, U8, Const, false, "Highest sub-index supported"),
    Object::new(0x607D, 1, I32, Rw, false, "Min position limit"),
    Object::new(0x607D, 2, I32, Rw, false, "Max position limit"),
];
/// 0x608F: position encoder resolution: sub 0 (count), 1 (encoder
/// increments), 2 (motor revolutions).
pub const POSITION_ENCODER_RESOLUTION: [Object; 3] = [
    Object::new(0x608F, 0, U8, Const, false, "Highest sub-index supported"),
    Object::new(0x608F, 1, U32, Ro, false, "Encoder increments"),
    Object::new(0x608F, 2, U32, Ro, false, "Motor revolutions"),
];
/// 0x60E4: additional position actual value: sub 0 (count), 1 (the link-side
/// encoder, in [`POSITION_ENCODER_RESOLUTION`]'s increments per link
/// revolution).
pub const ADDITIONAL_POSITION_ACTUAL_VALUE: [Object; 2] = [
    Object::new(0x60E4, 0, U8, Const, false, "Highest sub-index supported"),
    Object::new(0x60E4, 1, I32, Ro, true, "Additional position actual value"),
];
/// 0x60FF: target velocity.
pub const TARGET_VELOCITY: Object = Object::new(0x60FF, 0, I32, Rw, true, "Target velocity");
/// 0x6502: supported drive modes (bit 7 CSP, 8 CSV, 9 CST).
pub const SUPPORTED_DRIVE_MODES: Object =
    Object::new(0x6502, 0, U32, Ro, false, "Supported drive modes");

// ---- Values the objects above hold ---------------------------------------

/// CiA 301 and CiA 402 error codes, as [`ERROR_CODE`] and an EMCY carry them.
pub mod error_code {
    /// Continuous over-current (CiA 301 table 21).
    pub const CONTINUOUS_OVER_CURRENT: u16 = 0x2310;
    /// Reference limit: the position left the software position limits
    /// (CiA 402).
    pub const REFERENCE_LIMIT: u16 = 0x8612;
}
