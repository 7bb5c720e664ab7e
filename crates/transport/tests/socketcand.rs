//! socketcand: the messages, and the virtual bus server with real clients on loopback.

use embedded_can::Frame;
use mrr_canopen::CanFrame;
use mrr_transport::socketcand::{Client, Error, Msg, ServeConfig, bind, serve};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

#[test]
fn messages_round_trip() {
    let f = CanFrame::standard(0x181, &[0x0A, 0xFF]).unwrap();
    assert_eq!(Msg::Send(f).render(), "< send 181 2 0A FF >");
    assert_eq!(Msg::parse("< send 181 2 0A FF >").unwrap(), Msg::Send(f));
    assert_eq!(
        Msg::parse("< frame 181 1.000123 0AFF >").unwrap(),
        Msg::Frame(f, 1.000123)
    );
    assert_eq!(
        Msg::parse(&Msg::Frame(f, 2.5).render()).unwrap(),
        Msg::Frame(f, 2.5)
    );
    let e = CanFrame::new(mrr_canopen::extended_id(0x1234_5678).unwrap(), &[1]).unwrap();
    assert_eq!(Msg::parse(&Msg::Send(e).render()).unwrap(), Msg::Send(e));
    assert_eq!(
        Msg::parse("< frame 080 0.5 >").unwrap(),
        Msg::Frame(CanFrame::standard(0x080, &[]).unwrap(), 0.5)
    );
    for m in [Msg::Hi, Msg::Ok, Msg::RawMode, Msg::Open("vcan0".into())] {
        assert_eq!(Msg::parse(&m.render()).unwrap(), m);
    }
}

#[test]
fn malformed_messages_name_their_byte() {
    let byte = |m: &str| match Msg::parse(m) {
        Err(Error::Parse { byte, .. }) => byte,
        other => panic!("{m}: {other:?}"),
    };
    assert_eq!(byte("send 181 0 >"), 0);
    assert_eq!(byte("< send 1X1 0 >"), 7);
    assert_eq!(byte("< send 181 3 01 02 >"), 11);
    assert_eq!(byte("< send 181 2 01 GG >"), 16);
    assert_eq!(byte("< send 800 0 >"), 7, "11-bit ids stop at 0x7FF");
    assert_eq!(byte("< send 181 9 >"), 11);
    assert_eq!(byte("< warp 9 >"), 1);
    // Found by the property tests below: a multi-byte character inside the
    // data, a signed identifier, a timestamp that is not a time.
    assert_eq!(byte("< frame 181 1.0 0A\u{FFFD}B >"), 18);
    assert_eq!(byte("< send +81 0 >"), 7);
    assert_eq!(byte("< frame 181 NaN 0A >"), 12);
}

#[test]
fn listening_off_loopback_is_refused_without_permission() {
    let any: SocketAddr = "0.0.0.0:0".parse().unwrap();
    assert!(matches!(bind(any, false), Err(Error::NotLoopback { .. })));
}

