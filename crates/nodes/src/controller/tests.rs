//! Unit tests of the controller on its internals.

use super::boot::{SDO_TIMEOUT, SDO_TRIES};
use super::*;
use mrr_canopen::cia402::State;

/// This cycle's TPDO1 of the three drives.
fn set_fresh(c: &mut Controller, fresh: [Option<(u16, i32)>; 3]) {
    for (d, f) in c.drives.iter_mut().zip(fresh) {
        d.fresh = f;
    }
}

const TRAJ: [Sinusoid; 3] = [Sinusoid {
    amplitude: 0.1,
    period: 1.0,
    offset: 0.0,
}; 3];

fn puma_controller() -> Controller {
    let cat = mrr_catalog::embedded().unwrap();
    let model = mrr_kinematics::Model::new(&mrr_assembly::resolve(&cat, "puma").unwrap()).unwrap();
    let joints = mrr_dynamics::flex_joints(&model, &cat).unwrap();
    let mut c = Controller::new(&crate::DemoConfig::new("puma").controller(&joints));
    for (d, rated) in c.drives.iter_mut().zip([0.81, 1.96, 4.08]) {
        d.rated = rated;
        d.counts_per_rad = f64::from(1u32 << 20) / std::f64::consts::TAU;
    }
    c
}

/// The last control word sent to each of the three drives is quick stop.
fn assert_ends_with_quick_stops(out: &[CanFrame]) {
    let words: Vec<u16> = out
        .iter()
        .filter(|f| f.raw_id() >= 0x201)
        .map(|f| u16::from_le_bytes([f.data()[0], f.data()[1]]))
        .collect();
    assert!(words.ends_with(&[cw::QUICK_STOP; 3]), "{words:?}");
}

#[test]
fn a_drive_without_fresh_feedback_gets_no_command_computed_from_old_data() {
    let mut c = puma_controller();
    c.phase = Phase::Running;
    let traj = TRAJ;
    // Feedback from drives 1 and 3 only; drive 2's is stale (last cycle's).
    set_fresh(&mut c, [Some((0x27, 0)), None, Some((0x27, 0))]);
    let mut out = Vec::new();
    let t = c.period;
    c.compute(t, &traj, &mut out);
    let ids: Vec<u32> = out.iter().map(CanFrame::raw_id).collect();
    assert_eq!(ids, [0x201, 0x203], "no RPDO for drive 2");
    assert_eq!(c.deadline_misses, 1);
    let window = c.drives[1].limits.watchdog_s;
    assert_eq!(((window + 1e-6) / c.period).round(), 3.0, "{window}");
    // One more cycle without drive 2 is within the watchdog's three.
    set_fresh(&mut c, [Some((0x27, 0)), None, Some((0x27, 0))]);
    c.compute(2.0 * t, &traj, &mut out);
    assert!(c.reaction.is_none());
    // The third cycle without drive 2: the watchdog quick-stops everyone.
    set_fresh(&mut c, [Some((0x27, 0)), None, Some((0x27, 0))]);
    out.clear();
    c.compute(3.0 * t, &traj, &mut out);
    assert_eq!(
        c.reaction.map(|r| (r.kind, r.node)),
        Some((ReactionKind::MissingFeedback, 2))
    );
    assert_ends_with_quick_stops(&out);
}

#[test]
fn an_overrun_drops_the_cycles_that_passed_instead_of_bursting_syncs() {
    let mut c = puma_controller();
    c.phase = Phase::Running;
    let t = c.period;
    c.next_sync = t;
    let mut out = Vec::new();
    // The process is scheduled again 10.3 periods after its SYNC was due.
    let now = 11.3 * t;
    c.tick(now, &TRAJ, &mut out);
    let syncs = out.iter().filter(|f| f.raw_id() == cob::SYNC).count();
    assert_eq!(syncs, 1);
    assert_eq!(c.skipped_cycles(), 10);
    // The grid starts again now: the next SYNC a period on, and this
    // cycle's compute waits its 0.7 period for the drives' answers.
    assert!((c.next_sync - (now + t)).abs() < 1e-12, "{}", c.next_sync);
    assert_eq!(c.compute_at, Some(now + crate::load::COMPUTE_AT * t));
    out.clear();
    c.tick(now + 0.1 * t, &TRAJ, &mut out);
    assert!(out.is_empty(), "no burst: {out:?}");
    // Half a period late or less keeps the grid.
    let mut c = puma_controller();
    c.phase = Phase::Running;
    c.next_sync = t;
    c.tick(1.4 * t, &TRAJ, &mut out);
    assert_eq!(c.skipped_cycles(), 0);
    assert!((c.next_sync - 2.0 * t).abs() < 1e-12);
    // A stall between a SYNC and its compute, woken 0.2 period past the
    // next SYNC: the uncomputed cycle is dropped, and the grid kept.
    let mut c = puma_controller();
    c.phase = Phase::Running;
    c.next_sync = t;
    c.tick(t, &TRAJ, &mut out);
    assert_eq!(c.compute_at, Some(t + crate::load::COMPUTE_AT * t));
    c.tick(2.2 * t, &TRAJ, &mut out);
    assert_eq!((c.cycles(), c.skipped_cycles()), (0, 1));
    assert!((c.next_sync - 3.0 * t).abs() < 1e-12);
}

