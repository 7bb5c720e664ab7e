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

/// A mapping built from named objects: statusword, position actual value,
/// torque actual value (CiA 402's cyclic synchronous TPDO1).
const TX: PdoMap = PdoMap::of(&[
    mrr_canopen::od::entries::STATUSWORD,
    mrr_canopen::od::entries::POSITION_ACTUAL_VALUE,
    mrr_canopen::od::entries::TORQUE_ACTUAL_VALUE,
]);

/// The SDO expedited download of `size` bytes of `value` to `index:sub`,
/// byte by byte as CiA 301 lays it out (command specifier 0x23 with the
/// unused byte count in bits 2-3).
fn cia301_download(index: u16, sub: u8, value: u32, size: usize) -> [u8; 8] {
    let v = value.to_le_bytes();
    let mut r = [
        0x23 | (((4 - size) as u8) << 2),
        index as u8,
        (index >> 8) as u8,
        sub,
        0,
        0,
        0,
        0,
    ];
    r[4..4 + size].copy_from_slice(&v[..size]);
    r
}

#[test]
fn the_writes_of_a_named_mapping_are_cia_301_mapping_entries_and_the_drive_reads_them_back() {
    // CiA 301: each mapping entry is index << 16 | sub << 8 | bits, written
    // between a 0 and the final count into sub-index 0.
    let entry = |index: u32, sub: u32, bits: u32| (index << 16) | (sub << 8) | bits;
    let expected = [
        cia301_download(0x1A02, 0, 0, 1),
        cia301_download(0x1A02, 1, entry(0x6041, 0, 16), 4),
        cia301_download(0x1A02, 2, entry(0x6064, 0, 32), 4),
        cia301_download(0x1A02, 3, entry(0x6077, 0, 16), 4),
        cia301_download(0x1A02, 0, 3, 1),
    ];
    let writes: Vec<[u8; 8]> = TX
        .writes(mrr_canopen::od::entries::TPDO, 2)
        .map(|(o, v)| sdo_download_request(o.index, o.sub, v, o.data_type.size()).unwrap())
        .collect();
    assert_eq!(writes, expected);
    // A drive's dictionary configured by those requests holds the mapping.
    let mut od = drive_dictionary(1, 810);
    for req in &writes {
        let r = od.serve_sdo(req);
        assert_eq!(r[0], 0x60, "{req:02X?} answered {r:02X?}");
    }
    assert_eq!(PdoMap::from_dictionary(&od, 0x1A02), Ok(TX));
    assert_eq!((TX.count(), TX.len()), (3, 8));
}

#[test]
fn a_named_mapping_decodes_what_the_drive_packs_and_the_drive_unpacks_what_it_encodes() {
    let mut od = drive_dictionary(1, 810);
    for (o, v) in TX.writes(mrr_canopen::od::entries::TPDO, 0) {
        assert!(od.set(o.index, o.sub, v));
    }
    od.set(0x6041, 0, 0x0237);
    od.set(0x6064, 0, (-100_000i32) as u32);
    od.set(0x6077, 0, (-55i16) as u16 as u32);
    let map = PdoMap::from_dictionary(&od, 0x1A00).unwrap();
    let mut frame = [0u8; 8];
    assert_eq!(map.pack(&od, &mut frame), 8);
    let v = TX.decode(0x181, &frame).unwrap();
    assert_eq!(
        (v[0] as u16, v[1] as i32, v[2] as u16 as i16),
        (0x0237, -100_000, -55)
    );
    // And back: what the named mapping encodes, the drive unpacks.
    let mut out = [0u8; 8];
    let n = TX.encode(&[0x0027, 123_456, 7], &mut out);
    map.unpack(0x181, &out[..n], &mut od).unwrap();
    assert_eq!(od.get(0x6064, 0).unwrap().value, 123_456);
    assert_eq!(od.get(0x6041, 0).unwrap().value, 0x0027);
    let e = TX.decode(0x181, &frame[..7]).unwrap_err();
    assert_eq!((e.cob_id, e.byte), (0x181, 7));
}

proptest::proptest! {
    #[test]
    fn encode_then_decode_gives_each_value_cut_to_its_width(
        values in proptest::array::uniform3(proptest::prelude::any::<u32>()),
    ) {
        let mut frame = [0u8; 8];
        let n = TX.encode(&values, &mut frame);
        proptest::prop_assert_eq!(n, 8);
        let back = TX.decode(0x181, &frame[..n]).unwrap();
        proptest::prop_assert_eq!(
            &back[..4],
            &[values[0] & 0xFFFF, values[1], values[2] & 0xFFFF, 0][..]
        );
        // Little endian, in order: independent of the decoder.
        proptest::prop_assert_eq!(&frame[2..6], &values[1].to_le_bytes()[..]);
    }
}
