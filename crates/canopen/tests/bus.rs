//! The simulated bus: arbitration, exact timing, load, and injected faults.

use embedded_can::Frame;
use mrr_canopen::CanFrame;
use mrr_canopen::bus::{Delivery, ERROR_FRAME_BITS, Fault, SimBus};

fn f(id: u16, len: usize) -> CanFrame {
    CanFrame::standard(id, &vec![0xA5; len]).unwrap()
}

fn collect(bus: &mut SimBus, until: f64) -> Vec<Delivery> {
    let mut out = Vec::new();
    bus.run_until(until, |d| out.push(*d));
    out
}

#[test]
fn the_lowest_identifier_wins_and_frames_take_their_exact_time() {
    let mut bus = SimBus::new(1e6, 0);
    let (a, b, c) = (f(0x300, 8), f(0x080, 0), f(0x181, 8));
    bus.send(1, a);
    bus.send(2, b);
    bus.send(3, c);
    let d = collect(&mut bus, 1.0);
    let ids: Vec<u32> = d.iter().map(|x| x.frame.raw_id()).collect();
    assert_eq!(ids, [0x080, 0x181, 0x300]);
    let t1 = f64::from(b.bit_count()) / 1e6;
    let t2 = t1 + f64::from(c.bit_count()) / 1e6;
    let t3 = t2 + f64::from(a.bit_count()) / 1e6;
    for (x, t) in d.iter().zip([t1, t2, t3]) {
        assert!((x.delivered - t).abs() < 1e-12);
    }
    assert!((bus.stats().max_latency - t3).abs() < 1e-12);
}

#[test]
fn a_control_cycle_fits_the_worst_case_budget_and_loads_the_bus_as_computed() {
    let mut bus = SimBus::new(1e6, 0);
    let mut frames = vec![f(0x080, 0)];
    for node in 1..=3u16 {
        frames.push(f(0x200 + node, 8));
        frames.push(f(0x180 + node, 8));
    }
    let bits: u32 = frames.iter().map(CanFrame::bit_count).sum();
    for fr in &frames {
        bus.send(0, *fr);
    }
    let d = collect(&mut bus, 1e-3);
    assert_eq!(d.len(), 7);
    assert!(
        f64::from(bits) * 1e-6 <= 865e-6,
        "within the 865 us worst case of can.md"
    );
    assert!((d[6].delivered - f64::from(bits) * 1e-6).abs() < 1e-12);
    assert!((bus.load() - f64::from(bits) * 1e-6 / 1e-3).abs() < 1e-9);
}

#[test]
fn delays_drops_corruption_and_silent_nodes_act_as_injected() {
    // Delay.
    let mut bus = SimBus::new(1e6, 0);
    bus.inject(Fault::Delay {
        cob_id: Some(0x181),
        by: 200e-6,
    });
    bus.send(1, f(0x181, 8));
    let d = collect(&mut bus, 1e-3);
    assert!((d[0].delivered - (200e-6 + f64::from(f(0x181, 8).bit_count()) * 1e-6)).abs() < 1e-12);
    // Drop every 0x181; 0x182 passes.
    let mut bus = SimBus::new(1e6, 0);
    bus.inject(Fault::Drop {
        cob_id: Some(0x181),
        p: 1.0,
    });
    bus.send(1, f(0x181, 8));
    bus.send(2, f(0x182, 8));
    let d = collect(&mut bus, 1e-3);
    assert_eq!(
        d.iter().map(|x| x.frame.raw_id()).collect::<Vec<_>>(),
        [0x182]
    );
    assert_eq!(bus.stats().lost, 1);
    // Corruption: error frames, then the retransmission gets through; seeded.
    let run = |seed| {
        let mut bus = SimBus::new(1e6, seed);
        bus.inject(Fault::Corrupt {
            cob_id: None,
            p: 0.5,
        });
        for i in 0..20 {
            bus.send(1, f(0x180 + i, 8));
        }
        let d = collect(&mut bus, 0.1);
        (
            d.len(),
            bus.stats().errors,
            d.last().map(|x| x.delivered),
            bus.stats().busy,
        )
    };
    let (n, errors, last, busy) = run(9);
    assert_eq!(n, 20, "every frame is retransmitted until it passes");
    assert!(errors > 0);
    // The bus never idles, so the last delivery is the busy time; each error
    // costs one frame time (of some frame) and an error frame.
    assert!((last.unwrap() - busy).abs() < 1e-12);
    let counts: Vec<u32> = (0..20).map(|i| f(0x180 + i, 8).bit_count()).collect();
    let (lo, hi) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
    let clean: u32 = counts.iter().sum();
    let e = errors as u32;
    assert!(busy >= f64::from(clean + e * (lo + ERROR_FRAME_BITS)) * 1e-6 - 1e-12);
    assert!(busy <= f64::from(clean + e * (hi + ERROR_FRAME_BITS)) * 1e-6 + 1e-12);
    assert_eq!(run(9), (n, errors, last, busy));
    // A node gone silent sends nothing from then on.
    let mut bus = SimBus::new(1e6, 0);
    bus.inject(Fault::Silent {
        node: 2,
        at: 0.5e-3,
    });
    bus.send(2, f(0x182, 8));
    let early = collect(&mut bus, 0.4e-3);
    assert_eq!(early.len(), 1);
    bus.run_until(0.6e-3, |_| {});
    bus.send(2, f(0x182, 8));
    bus.send(3, f(0x183, 8));
    let late = collect(&mut bus, 2e-3);
    assert_eq!(late.iter().map(|x| x.from).collect::<Vec<_>>(), [3]);
}

