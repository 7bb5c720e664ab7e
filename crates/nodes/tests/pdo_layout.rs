//! The PDO layout of the closed loop is written once (mrr_nodes::pdo): the
//! controller's boot writes it into a drive as CiA 301 mapping entries, and
//! the drive, reading its dictionary back, maps exactly that layout.

use embedded_can::Frame;
use mrr_canopen::pdo::PdoMap;
use mrr_control::Sinusoid;
use mrr_nodes::{Controller, DemoConfig, DriveNode};

/// Boot a controller against three wired drives; every SDO request it sent
/// to node 1, and the drives once running.
fn boot(robust: bool) -> (Vec<[u8; 8]>, Vec<DriveNode>) {
    let cat = mrr_catalog::embedded().unwrap();
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let joints = mrr_dynamics::flex_joints(&model, &cat).unwrap();
    let mut cfg = DemoConfig::new("puma");
    if robust {
        cfg.robust = Some(mrr_nodes::robust_for(&cat, &cfg).unwrap());
    }
    let mut ctl = Controller::new(&cfg.controller(&joints));
    let mut drives: Vec<DriveNode> = (1..=3).map(|n| DriveNode::new(n, 1.0, 1 << 20)).collect();
    let traj = [Sinusoid {
        amplitude: 0.0,
        period: 1.0,
        offset: 0.0,
    }; 3];
    let (mut sent, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new());
    let mut t = 0.0;
    while !ctl.running() && t < 1.0 {
        a.clear();
        ctl.tick(t, &traj, &mut a);
        b.clear();
        for f in &a {
            if f.raw_id() == 0x601 {
                sent.push(<[u8; 8]>::try_from(f.data()).unwrap());
            }
            for d in &mut drives {
                d.receive(f, t, (0.0, 0.0), &mut b);
            }
        }
        for f in &b {
            ctl.receive(f, t);
        }
        t += 1e-4;
    }
    assert!(ctl.running(), "{:?}", ctl.reaction());
    (sent, drives)
}

/// CiA 301's expedited download of a 4-byte mapping entry `index << 16 |
/// sub << 8 | bits` into entry `k` of mapping record `record`.
fn entry_write(record: u16, k: u8, (index, sub, bits): (u32, u32, u32)) -> [u8; 8] {
    let v = ((index << 16) | (sub << 8) | bits).to_le_bytes();
    let r = record.to_le_bytes();
    [0x23, r[0], r[1], k, v[0], v[1], v[2], v[3]]
}

/// The 1-byte write of a mapping record's count.
fn count_write(record: u16, n: u8) -> [u8; 8] {
    let r = record.to_le_bytes();
    [0x2F, r[0], r[1], 0, n, 0, 0, 0]
}

/// The requests among `sent` that write mapping record `record`.
fn writes_to(sent: &[[u8; 8]], record: u16) -> Vec<[u8; 8]> {
    let r = record.to_le_bytes();
    sent.iter()
        .filter(|s| s[0] & 0xE0 == 0x20 && s[1..3] == r)
        .copied()
        .collect()
}

#[test]
fn the_boot_writes_the_layout_as_cia_301_mapping_entries_and_the_drive_maps_it() {
    for robust in [false, true] {
        let (sent, drives) = boot(robust);
        assert_eq!(
            writes_to(&sent, 0x1600),
            [
                count_write(0x1600, 0),
                entry_write(0x1600, 1, (0x6040, 0, 16)),
                entry_write(0x1600, 2, (0x6071, 0, 16)),
                count_write(0x1600, 2),
            ]
        );
        assert_eq!(
            writes_to(&sent, 0x1A00),
            [
                count_write(0x1A00, 0),
                entry_write(0x1A00, 1, (0x6041, 0, 16)),
                entry_write(0x1A00, 2, (0x6064, 0, 32)),
                entry_write(0x1A00, 3, (0x6077, 0, 16)),
                count_write(0x1A00, 3),
            ]
        );
        let link = if robust {
            vec![
                count_write(0x1A01, 0),
                entry_write(0x1A01, 1, (0x60E4, 1, 32)),
                count_write(0x1A01, 1),
            ]
        } else {
            vec![count_write(0x1A01, 0); 3]
        };
        assert_eq!(writes_to(&sent, 0x1A01), link, "robust: {robust}");
        // What the drive decodes by is what the layout says.
        let od = &drives[0].od;
        assert_eq!(
            PdoMap::from_dictionary(od, 0x1600),
            Ok(mrr_nodes::pdo::RPDO1)
        );
        assert_eq!(
            PdoMap::from_dictionary(od, 0x1A00),
            Ok(mrr_nodes::pdo::TPDO1)
        );
        let tpdo2 = PdoMap::from_dictionary(od, 0x1A01).unwrap();
        if robust {
            assert_eq!(tpdo2, mrr_nodes::pdo::TPDO2);
        } else {
            assert!(tpdo2.is_empty());
        }
    }
}

#[test]
fn what_the_controller_encodes_the_drive_unpacks_and_what_the_drive_packs_the_controller_decodes() {
    let (_, mut drives) = boot(true);
    let d = &mut drives[0];
    let mut frame = [0u8; 8];
    let n = mrr_nodes::pdo::RPDO1.encode(&[0x000F, (-321i16) as u16 as u32], &mut frame);
    assert_eq!(&frame[..n], [0x0F, 0x00, 0xBF, 0xFE]);
    let map = PdoMap::from_dictionary(&d.od, 0x1600).unwrap();
    map.unpack(0x201, &frame[..n], &mut d.od).unwrap();
    assert_eq!(d.od.get(0x6071, 0).unwrap().value as u16 as i16, -321);
    // The drive's TPDO2 carries its link encoder; the layout reads it back.
    assert!(d.od.set(0x60E4, 1, (-4242i32) as u32));
    let map = PdoMap::from_dictionary(&d.od, 0x1A01).unwrap();
    let n = map.pack(&d.od, &mut frame);
    let v = mrr_nodes::pdo::TPDO2.decode(0x281, &frame[..n]).unwrap();
    assert_eq!(v[0] as i32, -4242);
}
