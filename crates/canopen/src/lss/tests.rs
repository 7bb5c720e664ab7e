//! LSS slaves on a simulated bus against the master's requests and
//! fastscan.

use super::*;

fn addr(serial: u32) -> Address {
    Address {
        vendor: 0x4D,
        product: 0x2A,
        revision: 1,
        serial,
    }
}

/// A bus of slaves on which identical answers sent together merge
/// into one frame, as they do on CAN: whether any slave answered.
fn exchange(slaves: &mut [LssSlave], request: &[u8; 8]) -> (bool, Vec<u8>) {
    let mut answered = false;
    let mut activated = Vec::new();
    for s in slaves.iter_mut() {
        let o = s.receive(request);
        answered |= o.reply.is_some();
        activated.extend(o.activate);
    }
    (answered, activated)
}

fn scan(slaves: &mut [LssSlave]) -> Step {
    let mut f = FastScan::new();
    loop {
        let (answered, _) = exchange(slaves, &f.request());
        match f.answer(answered) {
            Step::Continue => assert!(f.steps() < 140, "a scan takes at most 133 steps"),
            done => return done,
        }
    }
}

#[test]
fn fastscan_finds_every_slave_lowest_address_first_and_numbers_them() {
    let mut addresses = [
        addr((1 << 31) | 1),
        addr(7),
        Address {
            vendor: 0x4C,
            ..addr(u32::MAX)
        },
        addr(6),
    ];
    let mut slaves: Vec<LssSlave> = addresses.iter().map(|a| LssSlave::new(*a, None)).collect();
    addresses.sort();
    for (k, expected) in addresses.iter().enumerate() {
        assert_eq!(scan(&mut slaves), Step::Found(*expected));
        let id = k as u8 + 1;
        // Only the found slave is in configuration state.
        let chosen: Vec<_> = slaves.iter().filter(|s| s.in_configuration()).collect();
        assert_eq!(chosen.len(), 1);
        assert_eq!(chosen[0].address(), *expected);
        let mut answers = Vec::new();
        for s in &mut slaves {
            answers.extend(s.receive(&Request::ConfigureNodeId(id).encode()).reply);
        }
        assert_eq!(answers, [frame(cs::CONFIGURE_NODE_ID, &[error::OK])]);
        let (_, activated) = exchange(&mut slaves, &Request::SwitchGlobal(false).encode());
        assert_eq!(activated, [id]);
    }
    assert_eq!(scan(&mut slaves), Step::NoneLeft);
    for s in &slaves {
        let rank = addresses.iter().position(|a| *a == s.address()).unwrap();
        assert_eq!(s.node_id(), Some(rank as u8 + 1));
    }
}