/// Feedback putting joint `i` `err` degrees from the desired angle (0
/// at the trajectory's origin), the others on it.
fn off_by(c: &mut Controller, i: usize, err: f64) {
    let on = State::OperationEnabled.statusword();
    c.cycle_start = 0.0;
    for d in &mut c.drives {
        d.theta0 = Some(0.0);
        d.fresh = Some((on, 0));
    }
    let d = &mut c.drives[i];
    let counts = err.to_radians() * d.ratio * d.counts_per_rad;
    d.fresh = Some((on, counts.round() as i32));
}

#[test]
fn a_joint_past_the_error_limit_stops_the_loop_at_once() {
    let mut c = puma_controller();
    c.phase = Phase::Running;
    assert_eq!(c.drives[1].limits.max_error_deg, mrr_control::MAX_ERROR_DEG);
    let mut out = Vec::new();
    // Just inside the limit (and in the window for less than its
    // time-out): the loop goes on.
    let limit = c.drives[1].limits.max_error_deg;
    off_by(&mut c, 1, limit - 0.1);
    c.compute(0.001, &TRAJ, &mut out);
    assert!(c.reaction.is_none(), "{:?}", c.reaction);
    off_by(&mut c, 1, limit + 0.1);
    out.clear();
    c.compute(0.002, &TRAJ, &mut out);
    let r = c.reaction.expect("a reaction");
    assert_eq!((r.kind, r.node), (ReactionKind::TrackingError, 2));
    assert_ends_with_quick_stops(&out);
}

#[test]
fn a_joint_outside_the_following_error_window_for_its_time_out_stops_the_loop() {
    let mut c = puma_controller();
    c.phase = Phase::Running;
    let (window, timeout) = c.drives[0].limits.following_error;
    assert_eq!((window, timeout), mrr_control::FOLLOWING_ERROR);
    let mut out = Vec::new();
    // Outside for most of the time-out, back inside once: the clock
    // starts again.
    let (out_, in_) = (window + 1.0, window - 1.0);
    let step = 0.3 * timeout;
    for (k, err) in [out_, out_, out_, in_, out_, out_].into_iter().enumerate() {
        off_by(&mut c, 0, err);
        c.compute(step * k as f64, &TRAJ, &mut out);
        assert!(c.reaction.is_none(), "cycle {k}: {:?}", c.reaction);
    }
    // Outside again from the fifth sample on: a full time-out later.
    off_by(&mut c, 0, out_);
    out.clear();
    c.compute(4.0 * step + timeout, &TRAJ, &mut out);
    let r = c.reaction.expect("a reaction");
    assert_eq!((r.kind, r.node), (ReactionKind::FollowingError, 1));
    assert_ends_with_quick_stops(&out);
}

#[test]
fn a_drive_that_stops_by_itself_stops_the_others() {
    let mut c = puma_controller();
    c.phase = Phase::Running;
    let traj = TRAJ;
    let on = State::OperationEnabled.statusword();
    let stopped = State::QuickStopActive.statusword();
    set_fresh(&mut c, [Some((on, 0)), Some((on, 0)), Some((stopped, 0))]);
    let mut out = Vec::new();
    c.compute(0.0, &traj, &mut out);
    assert_eq!(
        c.reaction.map(|r| (r.kind, r.node)),
        Some((ReactionKind::DriveStopped, 3))
    );
    assert_ends_with_quick_stops(&out);
}

#[test]
fn the_boot_reads_rated_torque_and_resolution_and_refuses_zero() {
    let mut c = puma_controller();
    c.drives.iter_mut().for_each(|d| d.rated = 0.0);
    let mut out = Vec::new();
    c.tick(0.0, &TRAJ, &mut out);
    // The first request to each drive is the upload of the rated torque.
    assert_eq!(out.len(), 3);
    assert_eq!(out[0].data()[..4], [0x40, 0x76, 0x60, 0]);
    let answer = |v: u32| {
        let b = v.to_le_bytes();
        CanFrame::standard(0x581, &[0x43, 0x76, 0x60, 0, b[0], b[1], b[2], b[3]]).unwrap()
    };
    c.receive(&answer(810), 0.001);
    assert_eq!(c.drives[0].rated, 0.81);
    assert_eq!(c.drives[0].boot.step, 1);
    // Drive 2 says its rated torque is 0: nothing could be scaled by it.
    let zero = CanFrame::standard(0x582, &[0x43, 0x76, 0x60, 0, 0, 0, 0, 0]).unwrap();
    c.receive(&zero, 0.001);
    assert_eq!(
        c.reaction.map(|r| (r.kind, r.node)),
        Some((ReactionKind::BootFailed, 2))
    );
}

#[test]
fn an_unanswered_sdo_is_asked_again_then_the_boot_fails() {
    let mut c = puma_controller();
    let traj = TRAJ;
    let mut out = Vec::new();
    let mut t = 0.0;
    let mut sent_to_1 = 0;
    // Nobody answers: each drive is asked SDO_TRIES times, SDO_TIMEOUT apart.
    while c.reaction.is_none() && t < 1.0 {
        out.clear();
        c.tick(t, &traj, &mut out);
        sent_to_1 += out.iter().filter(|f| f.raw_id() == 0x601).count();
        t += 1e-4;
    }
    assert_eq!(sent_to_1, usize::from(SDO_TRIES));
    let r = c.reaction.unwrap();
    assert_eq!(r.kind, ReactionKind::BootFailed);
    let expected = f64::from(SDO_TRIES) * SDO_TIMEOUT;
    assert!((r.at - expected).abs() < 1e-3, "{} vs {expected}", r.at);
}
