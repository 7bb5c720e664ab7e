//! PDO mapping configured by SDO, as a master does in pre-operational.

use mrr_canopen::od::{SdoResponse, drive_dictionary, sdo_decode_response, sdo_download_request};
use mrr_canopen::pdo::{MapError, Mapped, PdoMap};

fn write(od: &mut mrr_canopen::od::ObjectDictionary, index: u16, sub: u8, value: u32, size: usize) {
    let r = od.serve_sdo(&sdo_download_request(index, sub, value, size).unwrap());
    assert_eq!(
        sdo_decode_response(0x581, &r, index, sub),
        Ok(SdoResponse::Downloaded),
        "0x{index:04X}:{sub}"
    );
}

#[test]
fn cyclic_synchronous_torque_mapping_round_trips() {
    let mut od = drive_dictionary(1, 810);
    // RPDO1: controlword + target torque; TPDO1: statusword + position + torque.
    write(&mut od, 0x1600, 0, 0, 1);
    write(
        &mut od,
        0x1600,
        1,
        Mapped {
            index: 0x6040,
            sub: 0,
            bits: 16,
        }
        .entry(),
        4,
    );
    write(&mut od, 0x1600, 2, 0x6071_0010, 4);
    write(&mut od, 0x1600, 0, 2, 1);
    write(&mut od, 0x1A00, 1, 0x6041_0010, 4);
    write(&mut od, 0x1A00, 2, 0x6064_0020, 4);
    write(&mut od, 0x1A00, 3, 0x6077_0010, 4);
    write(&mut od, 0x1A00, 0, 3, 1);
    let rx = PdoMap::from_dictionary(&od, 0x1600).unwrap();
    let tx = PdoMap::from_dictionary(&od, 0x1A00).unwrap();
    assert_eq!((rx.len(), tx.len()), (4, 8));
    // The master's RPDO: enable operation, -123 per mille torque.
    let torque = (-123i16) as u16;
    let frame = [0x0F, 0x00, torque.to_le_bytes()[0], torque.to_le_bytes()[1]];
    rx.unpack(0x201, &frame, &mut od).unwrap();
    assert_eq!(od.get(0x6040, 0).unwrap().value, 0x0F);
    assert_eq!(od.get(0x6071, 0).unwrap().value as u16 as i16, -123);
    // The drive's TPDO carries what it set.
    od.set(0x6041, 0, 0x0237);
    od.set(0x6064, 0, (-100_000i32) as u32);
    od.set(0x6077, 0, 55);
    let mut out = [0u8; 8];
    assert_eq!(tx.pack(&od, &mut out), 8);
    assert_eq!(u16::from_le_bytes([out[0], out[1]]), 0x0237);
    assert_eq!(
        i32::from_le_bytes([out[2], out[3], out[4], out[5]]),
        -100_000
    );
    assert_eq!(u16::from_le_bytes([out[6], out[7]]), 55);
    let e = rx.unpack(0x201, &[0x0F], &mut od).unwrap_err();
    assert_eq!((e.cob_id, e.byte), (0x201, 1));
}

#[test]
fn unusable_mappings_are_refused() {
    let mut od = drive_dictionary(1, 810);
    write(&mut od, 0x1601, 1, 0x1000_0020, 4); // device type: not mappable
    write(&mut od, 0x1601, 0, 1, 1);
    assert!(matches!(
        PdoMap::from_dictionary(&od, 0x1601),
        Err(MapError::NotMappable { object: 0x1000, .. })
    ));
    write(&mut od, 0x1602, 1, 0x6040_0020, 4); // 32 bits of a 16-bit object
    write(&mut od, 0x1602, 0, 1, 1);
    assert!(matches!(
        PdoMap::from_dictionary(&od, 0x1602),
        Err(MapError::Length { .. })
    ));
    for s in 1..=3 {
        write(&mut od, 0x1603, s, 0x6064_0020, 4);
    }
    write(&mut od, 0x1603, 0, 3, 1); // 96 bits
    assert!(matches!(
        PdoMap::from_dictionary(&od, 0x1603),
        Err(MapError::Length { .. })
    ));
    assert!(matches!(
        PdoMap::from_dictionary(&od, 0x1700),
        Err(MapError::NoParameter { index: 0x1700 })
    ));
}
