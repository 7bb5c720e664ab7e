//! Frames against the published bit-time table, stuffing against an
//! independent stuffer, the CAN CRC check value, the CiA 402 transitions,
//! and message decoding that names the frame and byte.

use embedded_can::Frame;
use mrr_canopen::cia402::{Drive, State, controlword as cw};
use mrr_canopen::{
    CanFrame, DecodeError, HeartbeatState, Message, NmtCommand, crc15, extended_id, worst_case_bits,
};
use proptest::prelude::*;

#[test]
fn worst_case_formula_reproduces_the_table() {
    // ../shared/reference/can.md, after Davis, Burns, Bril and Lukkien (2007).
    let worst = [55, 65, 75, 85, 95, 105, 115, 125, 135];
    for (s, w) in worst.iter().enumerate() {
        assert_eq!(worst_case_bits(s as u32, false), *w);
    }
    // One 1 Mbit/s cycle: SYNC + 6 eight-byte PDOs, worst case 865 us.
    assert_eq!(
        worst_case_bits(0, false) + 6 * worst_case_bits(8, false),
        865
    );
}

/// An independent stuffer: insert the complement after five equal bits.
fn stuff(bits: &[bool]) -> Vec<bool> {
    let mut out = Vec::new();
    let mut run = 0;
    for &b in bits {
        if out.last() == Some(&b) {
            run += 1;
        } else {
            run = 1;
        }
        out.push(b);
        if run == 5 {
            out.push(!b);
            run = 1;
        }
    }
    out
}

proptest! {
    #[test]
    fn every_frame_lies_between_the_unstuffed_and_worst_case_lengths(id in 0u16..0x800, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
        let f = CanFrame::standard(id, &data).unwrap();
        let s = data.len() as u32;
        prop_assert!(f.bit_count() >= 47 + 8 * s);
        prop_assert!(f.bit_count() <= worst_case_bits(s, false));
        // The stuffed stream never holds six equal bits and has exactly the counted stuff bits.
        let raw = f.unstuffed_bits();
        let st = stuff(&raw);
        prop_assert_eq!(st.len() - raw.len(), f.stuff_bits() as usize);
        prop_assert!(st.windows(6).all(|w| !w.iter().all(|&b| b == w[0])));
    }

    #[test]
    fn extended_frames_fit_their_bounds_too(id in 0u32..0x2000_0000, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
        let f = CanFrame::new(extended_id(id).unwrap(), &data).unwrap();
        let s = data.len() as u32;
        prop_assert!(f.bit_count() >= 67 + 8 * s && f.bit_count() <= worst_case_bits(s, true));
    }

    #[test]
    fn decoding_arbitrary_frames_never_panics(id in 0u16..0x800, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
        let _ = Message::decode(&CanFrame::standard(id, &data).unwrap());
    }
}

#[test]
fn crc15_has_the_catalogued_check_value() {
    // CRC-15/CAN of the ASCII bytes "123456789": 0x059E.
    let bits: Vec<bool> = b"123456789"
        .iter()
        .flat_map(|byte| (0..8).rev().map(move |i| byte >> i & 1 == 1))
        .collect();
    assert_eq!(crc15(&bits), 0x059E);
}

#[test]
fn a_zero_frame_needs_the_most_stuffing() {
    let zeros = CanFrame::standard(0x000, &[0; 8]).unwrap();
    let mixed = CanFrame::standard(0x555, &[0x55; 8]).unwrap();
    assert!(zeros.stuff_bits() > mixed.stuff_bits());
    assert!((zeros.duration(1e6) - f64::from(zeros.bit_count()) * 1e-6).abs() < 1e-15);
}

#[test]
fn cia402_enable_sequence_and_fault_reset_on_the_rising_edge() {
    let mut d = Drive::new();
    assert_eq!(d.state(), State::SwitchOnDisabled);
    assert_eq!(
        d.apply(cw::ENABLE_OPERATION),
        State::SwitchOnDisabled,
        "no shortcut from disabled"
    );
    assert_eq!(d.apply(cw::SHUTDOWN), State::ReadyToSwitchOn);
    assert_eq!(d.apply(cw::SWITCH_ON), State::SwitchedOn);
    assert_eq!(d.apply(cw::ENABLE_OPERATION), State::OperationEnabled);
    assert!(d.torque_enabled());
    assert_eq!(d.apply(cw::QUICK_STOP), State::QuickStopActive);
    assert!(!d.torque_enabled());
    d.quick_stop_done();
    assert_eq!(d.state(), State::SwitchOnDisabled);
    for c in [cw::SHUTDOWN, cw::SWITCH_ON, cw::ENABLE_OPERATION] {
        d.apply(c);
    }
    d.fault();
    assert_eq!(d.state(), State::FaultReactionActive);
    d.fault_reaction_done();
    assert_eq!(
        d.apply(cw::ENABLE_OPERATION),
        State::Fault,
        "a fault ignores commands"
    );
    assert_eq!(
        d.apply(cw::FAULT_RESET),
        State::SwitchOnDisabled,
        "rising edge of bit 7 resets"
    );
    d.fault();
    d.fault_reaction_done();
    assert_eq!(
        d.apply(cw::FAULT_RESET),
        State::Fault,
        "bit 7 held high is no new edge"
    );
    d.apply(0);
    assert_eq!(d.apply(cw::FAULT_RESET), State::SwitchOnDisabled);
}

#[test]
fn statusword_patterns_round_trip_and_ignore_other_bits() {
    for s in [
        State::NotReadyToSwitchOn,
        State::SwitchOnDisabled,
        State::ReadyToSwitchOn,
        State::SwitchedOn,
        State::OperationEnabled,
        State::QuickStopActive,
        State::FaultReactionActive,
        State::Fault,
    ] {
        assert_eq!(State::from_statusword(s.statusword()), Some(s));
        // Bits outside the mask (voltage enabled, remote, target reached...) do not matter.
        assert_eq!(State::from_statusword(s.statusword() | 0x0610), Some(s));
    }
    assert_eq!(
        State::from_statusword(0x0237),
        Some(State::OperationEnabled)
    );
}

#[test]
fn messages_round_trip_and_bad_frames_name_their_byte() {
    for m in [
        Message::Nmt {
            command: NmtCommand::Start,
            node: 0,
        },
        Message::Nmt {
            command: NmtCommand::ResetCommunication,
            node: 3,
        },
        Message::Sync,
        Message::Heartbeat {
            node: 2,
            state: HeartbeatState::Operational,
        },
        Message::Emcy {
            node: 5,
            code: 0x2310,
            register: 0x02,
        },
    ] {
        assert_eq!(Message::decode(&m.encode()), Ok(Some(m)));
    }
    let bad = |id: u16, d: &[u8]| Message::decode(&CanFrame::standard(id, d).unwrap()).unwrap_err();
    let e: DecodeError = bad(0x000, &[0x03, 1]);
    assert_eq!((e.cob_id, e.byte), (0x000, 0));
    assert!(e.to_string().starts_with("frame 0x000, byte 0:"), "{e}");
    assert_eq!(bad(0x000, &[0x01, 200]).byte, 1);
    assert_eq!(bad(0x702, &[0x05, 0]).byte, 2, "a heartbeat is one byte");
    assert_eq!(bad(0x702, &[0x06]).byte, 0);
    assert_eq!(bad(0x085, &[0; 4]).byte, 4, "an EMCY is eight bytes");
    assert_eq!(
        Message::decode(&CanFrame::standard(0x181, &[1, 2]).unwrap()),
        Ok(None),
        "PDOs are not ours to decode"
    );
}