/// Every slave found, each once, and the scans' unanswered requests
/// (each a timeout on a real bus), with `hints`.
fn scan_all(slaves: &mut [LssSlave], hints: &[Vec<u32>; 4]) -> (Vec<Address>, u32) {
    let (mut found, mut silent) = (Vec::new(), 0);
    loop {
        let mut f = FastScan::with_hints(hints.clone());
        let step = loop {
            let (answered, _) = exchange(slaves, &f.request());
            silent += u32::from(!answered);
            match f.answer(answered) {
                Step::Continue => assert!(f.steps() < 160),
                done => break done,
            }
        };
        match step {
            Step::Found(a) => {
                let id = found.len() as u8 + 1;
                for s in slaves.iter_mut() {
                    s.receive(&Request::ConfigureNodeId(id).encode());
                }
                exchange(slaves, &Request::SwitchGlobal(false).encode());
                found.push(a);
            }
            Step::NoneLeft => return (found, silent),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn hints_find_every_slave_with_fewer_timeouts_and_miss_none_they_do_not_name() {
    // Product codes with many 1 bits, as hashes have; small serials.
    let drive = |product: u32, serial: u32| Address {
        product,
        ..addr(serial)
    };
    let mut addresses = vec![
        drive(3_405_705_229, 3),
        drive(2_343_432_205, 1),
        drive(3_405_705_229, 2),
        // A foreign drive: a vendor id and product no hint names.
        Address {
            vendor: 0x4C,
            product: 0x99,
            ..addr(5)
        },
    ];
    let slaves =
        |a: &[Address]| -> Vec<LssSlave> { a.iter().map(|a| LssSlave::new(*a, None)).collect() };
    let hints = [
        vec![0x4D],
        vec![3_405_705_229, 2_343_432_205],
        vec![1],
        Vec::new(),
    ];
    let (mut plain, plain_silent) = scan_all(&mut slaves(&addresses), &Default::default());
    let (mut hinted, hinted_silent) = scan_all(&mut slaves(&addresses), &hints);
    // Without hints, lowest first; with them, the hinted ones first.
    let mut sorted = addresses.clone();
    sorted.sort();
    assert_eq!(plain, sorted);
    assert_eq!(hinted.last(), Some(&addresses[3]));
    plain.sort();
    hinted.sort();
    addresses.sort();
    assert_eq!((&plain, &hinted), (&addresses, &addresses));
    assert!(
        hinted_silent * 2 < plain_silent,
        "{hinted_silent} timeouts with hints, {plain_silent} without"
    );
}

#[test]
fn configured_slaves_take_no_part_in_fastscan() {
    let mut slaves = [LssSlave::new(addr(1), Some(5))];
    assert_eq!(scan(&mut slaves), Step::NoneLeft);
}

#[test]
fn a_slave_that_leaves_mid_scan_is_reported_lost_at_its_sub() {
    let mut slaves = vec![LssSlave::new(addr(3), None)];
    let mut f = FastScan::new();
    let mut step = Step::Continue;
    while step == Step::Continue {
        if f.position() == (1, 31) {
            slaves.clear();
        }
        let (answered, _) = exchange(&mut slaves, &f.request());
        step = f.answer(answered);
    }
    assert_eq!(step, Step::Lost { sub: 1 });
}

#[test]
fn requests_encode_as_python_canopen_packs_them() {
    // struct.pack('<BIBBB', 0x51, id, bit, sub, next)
    let f = Request::FastScan {
        id: 0x0102_0304,
        bit: 5,
        sub: 2,
        next: 3,
    };
    assert_eq!(f.encode(), [0x51, 4, 3, 2, 1, 5, 2, 3]);
    assert_eq!(
        Request::SwitchGlobal(true).encode(),
        [4, 1, 0, 0, 0, 0, 0, 0]
    );
    assert_eq!(
        Request::SwitchSelective(3, 9).encode(),
        [0x43, 9, 0, 0, 0, 0, 0, 0]
    );
    assert_eq!(Request::Inquire(1).encode()[0], 0x5B);
}

#[test]
fn switch_state_selective_needs_all_four_parts_in_order() {
    let a = addr(77);
    let mut s = LssSlave::new(a, None);
    let send =
        |s: &mut LssSlave, k: u8, v: u32| s.receive(&Request::SwitchSelective(k, v).encode());
    // Wrong serial: no answer, still waiting.
    for (k, v) in a.parts().into_iter().enumerate().take(3) {
        assert_eq!(send(&mut s, k as u8, v).reply, None);
    }
    assert_eq!(send(&mut s, 3, 78).reply, None);
    assert_eq!(s.state(), State::Waiting);
    // Out of order: vendor, then serial.
    send(&mut s, 0, a.vendor);
    assert_eq!(send(&mut s, 3, a.serial).reply, None);
    // All four.
    for (k, v) in a.parts().into_iter().enumerate() {
        let o = send(&mut s, k as u8, v);
        assert_eq!(o.reply.is_some(), k == 3);
    }
    assert!(s.in_configuration());
    assert_eq!(
        Response::decode(&frame(cs::SWITCH_SELECTIVE_RESPONSE, &[])),
        Ok(Response::Selected)
    );
}

#[test]
fn configuration_services_and_their_error_replies() {
    let a = addr(3_735_928_559);
    let mut s = LssSlave::new(a, None);
    let ask = |s: &mut LssSlave, r: Request| {
        s.receive(&r.encode())
            .reply
            .map(|b| Response::decode(&b).unwrap())
    };
    // In waiting, configuration services are not served.
    assert_eq!(ask(&mut s, Request::InquireNodeId), None);
    assert_eq!(ask(&mut s, Request::ConfigureNodeId(3)), None);
    s.receive(&Request::SwitchGlobal(true).encode());
    for k in 0..4 {
        assert_eq!(
            ask(&mut s, Request::Inquire(k)),
            Some(Response::Identity(k, a.parts()[usize::from(k)]))
        );
    }
    assert_eq!(
        ask(&mut s, Request::InquireNodeId),
        Some(Response::NodeId(UNCONFIGURED))
    );
    for bad in [0u8, 128, 200, 0xFE] {
        assert_eq!(
            ask(&mut s, Request::ConfigureNodeId(bad)),
            Some(Response::Configured(error::OUT_OF_RANGE))
        );
    }
    assert_eq!(
        ask(&mut s, Request::ConfigureNodeId(9)),
        Some(Response::Configured(0))
    );
    // Pending, not active, until back to waiting.
    assert_eq!(
        ask(&mut s, Request::InquireNodeId),
        Some(Response::NodeId(UNCONFIGURED))
    );
    assert_eq!(
        ask(&mut s, Request::StoreConfiguration),
        Some(Response::Stored(0))
    );
    assert_eq!(s.stored_node_id(), Some(9));
    let o = s.receive(&Request::SwitchGlobal(false).encode());
    assert_eq!((o.reply, o.activate), (None, Some(9)));
    assert_eq!(s.node_id(), Some(9));
    // A configured node given a new id keeps its own until reset
    // communication.
    s.receive(&Request::SwitchGlobal(true).encode());
    assert_eq!(
        ask(&mut s, Request::ConfigureNodeId(12)),
        Some(Response::Configured(0))
    );
    assert_eq!(
        s.receive(&Request::SwitchGlobal(false).encode()).activate,
        None
    );
    assert_eq!(s.node_id(), Some(9));
    assert_eq!(s.reset_communication(), Some(12));
    // Short frames and unknown commands are ignored.
    assert_eq!(s.receive(&[cs::INQUIRE_NODE_ID]), Outcome::default());
    assert!(Response::decode(&[0x4F, 0, 0]).is_err());
    assert!(Response::decode(&[0x99, 0, 0, 0, 0, 0, 0, 0]).is_err());
}

#[test]
fn fastscan_requests_out_of_range_are_ignored() {
    let mut s = LssSlave::new(addr(1), None);
    s.receive(
        &Request::FastScan {
            id: 0,
            bit: FASTSCAN_RESET,
            sub: 0,
            next: 0,
        }
        .encode(),
    );
    for (bit, sub, next) in [(32, 0, 0), (5, 4, 0), (5, 0, 4)] {
        let r = Request::FastScan {
            id: 0,
            bit,
            sub,
            next,
        }
        .encode();
        assert_eq!(s.receive(&r).reply, None, "{bit} {sub} {next}");
    }
}
