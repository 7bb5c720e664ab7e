//! The object dictionary of the emulated CiA 402 servo drive.

use super::ObjectDictionary;
use super::entries::*;
use crate::cob;

/// The object dictionary of an emulated CiA 402 servo drive in cyclic
/// synchronous modes (8, 9, 10), with its `rated_torque` (mN m) in
/// [`MOTOR_RATED_TORQUE`].
pub fn drive_dictionary(node: u8, rated_torque_mnm: u32) -> ObjectDictionary {
    let mut od = ObjectDictionary::new();
    for (object, value) in communication(node)
        .into_iter()
        .chain(pdo_parameters(node))
        .chain(mated_ports())
        .chain(profile(rated_torque_mnm))
    {
        od.insert_object(object, value);
    }
    // Modes of operation: none (0), CSP (8), CSV (9), CST (10); anything
    // else is refused, not stored.
    let m = MODES_OF_OPERATION;
    od.restrict(m.index, m.sub, &[0, 8, 9, 10]);
    od
}

/// The CiA 402 device profile number and, in the upper word, its device
/// class (servo drive).
const CIA402_SERVO_DRIVE: u32 = (0x0002 << 16) | 402;

/// The communication objects outside the PDO parameters, with their values.
fn communication(node: u8) -> [(Object, u32); 9] {
    let [count, vendor, product, revision, serial] = IDENTITY;
    [
        (DEVICE_TYPE, CIA402_SERVO_DRIVE),
        (ERROR_REGISTER, 0),
        // The SYNC period in us; 0 = not checked. A drive uses it to
        // refuse a command older than one cycle (a SYNC was lost in between).
        (COMMUNICATION_CYCLE_PERIOD, 0),
        (PRODUCER_HEARTBEAT_TIME, 100),
        (count, 4),
        (vendor, 0),
        (product, 0x0402),
        (revision, 1),
        (serial, u32::from(node)),
    ]
}

/// The manufacturer-specific mated-port records, empty (no neighbour)
/// until the drive knows its mates.
fn mated_ports() -> Vec<(Object, u32)> {
    let mut v = Vec::new();
    for record in [MATED_PORT_INPUT, MATED_PORT_OUTPUT] {
        v.push((record[0], 4));
        v.extend(record[1..].iter().map(|o| (*o, 0)));
    }
    v
}

/// Four RPDOs and four TPDOs, on the predefined connection set's COB-IDs,
/// synchronous (transmission type 1), nothing mapped.
fn pdo_parameters(node: u8) -> Vec<(Object, u32)> {
    let mut v = Vec::new();
    for (params, cobs) in [(RPDO, cob::RPDO), (TPDO, cob::TPDO)] {
        for (p, base) in (0..4u8).zip(cobs) {
            v.push((params.communication_count(p), 2));
            v.push((params.cob_id(p), base + u32::from(node)));
            v.push((params.transmission_type(p), 1));
            v.push((params.mapping_count(p), 0));
            v.extend((1..=8).map(|k| (params.mapped(p, k), 0)));
        }
    }
    v
}

/// The CiA 402 objects, with their values.
fn profile(rated_torque_mnm: u32) -> Vec<(Object, u32)> {
    let [limits, min, max] = SOFTWARE_POSITION_LIMIT;
    let [resolution, increments, revolutions] = POSITION_ENCODER_RESOLUTION;
    let [additional, link] = ADDITIONAL_POSITION_ACTUAL_VALUE;
    vec![
        (ERROR_CODE, 0),
        (CONTROLWORD, 0),
        (STATUSWORD, 0x40),
        (MODES_OF_OPERATION, 0),
        (MODES_OF_OPERATION_DISPLAY, 0),
        (POSITION_ACTUAL_VALUE, 0),
        (VELOCITY_ACTUAL_VALUE, 0),
        (TARGET_TORQUE, 0),
        (MOTOR_RATED_TORQUE, rated_torque_mnm),
        (TORQUE_ACTUAL_VALUE, 0),
        // Sub 1 is the link-side (secondary) encoder, in the resolution's
        // increments per link revolution.
        (additional, 1),
        (link, 0),
        // Position counts per motor revolution, so a master can scale the
        // position without knowing the encoder (the emulated drive's 20 bits).
        (resolution, 2),
        (increments, 1 << 20),
        (revolutions, 1),
        (TARGET_POSITION, 0),
        // Software position limits, in the position's counts; the defaults
        // are the widest, so no limit until a master writes them.
        (limits, 2),
        (min, i32::MIN as u32),
        (max, i32::MAX as u32),
        (TARGET_VELOCITY, 0),
        (SUPPORTED_DRIVE_MODES, (1 << 7) | (1 << 8) | (1 << 9)),
    ]
}
