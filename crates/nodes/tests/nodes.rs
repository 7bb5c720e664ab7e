//! The closed loop over CAN: nominal operation, and the watchdog's reaction
//! to each injected fault.

use mrr_canopen::bus::Fault;
use mrr_nodes::{DemoConfig, DemoFault, ReactionKind, demo};

fn cat() -> mrr_catalog::Catalog {
    mrr_catalog::embedded().unwrap()
}

#[test]
fn nominal_operation_boots_tracks_and_stays_within_limits() {
    let r = demo(
        &cat(),
        &DemoConfig {
            duration: 1.0,
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    assert!(r.reaction.is_none(), "{:?}", r.reaction);
    assert!(r.boot_s > 0.0 && r.boot_s < 0.05, "boot {}", r.boot_s);
    let expected = ((1.0 - r.boot_s) * 1000.0) as u64;
    assert!(
        r.cycles + 2 >= expected && r.cycles <= expected + 2,
        "{} cycles",
        r.cycles
    );
    assert_eq!(r.deadline_misses, 0);
    assert!(r.bus_load > 0.3 && r.bus_load < 1.0);
    assert_eq!(r.frames.1 + r.frames.2, 0);
    for j in &r.joints {
        assert!(
            j.peak_torque_ratio <= 1.0 && j.mse_deg2.unwrap() < 10.0,
            "{j:?}"
        );
    }
    assert!(r.final_states.iter().all(|s| s == "OperationEnabled"));
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let cfg = DemoConfig {
        duration: 0.4,
        faults: vec![DemoFault::Bus(Fault::Drop {
            cob_id: Some(0x182),
            p: 0.2,
        })],
        seed: 5,
        ..DemoConfig::new("puma")
    };
    let a = serde_json::to_string(&demo(&cat(), &cfg).unwrap()).unwrap();
    let b = serde_json::to_string(&demo(&cat(), &cfg).unwrap()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn lost_feedback_frames_cost_deadlines_and_three_in_a_row_stop_the_robot() {
    let cfg = DemoConfig {
        duration: 1.5,
        faults: vec![DemoFault::Bus(Fault::Drop {
            cob_id: Some(0x182),
            p: 0.3,
        })],
        seed: 2,
        ..DemoConfig::new("puma")
    };
    let r = demo(&cat(), &cfg).unwrap();
    assert!(r.deadline_misses > 0 && r.frames.1 > 0);
    // 0.3^3 per cycle: within 1.5 s three losses in a row are all but certain.
    let reaction = r.reaction.expect("the watchdog acts");
    assert_eq!(
        (reaction.kind, reaction.node),
        (ReactionKind::MissingFeedback, 2)
    );
}

#[test]
fn a_lost_node_a_drive_fault_and_a_flaky_bus_each_get_their_reaction() {
    let lost = demo(
        &cat(),
        &DemoConfig {
            duration: 1.0,
            faults: vec![DemoFault::NodeLost { node: 3, at: 0.5 }],
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    let r = lost.reaction.unwrap();
    assert_eq!((r.kind, r.node), (ReactionKind::MissingFeedback, 3));
    assert!(r.at > 0.5 && r.at < 0.505, "three 1 ms cycles: {}", r.at);
    // The drives still on the bus were quick-stopped; none applies torque.
    assert!(
        lost.final_states[..2]
            .iter()
            .all(|s| s == "SwitchOnDisabled" || s == "QuickStopActive"),
        "{:?}",
        lost.final_states
    );
    let fault = demo(
        &cat(),
        &DemoConfig {
            duration: 1.0,
            faults: vec![DemoFault::DriveFault { node: 1, at: 0.5 }],
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    let r = fault.reaction.unwrap();
    assert_eq!((r.kind, r.node), (ReactionKind::Emergency, 1));
    assert!(r.at >= 0.5 && r.at < 0.502);
    assert_eq!(fault.final_states[0], "Fault");
    assert!(
        fault.final_states[1..]
            .iter()
            .all(|s| s != "OperationEnabled"),
        "{:?}",
        fault.final_states
    );
    // Corrupted frames are retransmitted: deadlines may slip, nothing is lost.
    let flaky = demo(
        &cat(),
        &DemoConfig {
            duration: 0.5,
            faults: vec![DemoFault::Bus(Fault::Corrupt {
                cob_id: None,
                p: 0.02,
            })],
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    assert!(flaky.frames.2 > 0 && flaky.frames.1 == 0);
}

#[test]
fn a_silent_node_from_the_start_fails_the_boot() {
    let r = demo(
        &cat(),
        &DemoConfig {
            duration: 0.2,
            faults: vec![DemoFault::NodeLost { node: 2, at: 0.0 }],
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    assert_eq!(
        r.reaction.map(|x| (x.kind, x.node)),
        Some((ReactionKind::BootFailed, 2))
    );
    assert_eq!(r.cycles, 0);
}

#[test]
fn five_percent_frame_loss_keeps_tracking_within_bound() {
    // Every frame on the bus (SYNC, PDOs, SDOs, NMT, heartbeats) is lost with
    // probability 0.05. A cycle misses a joint's feedback if its SYNC or its
    // TPDO is lost (p ~ 0.0975); ten in a row (p ~ 1e-10) trip the watchdog.
    // The boot repeats unanswered SDOs and the NMT start, so it gets through.
    let nominal = demo(
        &cat(),
        &DemoConfig {
            duration: 2.0,
            watchdog_cycles: 10,
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    for seed in 1..=3 {
        let r = demo(
            &cat(),
            &DemoConfig {
                duration: 2.0,
                watchdog_cycles: 10,
                seed,
                faults: vec![DemoFault::Bus(Fault::Drop {
                    cob_id: None,
                    p: 0.05,
                })],
                ..DemoConfig::new("puma")
            },
        )
        .unwrap();
        assert!(r.reaction.is_none(), "seed {seed}: {:?}", r.reaction);
        assert!(r.boot_s < 0.1, "seed {seed}: boot {}", r.boot_s);
        // A cycle is complete when its SYNC and all three TPDOs arrive:
        // 1 - 0.95^4 ~ 0.185 of the cycles miss some feedback.
        let miss = r.deadline_misses as f64 / r.cycles as f64;
        assert!(miss > 0.14 && miss < 0.23, "seed {seed}: {miss}");
        for (j, n) in r.joints.iter().zip(&nominal.joints) {
            eprintln!(
                "seed {seed} {} {} vs {}",
                j.joint,
                j.mse_deg2.unwrap(),
                n.mse_deg2.unwrap()
            );
            assert!(j.peak_torque_ratio <= 1.0, "{j:?}");
            // The stated bound: a missed cycle applies no torque, so the
            // error grows, but stays within 4x nominal plus 0.5 deg^2.
            assert!(
                j.mse_deg2.unwrap() < 4.0 * n.mse_deg2.unwrap() + 0.5,
                "seed {seed}: {} vs nominal {}",
                j.mse_deg2.unwrap(),
                n.mse_deg2.unwrap()
            );
        }
        assert!(r.final_states.iter().all(|s| s == "OperationEnabled"));
    }
}

#[test]
fn bus_off_quick_stops_and_a_fault_reset_recovers() {
    let cfg = DemoConfig {
        duration: 2.0,
        faults: vec![DemoFault::Bus(Fault::BusOff {
            node: 2,
            at: 0.5,
            until: 0.6,
        })],
        fault_reset: Some(0.2),
        ..DemoConfig::new("puma")
    };
    let r = demo(&cat(), &cfg).unwrap();
    // Node 2's feedback stops: three missed cycles, then quick stop.
    assert_eq!(r.reactions.len(), 1, "{:?}", r.reactions);
    let stop = r.reactions[0];
    assert_eq!((stop.kind, stop.node), (ReactionKind::MissingFeedback, 2));
    assert!(stop.at > 0.5 && stop.at < 0.505, "{}", stop.at);
    // The node is back at 0.6; the reset waits the configured 0.2 s after
    // the stop, then the enable sequence runs again and the loop tracks.
    assert_eq!(r.recovered_at.len(), 1);
    let back = r.recovered_at[0];
    assert!(back >= stop.at + 0.2 && back < stop.at + 0.21, "{back}");
    assert!(r.final_states.iter().all(|s| s == "OperationEnabled"));
    for j in &r.joints {
        assert!(
            j.peak_torque_ratio <= 1.0 && j.mse_deg2.unwrap() < 20.0,
            "{j:?}"
        );
    }
    // Control cycles stop between the stop and the reset (~0.2 s of 2 s).
    let expected = ((2.0 - r.boot_s - (back - stop.at)) * 1000.0) as u64;
    assert!(
        r.cycles.abs_diff(expected) < 10,
        "{} vs {expected}",
        r.cycles
    );

    // A node that stays off the bus is never reset: the drives stay stopped.
    let never = demo(
        &cat(),
        &DemoConfig {
            faults: vec![DemoFault::Bus(Fault::BusOff {
                node: 2,
                at: 0.5,
                until: f64::INFINITY,
            })],
            ..cfg.clone()
        },
    )
    .unwrap();
    assert!(never.recovered_at.is_empty());
    assert!(
        never.final_states.iter().all(|s| s != "OperationEnabled"),
        "{:?}",
        never.final_states
    );
    // Without a configured reset the stop is final, even after the node is back.
    let no_reset = demo(
        &cat(),
        &DemoConfig {
            fault_reset: None,
            ..cfg
        },
    )
    .unwrap();
    assert!(no_reset.recovered_at.is_empty());
    assert!(
        no_reset
            .final_states
            .iter()
            .all(|s| s != "OperationEnabled")
    );
}

#[test]
fn a_drive_fault_is_cleared_by_the_fault_reset() {
    let r = demo(
        &cat(),
        &DemoConfig {
            duration: 1.5,
            faults: vec![DemoFault::DriveFault { node: 1, at: 0.5 }],
            fault_reset: Some(0.1),
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    assert_eq!(r.reactions[0].kind, ReactionKind::Emergency);
    assert_eq!(r.recovered_at.len(), 1);
    assert!(
        r.final_states.iter().all(|s| s == "OperationEnabled"),
        "{:?}",
        r.final_states
    );
}

#[test]
fn bad_frames_are_counted_and_ignored() {
    let frame = |id: u16, data: &[u8]| mrr_canopen::CanFrame::standard(id, data).unwrap();
    let inject = [
        // During the boot: a malformed SDO answer (3 bytes) to node 1's request.
        (frame(0x581, &[0x60, 0x60, 0x60]), 0.002),
        // Running: a TPDO of the wrong length, an unknown node's heartbeat,
        // a 2-byte RPDO from another master (the drive counts it too), an
        // SDO answer nobody asked for, an undecodable EMCY, TPDO2.
        (frame(0x182, &[1, 2]), 0.3),
        (frame(0x77F, &[5]), 0.31),
        (frame(0x201, &[0x0F, 0x00]), 0.32),
        (frame(0x583, &[0x43, 0, 0, 0, 0, 0, 0, 0]), 0.33),
        (frame(0x081, &[1]), 0.34),
        (frame(0x281, &[0; 8]), 0.35),
    ];
    let cfg = DemoConfig {
        duration: 0.6,
        faults: inject
            .iter()
            .map(|&(frame, at)| DemoFault::Inject { frame, at })
            .collect(),
        ..DemoConfig::new("puma")
    };
    let r = demo(&cat(), &cfg).unwrap();
    assert_eq!(r.bad_frames, 8, "7 frames, the RPDO counted twice");
    assert!(r.reaction.is_none(), "{:?}", r.reaction);
    assert!(r.final_states.iter().all(|s| s == "OperationEnabled"));
    let clean = demo(
        &cat(),
        &DemoConfig {
            faults: Vec::new(),
            ..cfg
        },
    )
    .unwrap();
    assert_eq!(clean.bad_frames, 0);
    for (j, c) in r.joints.iter().zip(&clean.joints) {
        assert!(
            (j.mse_deg2.unwrap() - c.mse_deg2.unwrap()).abs() < 0.1 * c.mse_deg2.unwrap() + 0.01,
            "{j:?} vs {c:?}"
        );
    }
}

/// A drive in operation enabled, RPDO1 = controlword + target torque, with
/// `period_us` in 0x1006.
fn enabled_drive(period_us: u32) -> (mrr_nodes::DriveNode, f64) {
    use mrr_canopen::cia402::controlword as cw;
    let mut d = mrr_nodes::DriveNode::new(1, 2.0, 1 << 16);
    for (i, s, v) in [
        (0x1600, 0, 0),
        (0x1600, 1, 0x6040_0010),
        (0x1600, 2, 0x6071_0010),
        (0x1600, 0, 2),
        (0x6060, 0, 10),
        (0x1006, 0, period_us),
    ] {
        assert!(d.od.set(i, s, v), "{i:04X}:{s}");
    }
    d.nmt = mrr_nodes::Nmt::Operational;
    let mut t = 0.0;
    let mut out = Vec::new();
    for word in [cw::SHUTDOWN, cw::SWITCH_ON, cw::ENABLE_OPERATION] {
        command(&mut d, t + 0.0005, word, 0);
        sync(&mut d, t + 0.001, &mut out);
        t += 0.001;
    }
    assert_eq!(
        d.cia402.state(),
        mrr_canopen::cia402::State::OperationEnabled
    );
    (d, t)
}

fn command(d: &mut mrr_nodes::DriveNode, t: f64, word: u16, per_mille: i16) {
    let (c, q) = (word.to_le_bytes(), per_mille.to_le_bytes());
    let f = mrr_canopen::CanFrame::standard(0x201, &[c[0], c[1], q[0], q[1]]).unwrap();
    d.receive(&f, t, (0.0, 0.0), &mut Vec::new());
}

fn sync(d: &mut mrr_nodes::DriveNode, t: f64, out: &mut Vec<mrr_canopen::CanFrame>) {
    let f = mrr_canopen::CanFrame::standard(0x080, &[]).unwrap();
    d.tick(t, out);
    d.receive(&f, t, (0.0, 0.0), out);
}

#[test]
fn a_drive_refuses_a_command_that_missed_its_sync() {
    use mrr_canopen::cia402::controlword as cw;
    let mut out = Vec::new();
    let (mut d, t) = enabled_drive(1000);
    // Command at t + 0.7 ms, its SYNC at t + 1 ms: applied, 50 % of 2 N m.
    command(&mut d, t + 0.0007, cw::ENABLE_OPERATION, 500);
    sync(&mut d, t + 0.001, &mut out);
    assert!((d.applied_torque() - 1.0).abs() < 1e-12);
    // The next command arrives, its SYNC (t + 2 ms) is lost. 1.5 periods
    // after the last SYNC the held torque is dropped...
    command(&mut d, t + 0.0017, cw::ENABLE_OPERATION, 800);
    d.tick(t + 0.0024, &mut out);
    assert!(
        (d.applied_torque() - 1.0).abs() < 1e-12,
        "held within 1.5 T"
    );
    d.tick(t + 0.0026, &mut out);
    assert_eq!(d.applied_torque(), 0.0, "SYNC lost: torque off");
    // ... and at the SYNC after (t + 3 ms) the 1.3 ms old command is refused.
    sync(&mut d, t + 0.003, &mut out);
    assert_eq!(d.applied_torque(), 0.0);
    assert_eq!(d.stale_commands(), 1);

    // Without a cycle period the drive cannot tell: it applies the old one.
    let (mut d, t) = enabled_drive(0);
    command(&mut d, t + 0.0017, cw::ENABLE_OPERATION, 800);
    d.tick(t + 0.0026, &mut out);
    sync(&mut d, t + 0.003, &mut out);
    assert!((d.applied_torque() - 1.6).abs() < 1e-12);
    assert_eq!(d.stale_commands(), 0);
}

#[test]
fn no_fault_makes_a_drive_apply_a_stale_torque() {
    for (fault, watchdog, reset) in [
        (
            DemoFault::Bus(Fault::Drop {
                cob_id: Some(0x080),
                p: 0.2,
            }),
            10,
            None,
        ),
        (
            DemoFault::Bus(Fault::Drop {
                cob_id: None,
                p: 0.05,
            }),
            10,
            None,
        ),
        (
            DemoFault::Bus(Fault::Drop {
                cob_id: Some(0x202),
                p: 0.3,
            }),
            10,
            None,
        ),
        (
            DemoFault::Bus(Fault::Delay {
                cob_id: Some(0x201),
                by: 0.0006,
            }),
            3,
            None,
        ),
        (
            DemoFault::Bus(Fault::Corrupt {
                cob_id: None,
                p: 0.02,
            }),
            3,
            None,
        ),
        (
            DemoFault::Bus(Fault::BusOff {
                node: 2,
                at: 0.5,
                until: 0.6,
            }),
            3,
            Some(0.1),
        ),
        (DemoFault::NodeLost { node: 1, at: 0.5 }, 3, None),
        (DemoFault::DriveFault { node: 3, at: 0.5 }, 3, Some(0.1)),
    ] {
        let r = demo(
            &cat(),
            &DemoConfig {
                duration: 1.5,
                faults: vec![fault],
                watchdog_cycles: watchdog,
                fault_reset: reset,
                seed: 4,
                ..DemoConfig::new("puma")
            },
        )
        .unwrap();
        assert_eq!(r.stale_applied, 0, "{fault:?}");
        for j in &r.joints {
            assert!(j.peak_torque_ratio <= 1.0, "{fault:?}: {j:?}");
        }
        if matches!(
            fault,
            DemoFault::Bus(Fault::Drop {
                cob_id: Some(0x080),
                ..
            })
        ) {
            assert!(r.stale_refused > 100, "lost SYNCs leave commands to refuse");
        }
    }
}

/// The gains `mrr control run` derives from a bounds file hold puma at
/// 500 Hz for 20 s, and track better than a tenth of the motion.
#[test]
fn gains_from_a_bounds_file_hold_the_arm_at_500_hz_for_20_s() {
    let cat = cat();
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let b = mrr_control::joint_bounds(
        &model,
        &cat,
        &mrr_control::Config::for_sinusoid(3, 0.2, 2.0),
    )
    .unwrap();
    let ctl = mrr_nodes::ControllerConfig::from_bounds(&b, 500.0);
    let r = demo(
        &cat,
        &DemoConfig {
            rate_hz: 500.0,
            duration: 20.0,
            pid_per_joint: Some(ctl.joints.iter().map(|j| j.pid).collect()),
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    assert!(r.reaction.is_none(), "{:?}", r.reaction);
    for j in &r.joints {
        // 0.2 rad is 11.5 deg: a tenth of it squared is 1.3 deg^2.
        assert!(
            j.peak_torque_ratio <= 1.0 && j.mse_deg2.unwrap() < 1.3,
            "{j:?}"
        );
    }
}

/// can.md's timing table: a 1 kHz cycle of SYNC (0 bytes), three 4-byte
/// commands and three 8-byte feedback PDOs takes 47 + 3 x 79 + 3 x 111 =
/// 617 bits without stuffing and 55 + 3 x 95 + 3 x 135 = 745 bits at worst:
/// 61.7 % to 74.5 % of 1 Mbit/s, plus heartbeats (three nodes at 10 Hz,
/// under 0.2 %). The simulated bus, timing each frame by its real stuffed
/// length, must land between; and tracking at 1 kHz beats 50 Hz, the rate
/// the thesis's protocol allowed, on every joint.
#[test]
fn bus_load_lies_within_the_timing_table_and_1_khz_tracks_better_than_50_hz() {
    let run = |rate_hz| {
        demo(
            &cat(),
            &DemoConfig {
                rate_hz,
                duration: 4.0,
                ..DemoConfig::new("puma")
            },
        )
        .unwrap()
    };
    let (fast, slow) = (run(1000.0), run(50.0));
    assert!(fast.reaction.is_none() && slow.reaction.is_none());
    assert_eq!(fast.deadline_misses, 0);
    // The boot's SDOs (15 ms of 4 s) load the bus less than the cycle does.
    let running = (4.0 - fast.boot_s) / 4.0;
    assert!(
        fast.bus_load > 0.617 * running && fast.bus_load < 0.745 + 0.002,
        "bus load {}",
        fast.bus_load
    );
    for (f, s) in fast.joints.iter().zip(&slow.joints) {
        assert!(
            f.mse_deg2.unwrap() < s.mse_deg2.unwrap(),
            "{} at 1 kHz, {} at 50 Hz",
            f.mse_deg2.unwrap(),
            s.mse_deg2.unwrap()
        );
    }
}

/// The robust law in the CAN loop: the boot maps each drive's link encoder
/// into TPDO2 (without it every cycle would miss feedback and the watchdog
/// would stop the run), and at 1 kHz the law holds puma within its torque
/// limits with no stale torque, in both readings of eq. 4.21. The
/// saturation-type reading tracks joints 2 and 3 far better than the
/// printed one, whose fixed-sign K10 biases the elbow by about 2 deg.
#[test]
fn the_robust_law_runs_over_can_with_the_link_encoder() {
    use mrr_control::DeltaF;
    let cat = cat();
    let run = |delta_f| {
        let cfg = DemoConfig {
            duration: 3.0,
            delta_f,
            ..DemoConfig::new("puma")
        };
        let robust = Some(mrr_nodes::robust_for(&cat, &cfg).unwrap());
        demo(&cat, &DemoConfig { robust, ..cfg }).unwrap()
    };
    let (printed, sat) = (run(DeltaF::AsPrinted), run(DeltaF::Saturated { eps: 0.05 }));
    for r in [&printed, &sat] {
        assert!(r.reaction.is_none(), "{:?}", r.reaction);
        assert_eq!(r.stale_applied, 0);
        assert!(
            r.deadline_misses < r.cycles / 20,
            "{} misses",
            r.deadline_misses
        );
        for j in &r.joints {
            assert!(
                j.peak_torque_ratio <= 1.0 && j.mse_deg2.unwrap() < 10.0,
                "{j:?}"
            );
        }
    }
    for i in 1..3 {
        assert!(
            sat.joints[i].mse_deg2.unwrap() < 0.5 * printed.joints[i].mse_deg2.unwrap(),
            "joint {}: {} saturated, {} printed",
            i + 1,
            sat.joints[i].mse_deg2.unwrap(),
            printed.joints[i].mse_deg2.unwrap()
        );
    }
}

/// The drive as a CiA 402 slave seen through SDO alone: a controlword
/// written by SDO takes effect at once and 0x6041 reads the new state; a
/// fault puts its code in 0x603F and sends it in an EMCY; the fault-reset
/// edge clears it.
#[test]
fn the_drive_obeys_sdo_controlwords_and_reports_faults_in_0x603f() {
    use mrr_canopen::od::{
        SdoResponse, sdo_decode_response, sdo_download_request, sdo_upload_request,
    };
    use mrr_canopen::{CanFrame, Message};
    let mut d = mrr_nodes::DriveNode::new(1, 0.81, 1 << 20);
    let mut out = Vec::new();
    let mut sdo = |d: &mut mrr_nodes::DriveNode, req: [u8; 8]| -> SdoResponse {
        out.clear();
        d.receive(
            &CanFrame::standard(0x601, &req).unwrap(),
            0.0,
            (0.0, 0.0),
            &mut out,
        );
        let r = out.last().expect("an SDO answer");
        sdo_decode_response(
            r.raw_id(),
            embedded_can::Frame::data(r),
            u16::from_le_bytes([req[1], req[2]]),
            req[3],
        )
        .unwrap()
    };
    let read = |d: &mut mrr_nodes::DriveNode,
                sdo: &mut dyn FnMut(&mut mrr_nodes::DriveNode, [u8; 8]) -> SdoResponse,
                i: u16| match sdo(d, sdo_upload_request(i, 0)) {
        SdoResponse::Uploaded(v, _) => v,
        other => panic!("{other:?}"),
    };
    let write_cw = |d: &mut mrr_nodes::DriveNode,
                    sdo: &mut dyn FnMut(&mut mrr_nodes::DriveNode, [u8; 8]) -> SdoResponse,
                    cw: u32| {
        assert_eq!(
            sdo(d, sdo_download_request(0x6040, 0, cw, 2).unwrap()),
            SdoResponse::Downloaded
        );
    };
    assert_eq!(
        read(&mut d, &mut sdo, 0x6041) & 0x4F,
        0x40,
        "switch on disabled"
    );
    for (cw, mask, want) in [(0x06, 0x6F, 0x21), (0x07, 0x6F, 0x23), (0x0F, 0x6F, 0x27)] {
        write_cw(&mut d, &mut sdo, cw);
        assert_eq!(
            read(&mut d, &mut sdo, 0x6041) & mask,
            want,
            "after controlword 0x{cw:02X}"
        );
    }
    assert!(d.cia402.torque_enabled());
    let mut emcy = Vec::new();
    d.fail(&mut emcy);
    match Message::decode(&emcy[0]) {
        Ok(Some(Message::Emcy { node, code, .. })) => assert_eq!((node, code), (1, 0x2310)),
        other => panic!("{other:?}"),
    }
    assert_eq!(read(&mut d, &mut sdo, 0x603F), 0x2310);
    assert_eq!(read(&mut d, &mut sdo, 0x6041) & 0x4F, 0x08, "fault");
    write_cw(&mut d, &mut sdo, 0x80);
    assert_eq!(
        read(&mut d, &mut sdo, 0x6041) & 0x4F,
        0x40,
        "reset to switch on disabled"
    );
    assert_eq!(
        read(&mut d, &mut sdo, 0x603F),
        0,
        "the error code is cleared"
    );
}

/// Software position limits (0x607D): a drive whose position at a SYNC is
/// outside them quick-stops, applies no torque from that SYNC on, and
/// sends EMCY 0x8612 (reference limit); inside them it runs on.
#[test]
fn a_drive_past_its_software_position_limits_quick_stops_and_says_why() {
    use mrr_canopen::cia402::{State, controlword as cw};
    let (mut d, t) = enabled_drive(1000);
    assert!(d.od.set(0x607D, 1, (-1000i32) as u32));
    assert!(d.od.set(0x607D, 2, 1000));
    let per_count = std::f64::consts::TAU / f64::from(1u32 << 16);
    let sync_at = |d: &mut mrr_nodes::DriveNode, t: f64, counts: f64| {
        let mut out = Vec::new();
        let f = mrr_canopen::CanFrame::standard(0x080, &[]).unwrap();
        d.tick(t, &mut out);
        d.receive(&f, t, (counts * per_count, 0.0), &mut out);
        out
    };
    command(&mut d, t + 0.0005, cw::ENABLE_OPERATION, 500);
    let out = sync_at(&mut d, t + 0.001, 999.0);
    assert_eq!(d.cia402.state(), State::OperationEnabled);
    assert!((d.applied_torque() - 1.0).abs() < 1e-12);
    assert!(out.iter().all(|f| f.raw_id() != 0x081), "no EMCY inside");
    command(&mut d, t + 0.0015, cw::ENABLE_OPERATION, 500);
    let out = sync_at(&mut d, t + 0.002, -1001.0);
    assert_ne!(d.cia402.state(), State::OperationEnabled);
    assert_eq!(d.applied_torque(), 0.0);
    let emcy: Vec<_> = out
        .iter()
        .filter_map(|f| match mrr_canopen::Message::decode(f) {
            Ok(Some(mrr_canopen::Message::Emcy { code, .. })) => Some(code),
            _ => None,
        })
        .collect();
    assert_eq!(emcy, [mrr_nodes::EMCY_POSITION_LIMIT]);
}

/// The controller sets each drive's software limits 2 deg inside its
/// joint's range at boot: a trajectory that runs past joint 3's 65 deg
/// stops the loop there (reaction `position_limit`), before the end stop.
#[test]
fn a_trajectory_past_a_joint_range_stops_at_the_software_limit() {
    let r = demo(
        &cat(),
        &DemoConfig {
            duration: 5.0,
            trajectory: (70f64.to_radians(), 20.0),
            ..DemoConfig::new("puma")
        },
    )
    .unwrap();
    let reaction = r.reaction.expect("a reaction");
    assert_eq!(reaction.kind, ReactionKind::PositionLimit, "{reaction:?}");
    // The drive limits its motor encoder, N (q + delta): the flexspline's
    // deflection under load moves the trip by a degree or so, so the
    // desired angle when it trips is near 63 deg (65 less the margin).
    assert!([2, 3].contains(&reaction.node), "{reaction:?}");
    let desired = 70.0 * (std::f64::consts::TAU * (reaction.at - r.boot_s) / 20.0).sin();
    assert!((60.0..65.0).contains(&desired), "tripped at {desired} deg");
}

#[test]
fn the_drive_reports_its_velocity_as_the_encoder_differenced_between_syncs() {
    // 0x606C in counts/s: a motor turning at 3 rad/s, sampled at SYNCs 2 ms
    // apart by a 2^16-count encoder, reads 3 * 2^16 / 2 pi counts/s (to the
    // one-count quantisation over 2 ms, 500 counts/s).
    let mut d = mrr_nodes::DriveNode::new(1, 2.0, 1 << 16);
    d.nmt = mrr_nodes::Nmt::Operational;
    let f = mrr_canopen::CanFrame::standard(0x080, &[]).unwrap();
    let mut out = Vec::new();
    let read = |d: &mrr_nodes::DriveNode| d.od.get(0x606C, 0).unwrap().value as i32;
    d.receive(&f, 0.010, (0.2, 0.0), &mut out);
    assert_eq!(read(&d), 0, "no velocity before a second sample");
    for k in 1..5 {
        let t = 0.010 + 0.002 * f64::from(k);
        d.receive(&f, t, (0.2 + 3.0 * (t - 0.010), 0.0), &mut out);
        let want = 3.0 * 65536.0 / std::f64::consts::TAU;
        assert!(
            (f64::from(read(&d)) - want).abs() <= 500.0,
            "{} vs {want}",
            read(&d)
        );
    }
    // Standing still reads zero.
    d.receive(&f, 0.030, (0.2 + 3.0 * 0.008, 0.0), &mut out);
    d.receive(&f, 0.032, (0.2 + 3.0 * 0.008, 0.0), &mut out);
    assert_eq!(read(&d), 0);
}

/// A bounds file proven over an error tube (`mrr bounds --tube default
/// --friction-spread 0.1`) for `law` on puma, its motion `sine:20,4`, and
/// the demo it configures (3 s).
fn tube_demo(law: mrr_control::LawKind) -> (DemoConfig, mrr_control::Tube) {
    let cat = cat();
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let request = mrr_nodes::BoundsRequest {
        law,
        rate_hz: 1000.0,
        trajectory: "sine:20,4".parse().unwrap(),
        friction_spread: mrr_nodes::FRICTION_SPREAD,
        delta_f: mrr_control::DeltaF::Saturated { eps: 0.05 },
        ..mrr_nodes::BoundsRequest::default()
    };
    let request = mrr_nodes::BoundsRequest {
        tube: Some(request.default_tube()),
        ..request
    };
    let file = mrr_nodes::bounds_file("puma", &model, &cat, &request).unwrap();
    let cfg = DemoConfig {
        duration: 3.0,
        ..DemoConfig::from_file(&file).unwrap()
    };
    assert!(cfg.tube.is_some());
    (cfg, file.joints[1].tube)
}

/// Tube supervision over CAN: the controller a bounds file configures
/// watches the error tube the bounds were proven over, on what it
/// measures. Undisturbed, the PID stays in it on every joint (tube ratio
/// at most 1: the bounds held for the run). A push on joint 2's link
/// (1000 N m from 1 s) drives it out, and the reaction is the quick stop
/// of every drive, blamed on node 2, while the push lasts, from the tube
/// (10 deg of position) before the following-error window (15 deg) could
/// act; no stale torque, no torque past a limit.
#[test]
fn a_push_out_of_the_tube_stops_the_loop_over_can() {
    let (cfg, tube) = tube_demo(mrr_control::LawKind::Pid);
    let calm = demo(&cat(), &cfg).unwrap();
    assert!(calm.reaction.is_none(), "{:?}", calm.reaction);
    for j in &calm.joints {
        let ratio = j.tube_ratio.expect("a tube ratio");
        assert!(ratio > 0.0 && ratio <= 1.0, "{j:?}");
    }
    assert!(tube.position < 15f64.to_radians());

    let pushed = demo(
        &cat(),
        &DemoConfig {
            faults: vec!["push:2@1..1.5:-1000".parse().unwrap()],
            ..cfg
        },
    )
    .unwrap();
    let r = pushed.reaction.expect("a reaction");
    assert_eq!((r.kind, r.node), (ReactionKind::TubeLeft, 2), "{r:?}");
    assert!(r.at >= 1.0 && r.at < 1.5, "{r:?}");
    assert_eq!(pushed.reactions.len(), 1, "{:?}", pushed.reactions);
    assert!(pushed.joints[1].tube_ratio.unwrap() > 1.0);
    assert_eq!(pushed.stale_applied, 0);
    for j in &pushed.joints {
        assert!(j.peak_torque_ratio <= 1.0, "{j:?}");
    }
    assert!(
        pushed.final_states.iter().all(|s| s != "OperationEnabled"),
        "{:?}",
        pushed.final_states
    );
}

/// The tube is never left silently: under either law, pushed or not, a
/// supervised run either ends with every joint inside its tube or in the
/// tube's reaction, at the node whose measured excursion passed it, before
/// any other limit acted. (The robust law on bounds over the tube is the
/// second kind today: its K10, the bound over the tube, saturates the
/// drives at the start, and its own transient leaves the tube within
/// 0.2 s; docs/results.md, "Tube supervision over CAN".)
#[test]
fn a_supervised_run_ends_in_its_tube_or_in_the_tubes_reaction() {
    for law in [mrr_control::LawKind::Pid, mrr_control::LawKind::Robust] {
        let (cfg, _) = tube_demo(law);
        for faults in [vec![], vec!["push:3@0.5..1:150".parse().unwrap()]] {
            let r = demo(
                &cat(),
                &DemoConfig {
                    faults: faults.clone(),
                    ..cfg.clone()
                },
            )
            .unwrap();
            let worst = (r.joints.iter())
                .map(|j| j.tube_ratio.unwrap())
                .fold(0.0, f64::max);
            match r.reaction {
                None => assert!(worst <= 1.0, "{law:?} {faults:?}: {worst}"),
                Some(x) => {
                    assert_eq!(x.kind, ReactionKind::TubeLeft, "{law:?} {faults:?}: {x:?}");
                    let j = &r.joints[usize::from(x.node) - 1];
                    assert!(j.tube_ratio.unwrap() > 1.0, "{law:?}: {j:?}");
                    assert_eq!(r.reactions.len(), 1);
                }
            }
            assert_eq!(r.stale_applied, 0);
            assert!(r.joints.iter().all(|j| j.peak_torque_ratio <= 1.0));
        }
    }
}
