//! The expedited SDO protocol on the drive's object dictionary, and its EDS.

use mrr_canopen::od::{
    SdoResponse, abort, drive_dictionary, sdo_decode_response, sdo_download_request,
    sdo_upload_request,
};
use proptest::prelude::*;

#[test]
fn device_type_says_cia_402_and_writes_follow_the_access_rights() {
    let mut od = drive_dictionary(3, 810);
    let r = od.serve_sdo(&sdo_upload_request(0x1000, 0));
    assert_eq!(r[0], 0x43, "expedited upload of 4 bytes");
    assert_eq!(
        sdo_decode_response(0x583, &r, 0x1000, 0),
        Ok(SdoResponse::Uploaded(0x0002_0192, 4))
    );
    // Write the controlword (UNSIGNED16, rw).
    let w = od.serve_sdo(&sdo_download_request(0x6040, 0, 0x0F, 2).unwrap());
    assert_eq!(
        sdo_decode_response(0x583, &w, 0x6040, 0),
        Ok(SdoResponse::Downloaded)
    );
    assert_eq!(od.get(0x6040, 0).unwrap().value, 0x0F);
    // Modes of operation: 10, cyclic synchronous torque.
    od.serve_sdo(&sdo_download_request(0x6060, 0, 10, 1).unwrap());
    assert_eq!(
        sdo_decode_response(
            0x583,
            &od.serve_sdo(&sdo_upload_request(0x6060, 0)),
            0x6060,
            0
        ),
        Ok(SdoResponse::Uploaded(10, 1))
    );
    let aborted = |r: [u8; 8], i, s| sdo_decode_response(0x583, &r, i, s).unwrap();
    assert_eq!(
        aborted(
            od.serve_sdo(&sdo_download_request(0x6041, 0, 1, 2).unwrap()),
            0x6041,
            0
        ),
        SdoResponse::Aborted(abort::READ_ONLY)
    );
    assert_eq!(
        aborted(
            od.serve_sdo(&sdo_download_request(0x6040, 0, 1, 4).unwrap()),
            0x6040,
            0
        ),
        SdoResponse::Aborted(abort::LENGTH_MISMATCH)
    );
    assert_eq!(
        aborted(od.serve_sdo(&sdo_upload_request(0x5000, 0)), 0x5000, 0),
        SdoResponse::Aborted(abort::NO_OBJECT)
    );
    assert_eq!(
        aborted(od.serve_sdo(&sdo_upload_request(0x1018, 9)), 0x1018, 9),
        SdoResponse::Aborted(abort::NO_SUBINDEX)
    );
    assert_eq!(
        aborted(od.serve_sdo(&[0xE0, 0x40, 0x60, 0, 0, 0, 0, 0]), 0x6040, 0),
        SdoResponse::Aborted(abort::BAD_COMMAND)
    );
    assert!(sdo_download_request(0x6040, 0, 1, 3).is_none());
    // A mode the drive does not have (1, profile position) is refused and
    // not stored: the drive stays in mode 10.
    assert_eq!(
        aborted(
            od.serve_sdo(&sdo_download_request(0x6060, 0, 1, 1).unwrap()),
            0x6060,
            0
        ),
        SdoResponse::Aborted(abort::VALUE_RANGE)
    );
    assert_eq!(od.get(0x6060, 0).unwrap().value, 10);
}

#[test]
fn bad_responses_name_their_byte() {
    let e = sdo_decode_response(0x583, &[0x60, 0x41, 0x60, 0, 0, 0, 0, 0], 0x6040, 0).unwrap_err();
    assert_eq!((e.cob_id, e.byte), (0x583, 1));
    let e = sdo_decode_response(0x583, &[0x33, 0x40, 0x60, 0, 0, 0, 0, 0], 0x6040, 0).unwrap_err();
    assert_eq!(e.byte, 0);
    assert!(e.to_string().starts_with("frame 0x583, byte 0:"));
    assert_eq!(
        sdo_decode_response(0x583, &[0x60, 0x40], 0x6040, 0)
            .unwrap_err()
            .byte,
        2
    );
}

#[test]
fn the_eds_lists_every_object_once_with_its_type_and_access() {
    let od = drive_dictionary(1, 810);
    let eds = od.eds("mrr emulated drive", "mrr");
    for section in [
        "[FileInfo]",
        "[DeviceInfo]",
        "[MandatoryObjects]",
        "[OptionalObjects]",
        "[DeviceProfileObjects]",
        "[1000]",
        "[6071]",
        "[1018sub4]",
    ] {
        assert!(eds.contains(section), "{section}");
    }
    let dev = eds.split("[1000]").nth(1).unwrap();
    assert!(
        dev.contains("DataType=0x0007")
            && dev.contains("AccessType=const")
            && dev.contains("DefaultValue=0x20192")
    );
    let torque = eds.split("[6071]").nth(1).unwrap();
    assert!(
        torque.contains("DataType=0x0003")
            && torque.contains("AccessType=rw")
            && torque.contains("PDOMapping=1")
    );
    // Every listed object has its own section.
    for line in eds
        .lines()
        .filter(|l| l.contains("=0x") && l.chars().next().is_some_and(|c| c.is_ascii_digit()))
    {
        let idx = &line[line.find("0x").unwrap() + 2..];
        assert!(
            eds.contains(&format!("[{idx}]")),
            "object {idx} listed without a section"
        );
    }
}

proptest! {
    #[test]
    fn the_server_answers_any_request_without_panicking(req in proptest::collection::vec(any::<u8>(), 0..10)) {
        let mut od = drive_dictionary(1, 810);
        let r = od.serve_sdo(&req);
        prop_assert!(matches!(r[0], 0x60 | 0x80) || r[0] & 0xE3 == 0x43);
    }
}