#[test]
fn the_server_relays_between_clients_with_bit_time() {
    let listener = bind("127.0.0.1:0".parse().unwrap(), false).unwrap();
    let addr = listener.local_addr().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = Arc::clone(&stop);
    let server = std::thread::spawn(move || {
        serve(
            listener,
            ServeConfig {
                bitrate: 1e6,
                allow_remote: false,
            },
            s2,
        )
    });
    let mut a = Client::connect(addr, "vcan0").unwrap();
    let mut b = Client::connect(addr, "vcan0").unwrap();
    let f = CanFrame::standard(0x181, &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap();
    a.send(&f).unwrap();
    let (got, ts) = b
        .recv(Duration::from_secs(2))
        .unwrap()
        .expect("b receives a's frame");
    assert_eq!(got, f);
    assert!(
        ts >= f64::from(f.bit_count()) * 1e-6,
        "timestamp {ts} after the frame's bit time"
    );
    assert_eq!(
        a.recv(Duration::from_millis(200)).unwrap(),
        None,
        "no echo to the sender"
    );
    // Back-to-back frames are serialised on the bus.
    b.send(&f).unwrap();
    b.send(&f).unwrap();
    let (_, t1) = a.recv(Duration::from_secs(2)).unwrap().unwrap();
    let (_, t2) = a.recv(Duration::from_secs(2)).unwrap().unwrap();
    assert!(
        t2 - t1 >= f64::from(f.bit_count()) * 1e-6 - 1e-9,
        "{t1} {t2}"
    );
    // A raw client sending garbage gets an error naming the byte.
    let mut raw = TcpStream::connect(addr).unwrap();
    raw.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    raw.write_all(b"< open vcan0 >< rawmode >< send 1X1 0 >")
        .unwrap();
    let mut text = String::new();
    let mut buf = [0u8; 256];
    while !text.contains("< error") {
        let n = raw.read(&mut buf).unwrap();
        assert!(n > 0);
        text.push_str(&String::from_utf8_lossy(&buf[..n]));
    }
    assert!(text.contains("byte 7"), "{text}");
    stop.store(true, Ordering::Relaxed);
    server.join().unwrap().unwrap();
}

mod garbage {
    use super::*;
    use proptest::prelude::*;

    fn frame() -> impl Strategy<Value = CanFrame> {
        (
            any::<bool>(),
            0u32..0x2000_0000,
            proptest::collection::vec(any::<u8>(), 0..=8),
        )
            .prop_map(|(ext, id, data)| {
                if ext {
                    CanFrame::new(mrr_canopen::extended_id(id).unwrap(), &data).unwrap()
                } else {
                    CanFrame::standard((id & 0x7FF) as u16, &data).unwrap()
                }
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// Arbitrary bytes never panic the parser; an error names a byte
        /// inside the message (or just past its end).
        #[test]
        fn arbitrary_bytes_are_parsed_or_refused(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
            let text = String::from_utf8_lossy(&bytes);
            if let Err(Error::Parse { byte, .. }) = Msg::parse(&text) {
                prop_assert!(byte <= text.len());
            }
        }

        /// Near-misses of real messages: a valid message with one byte
        /// changed, dropped or doubled.
        #[test]
        fn mutated_messages_are_parsed_or_refused(f in frame(), ts in 0.0f64..1e6, at in 0usize..64, b in any::<u8>(), op in 0u8..3) {
            for m in [Msg::Send(f).render(), Msg::Frame(f, ts).render()] {
                let mut bytes = m.into_bytes();
                let at = at % bytes.len();
                match op {
                    0 => bytes[at] = b,
                    1 => { bytes.remove(at); }
                    _ => bytes.insert(at, bytes[at]),
                }
                let text = String::from_utf8_lossy(&bytes);
                if let Err(Error::Parse { byte, .. }) = Msg::parse(&text) {
                    prop_assert!(byte <= text.len());
                }
            }
        }

        /// Every frame survives render and parse.
        #[test]
        fn every_frame_round_trips(f in frame(), ts in 0.0f64..1e6) {
            prop_assert_eq!(Msg::parse(&Msg::Send(f).render()).unwrap(), Msg::Send(f));
            match Msg::parse(&Msg::Frame(f, ts).render()).unwrap() {
                Msg::Frame(g, t) => {
                    prop_assert_eq!(g, f);
                    prop_assert!((t - ts).abs() < 1e-6);
                }
                other => prop_assert!(false, "{:?}", other),
            }
        }
    }
}

/// A message cut in two by the network, its halves further apart than the
/// client's read timeout, still arrives whole: the client keeps the bytes
/// of a partial message across timeouts. (It once dropped them, and lost
/// most feedback frames at sub-millisecond timeouts.)
#[test]
fn a_message_split_across_reads_and_timeouts_arrives_whole() {
    use std::io::{BufRead, BufReader, Write};
    use std::time::Duration;
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let server = std::thread::spawn(move || {
        let (s, _) = listener.accept().unwrap();
        let mut w = s.try_clone().unwrap();
        let mut r = BufReader::new(s);
        w.write_all(b"< hi >").unwrap();
        let mut line = Vec::new();
        for _ in 0..2 {
            line.clear();
            r.read_until(b'>', &mut line).unwrap();
            w.write_all(b"< ok >").unwrap();
        }
        w.write_all(b"< frame 181 0.000100 01").unwrap();
        w.flush().unwrap();
        std::thread::sleep(Duration::from_millis(40));
        w.write_all(b"0203 >< frame 080 0.000200  >").unwrap();
        std::thread::sleep(Duration::from_millis(200));
    });
    let mut c = Client::connect(addr, "can0").unwrap();
    let mut got = Vec::new();
    let start = std::time::Instant::now();
    while got.len() < 2 && start.elapsed() < Duration::from_secs(2) {
        if let Some((f, ts)) = c.recv(Duration::from_millis(5)).unwrap() {
            got.push((f.raw_id(), f.data().to_vec(), ts));
        }
    }
    server.join().unwrap();
    assert_eq!(
        got,
        vec![(0x181, vec![1, 2, 3], 0.0001), (0x080, vec![], 0.0002)]
    );
}
