//! The PDOs of the closed loop in cyclic synchronous torque mode, written
//! once: the controller's boot writes these mappings into each drive and
//! the controller encodes RPDO1 and decodes the TPDOs with them; the drive
//! reads the same mappings back from its dictionary
//! ([`PdoMap::from_dictionary`]) to decode and encode its side.

use mrr_canopen::od::entries::{
    ADDITIONAL_POSITION_ACTUAL_VALUE, CONTROLWORD, POSITION_ACTUAL_VALUE, STATUSWORD,
    TARGET_TORQUE, TORQUE_ACTUAL_VALUE,
};
use mrr_canopen::pdo::PdoMap;

/// RPDO1, master to drive: controlword, target torque (per mille of the
/// rated torque).
pub const RPDO1: PdoMap = PdoMap::of(&[CONTROLWORD, TARGET_TORQUE]);

/// TPDO1, drive to master at every SYNC: statusword, position actual value
/// (motor encoder counts), torque actual value.
pub const TPDO1: PdoMap = PdoMap::of(&[STATUSWORD, POSITION_ACTUAL_VALUE, TORQUE_ACTUAL_VALUE]);

/// TPDO2, for joints under the robust law: the link encoder.
pub const TPDO2: PdoMap = PdoMap::of(&[ADDITIONAL_POSITION_ACTUAL_VALUE[1]]);