#[test]
fn a_frame_on_the_bus_at_the_horizon_finishes_later() {
    let mut bus = SimBus::new(1e6, 0);
    bus.send(1, f(0x181, 8));
    assert!(collect(&mut bus, 50e-6).is_empty());
    assert_eq!(bus.queued(), 1);
    let d = collect(&mut bus, 1e-3);
    assert_eq!(d.len(), 1);
    assert!(d[0].frame.is_data_frame());
    // It started at 0 and ran through the horizon: no restart.
    assert!((d[0].delivered - f64::from(f(0x181, 8).bit_count()) * 1e-6).abs() < 1e-12);
    // Slicing time finely changes nothing.
    let mut sliced = SimBus::new(1e6, 0);
    let mut plain = SimBus::new(1e6, 0);
    for b in [&mut sliced, &mut plain] {
        for id in [0x300, 0x080, 0x181] {
            b.send(1, f(id, 8));
        }
    }
    let mut a = Vec::new();
    for k in 1..=100 {
        sliced.run_until(k as f64 * 10e-6, |d| a.push(*d));
    }
    assert_eq!(a, collect(&mut plain, 1e-3));
}

/// Code written against the `CanBus` trait runs on the simulated bus: a
/// generic echo node answers every frame; the answers arrive when the
/// frames' exact bit times say, and a dropped COB-ID never arrives.
#[test]
fn the_simulated_bus_runs_code_written_for_the_transport_trait() {
    use mrr_canopen::transport::sim::SimNetwork;
    use mrr_canopen::transport::{CanBus, Received};
    use std::time::Duration;

    fn echo_once<B: CanBus>(bus: &mut B) -> Result<bool, B::Error> {
        match bus.recv(Duration::from_millis(1))? {
            Received::Frame(f) => {
                let id = f.raw_id() as u16 + 1;
                bus.send(&CanFrame::standard(id, f.data()).unwrap())?;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    let mut bus = mrr_canopen::bus::SimBus::new(1e6, 7);
    bus.inject(mrr_canopen::bus::Fault::Drop {
        cob_id: Some(0x300),
        p: 1.0,
    });
    let net = SimNetwork::new(bus);
    let (mut a, mut b) = (net.port(1), net.port(2));
    let ping = CanFrame::standard(0x200, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap();
    a.send(&ping).unwrap();
    a.send(&CanFrame::standard(0x300, &[9]).unwrap()).unwrap();
    assert!(echo_once(&mut b).unwrap(), "b hears the ping");
    let (pong, at) = a
        .recv_timed(Duration::from_millis(1))
        .expect("a hears the pong");
    assert_eq!(pong.raw_id(), 0x201);
    assert_eq!(pong.data(), ping.data());
    // Ping, the dropped frame (it still takes the bus) and pong, back to back.
    let dropped = CanFrame::standard(0x300, &[9]).unwrap();
    let expected = ping.duration(1e6) + dropped.duration(1e6) + pong.duration(1e6);
    assert!((at - expected).abs() < 1e-12, "{at} vs {expected}");
    assert!(!echo_once(&mut b).unwrap(), "0x300 was dropped");
    assert_eq!(net.bus().stats().lost, 1);
}
