//! socketcand's ASCII protocol over TCP: the parser, a client transport,
//! and a virtual bus server that relays frames between its clients and
//! models their bit time, so several processes (and third-party tools such
//! as python-can's socketcand interface) can share one bus. The server
//! sends no discovery beacons and refuses non-loopback addresses unless
//! told otherwise.

use embedded_can::Frame;
use mrr_canopen::CanFrame;
use mrr_canopen::transport::{CanBus, Received};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A protocol or transport failure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Socket I/O.
    #[error("socketcand I/O")]
    Io(#[from] std::io::Error),
    /// A message that does not parse: the message and the byte offset.
    #[error("socketcand message `{message}`, byte {byte}: {why}")]
    Parse {
        /// The message as received.
        message: String,
        /// Byte offset of the problem.
        byte: usize,
        /// What is wrong.
        why: String,
    },
    /// The peer answered something else than the handshake expects.
    #[error("socketcand handshake: expected `{expected}`, got `{got}`")]
    Handshake {
        /// Expected.
        expected: &'static str,
        /// Received.
        got: String,
    },
    /// A listening address that is not loopback, without permission.
    #[error("refusing to listen on {addr}: not a loopback address (--allow-remote overrides)")]
    NotLoopback {
        /// The address.
        addr: SocketAddr,
    },
}

/// One message of the protocol.
#[derive(Debug, Clone, PartialEq)]
pub enum Msg {
    /// `< hi >`.
    Hi,
    /// `< ok >`.
    Ok,
    /// `< open CHANNEL >`.
    Open(String),
    /// `< rawmode >`.
    RawMode,
    /// `< send ID DLC B0 B1 ... >` (client to server).
    Send(CanFrame),
    /// `< frame ID SECONDS.MICROS DATAHEX >` (server to client).
    Frame(CanFrame, f64),
    /// `< error TEXT >`.
    Error(String),
}

fn parse_err(m: &str, byte: usize, why: impl Into<String>) -> Error {
    Error::Parse {
        message: m.to_owned(),
        byte,
        why: why.into(),
    }
}

/// Strict hex: ASCII hex digits only (`from_str_radix` alone would take a
/// leading `+`).
fn hex_u32(tok: &str) -> Option<u32> {
    if tok.is_empty() || tok.len() > 8 || !tok.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u32::from_str_radix(tok, 16).ok()
}

fn hex_id(m: &str, tok: &str, at: usize) -> Result<embedded_can::Id, Error> {
    let v =
        hex_u32(tok).ok_or_else(|| parse_err(m, at, format!("`{tok}` is not a hex identifier")))?;
    match tok.len() {
        1..=3 => embedded_can::StandardId::new(v as u16)
            .filter(|_| v <= 0x7FF)
            .map(embedded_can::Id::Standard)
            .ok_or_else(|| parse_err(m, at, "11-bit identifier above 0x7FF")),
        8 => embedded_can::ExtendedId::new(v)
            .map(embedded_can::Id::Extended)
            .ok_or_else(|| parse_err(m, at, "29-bit identifier too large")),
        _ => Err(parse_err(
            m,
            at,
            "identifiers have 3 (11-bit) or 8 (29-bit) hex digits",
        )),
    }
}

/// `< send ID DLC B0 B1 ... >`, from its tokens (text, byte offset).
fn parse_send(m: &str, toks: &[(&str, usize)]) -> Result<Msg, Error> {
    let n = toks.len();
    let id = hex_id(m, toks[1].0, toks[1].1)?;
    let dlc = hex_u32(toks[2].0).ok_or_else(|| parse_err(m, toks[2].1, "DLC is not hex"))? as usize;
    if dlc > 8 {
        return Err(parse_err(m, toks[2].1, format!("DLC {dlc} above 8")));
    }
    if n - 3 != dlc {
        return Err(parse_err(
            m,
            toks[2].1,
            format!("DLC {dlc} but {} data bytes", n - 3),
        ));
    }
    let mut data = Vec::with_capacity(dlc);
    for &(b, at) in &toks[3..] {
        data.push(
            hex_u32(b)
                .filter(|_| b.len() <= 2)
                .ok_or_else(|| parse_err(m, at, format!("`{b}` is not a hex byte")))?
                as u8,
        );
    }
    CanFrame::new(id, &data)
        .map(Msg::Send)
        .ok_or_else(|| parse_err(m, toks[2].1, "invalid frame"))
}

/// `< frame ID SECONDS.MICROS DATAHEX >`, from its tokens (text, byte
/// offset).
fn parse_frame(m: &str, toks: &[(&str, usize)]) -> Result<Msg, Error> {
    let id = hex_id(m, toks[1].0, toks[1].1)?;
    let ts: f64 = toks[2]
        .0
        .parse()
        .ok()
        .filter(|t: &f64| t.is_finite() && *t >= 0.0)
        .ok_or_else(|| parse_err(m, toks[2].1, "timestamp is not SECONDS.MICROS"))?;
    let hex = toks.get(3).map_or("", |t| t.0);
    if !hex.len().is_multiple_of(2) || hex.len() > 16 {
        return Err(parse_err(
            m,
            toks.get(3).map_or(0, |t| t.1),
            "data is up to 8 bytes of two hex digits",
        ));
    }
    // By bytes: the text may hold multi-byte characters.
    let mut data = Vec::new();
    for (k, pair) in hex.as_bytes().chunks(2).enumerate() {
        let digit = |b: u8| (b as char).to_digit(16);
        match (digit(pair[0]), digit(pair[1])) {
            (Some(hi), Some(lo)) => data.push((hi * 16 + lo) as u8),
            _ => return Err(parse_err(m, toks[3].1 + 2 * k, "not hex")),
        }
    }
    CanFrame::new(id, &data)
        .map(|f| Msg::Frame(f, ts))
        .ok_or_else(|| parse_err(m, toks[1].1, "invalid frame"))
}

impl Msg {
    /// Parse one `< ... >` message.
    pub fn parse(m: &str) -> Result<Msg, Error> {
        let t = m.trim();
        if !t.starts_with('<') {
            return Err(parse_err(m, 0, "a message starts with `<`"));
        }
        if !t.ends_with('>') {
            return Err(parse_err(m, t.len(), "a message ends with `>`"));
        }
        let inner = &t[1..t.len() - 1];
        // Token positions, for error offsets.
        let mut toks = Vec::new();
        let mut pos = 1;
        for tok in inner.split(' ') {
            if !tok.is_empty() {
                toks.push((tok, pos));
            }
            pos += tok.len() + 1;
        }
        let Some(&(cmd, _)) = toks.first() else {
            return Err(parse_err(m, 1, "empty message"));
        };
        match (cmd, toks.len()) {
            ("hi", 1) => Ok(Msg::Hi),
            ("ok", 1) => Ok(Msg::Ok),
            ("rawmode", 1) => Ok(Msg::RawMode),
            ("open", 2) => Ok(Msg::Open(toks[1].0.to_owned())),
            ("error", _) => Ok(Msg::Error(
                toks[1..].iter().map(|t| t.0).collect::<Vec<_>>().join(" "),
            )),
            ("send", n) if n >= 3 => parse_send(m, &toks),
            ("frame", 3 | 4) => parse_frame(m, &toks),
            _ => Err(parse_err(
                m,
                1,
                format!("unknown command `{cmd}` or wrong argument count"),
            )),
        }
    }

    /// The message's text.
    pub fn render(&self) -> String {
        let mut s = String::with_capacity(64);
        self.render_into(&mut s);
        s
    }

    /// Append the message's text to `out` (no allocation once `out` has
    /// room: the client reuses one buffer for every frame it sends).
    pub fn render_into(&self, out: &mut String) {
        use std::fmt::Write as _;
        let id = |out: &mut String, f: &CanFrame| {
            let _ = if f.is_extended() {
                write!(out, "{:08X}", f.raw_id())
            } else {
                write!(out, "{:03X}", f.raw_id())
            };
        };
        match self {
            Msg::Hi => out.push_str("< hi >"),
            Msg::Ok => out.push_str("< ok >"),
            Msg::RawMode => out.push_str("< rawmode >"),
            Msg::Open(c) => {
                let _ = write!(out, "< open {c} >");
            }
            Msg::Error(e) => {
                let _ = write!(out, "< error {e} >");
            }
            Msg::Send(f) => {
                out.push_str("< send ");
                id(out, f);
                let _ = write!(out, " {:X}", f.data().len());
                for b in f.data() {
                    let _ = write!(out, " {b:02X}");
                }
                out.push_str(" >");
            }
            Msg::Frame(f, ts) => {
                out.push_str("< frame ");
                id(out, f);
                let _ = write!(out, " {ts:.6} ");
                for b in f.data() {
                    let _ = write!(out, "{b:02X}");
                }
                out.push_str(" >");
            }
        }
    }
}

/// What [`MsgReader::next`] found.
enum Next {
    Msg(Result<Msg, Error>),
    Timeout,
    Closed,
}

/// Reads `< ... >` messages from a stream, which may share lines or be
/// split across reads. Bytes of a message cut by a read timeout stay in the
/// buffer for the next call, so a timeout never loses or garbles a message.
///
/// Socket read timeouts count in kernel ticks (4 ms at 250 Hz), far too
/// coarse for a 2 ms control cycle. A `precise` reader polls a
/// non-blocking socket and sleeps in steps of at most [`POLL_STEP`]
/// (nanosleep is exact to tens of microseconds) instead; the server, which
/// only waits for input, blocks.
#[derive(Debug)]
struct MsgReader {
    stream: TcpStream,
    buf: Vec<u8>,
    precise: bool,
}

/// The longest sleep of a precise reader between polls.
const POLL_STEP: Duration = Duration::from_micros(50);

impl MsgReader {
    fn new(stream: TcpStream, precise: bool) -> Result<Self, Error> {
        stream.set_nonblocking(precise)?;
        Ok(MsgReader {
            stream,
            buf: Vec::with_capacity(512),
            precise,
        })
    }

    /// The next complete message in the buffer, parsed in place (no
    /// allocation for a well-formed frame); bytes before a `<` are skipped;
    /// a message longer than 256 bytes is an error (and dropped).
    fn take(&mut self) -> Result<Option<Result<Msg, Error>>, Error> {
        let Some(start) = self.buf.iter().position(|&b| b == b'<') else {
            self.buf.clear();
            return Ok(None);
        };
        self.buf.drain(..start);
        match self.buf.iter().position(|&b| b == b'>') {
            Some(end) => {
                let m = &self.buf[..=end];
                let parsed = match std::str::from_utf8(m) {
                    Ok(text) => Msg::parse(text),
                    Err(_) => Msg::parse(&String::from_utf8_lossy(m)),
                };
                self.buf.drain(..=end);
                Ok(Some(parsed))
            }
            None if self.buf.len() > 256 => {
                let m = String::from_utf8_lossy(&self.buf).into_owned();
                self.buf.clear();
                Err(parse_err(&m, 256, "message longer than 256 bytes"))
            }
            None => Ok(None),
        }
    }

    /// Wait at most `timeout` for the next message.
    fn next(&mut self, timeout: Duration) -> Result<Next, Error> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(m) = self.take()? {
                return Ok(Next::Msg(m));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if !self.precise {
                if left.is_zero() {
                    return Ok(Next::Timeout);
                }
                self.stream.set_read_timeout(Some(left))?;
            }
            let mut chunk = [0u8; 2048];
            match self.stream.read(&mut chunk) {
                Ok(0) => return Ok(Next::Closed),
                Ok(k) => self.buf.extend_from_slice(&chunk[..k]),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    if !self.precise || left.is_zero() {
                        return Ok(Next::Timeout);
                    }
                    wait_for(&self.stream, Ready::Read, left);
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e.into()),
            }
        }
    }
}

/// What to wait for on a socket.
#[derive(Clone, Copy)]
enum Ready {
    Read,
    Write,
}

/// Wait until `stream` is ready or `timeout` has passed: `ppoll`, which
/// wakes when a byte arrives and otherwise times out to the nanosecond
/// (less the thread's timer slack), so a wait neither spins nor oversleeps
/// by a scheduler tick.
#[cfg(target_os = "linux")]
fn wait_for(stream: &TcpStream, ready: Ready, timeout: Duration) {
    use nix::poll::{PollFd, PollFlags, ppoll};
    use std::os::fd::AsFd;
    let flags = match ready {
        Ready::Read => PollFlags::POLLIN,
        Ready::Write => PollFlags::POLLOUT,
    };
    let mut fds = [PollFd::new(stream.as_fd(), flags)];
    // An interrupted or failed wait returns early; the caller reads again
    // and waits for what is left.
    let _ = ppoll(
        &mut fds,
        Some(nix::sys::time::TimeSpec::from_duration(timeout)),
        None,
    );
}

/// Elsewhere: sleep in short steps.
#[cfg(not(target_os = "linux"))]
fn wait_for(_stream: &TcpStream, _ready: Ready, timeout: Duration) {
    std::thread::sleep(timeout.min(POLL_STEP));
}

/// How long the client waits for each handshake answer.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(5);

/// A client of a socketcand server (or of `mrr bus serve`).
#[derive(Debug)]
pub struct Client {
    reader: MsgReader,
    writer: TcpStream,
    text: String,
}

impl Client {
    /// Connect, open `channel` and enter raw mode.
    pub fn connect(addr: SocketAddr, channel: &str) -> Result<Client, Error> {
        let s = TcpStream::connect(addr)?;
        s.set_nodelay(true)?;
        let mut c = Client {
            reader: MsgReader::new(s.try_clone()?, true)?,
            writer: s,
            text: String::with_capacity(64),
        };
        c.expect(Msg::Hi, "< hi >")?;
        c.write(&Msg::Open(channel.into()))?;
        c.expect(Msg::Ok, "< ok >")?;
        c.write(&Msg::RawMode)?;
        c.expect(Msg::Ok, "< ok >")?;
        Ok(c)
    }

    /// The writer shares the reader's non-blocking socket: a full send
    /// buffer is waited out, not an error.
    fn write(&mut self, m: &Msg) -> Result<(), Error> {
        self.text.clear();
        m.render_into(&mut self.text);
        let mut rest = self.text.as_bytes();
        while !rest.is_empty() {
            match self.writer.write(rest) {
                Ok(0) => return Err(Error::Io(std::io::ErrorKind::WriteZero.into())),
                Ok(k) => rest = &rest[k..],
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                    wait_for(&self.writer, Ready::Write, POLL_STEP);
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e.into()),
            }
        }
        Ok(())
    }

    fn expect(&mut self, want: Msg, text: &'static str) -> Result<(), Error> {
        let got = match self.reader.next(HANDSHAKE_TIMEOUT)? {
            Next::Msg(Ok(m)) if m == want => return Ok(()),
            Next::Msg(Ok(m)) => m.render(),
            Next::Msg(Err(e)) => e.to_string(),
            Next::Timeout => "(nothing within 5 s)".into(),
            Next::Closed => "(connection closed)".into(),
        };
        Err(Error::Handshake {
            expected: text,
            got,
        })
    }

    /// Send a frame.
    pub fn send(&mut self, f: &CanFrame) -> Result<(), Error> {
        self.write(&Msg::Send(*f))
    }

    /// The next frame with its bus timestamp, waiting at most `timeout`.
    /// A closed connection is an error; a message that is not a frame
    /// (an `< ok >`, say) gives `None`.
    pub fn recv(&mut self, timeout: Duration) -> Result<Option<(CanFrame, f64)>, Error> {
        match self.reader.next(timeout)? {
            Next::Msg(m) => match m? {
                Msg::Frame(f, ts) => Ok(Some((f, ts))),
                m @ Msg::Error(_) => {
                    let text = m.render();
                    Err(parse_err(&text, 0, format!("server error: {text}")))
                }
                _ => Ok(None),
            },
            Next::Timeout => Ok(None),
            Next::Closed => Err(Error::Io(std::io::Error::new(
                std::io::ErrorKind::UnexpectedEof,
                "the server closed the connection",
            ))),
        }
    }
}

/// Settings of [`serve`].
#[derive(Debug, Clone, Copy)]
pub struct ServeConfig {
    /// Bit rate of the modelled bus.
    pub bitrate: f64,
    /// Allow a non-loopback listening address.
    pub allow_remote: bool,
}

/// Bind a listener, refusing non-loopback addresses unless allowed.
pub fn bind(addr: SocketAddr, allow_remote: bool) -> Result<TcpListener, Error> {
    if !addr.ip().is_loopback() && !allow_remote {
        return Err(Error::NotLoopback { addr });
    }
    Ok(TcpListener::bind(addr)?)
}

/// Serve a virtual bus on `listener` until `stop` is set: greet each client,
/// accept `open` and `rawmode`, relay each `send` to every other client as a
/// `frame`, serialised on one bus whose frames take their exact bit time.
/// Malformed messages get `< error ... >` naming the byte.
pub fn serve(listener: TcpListener, opts: ServeConfig, stop: Arc<AtomicBool>) -> Result<(), Error> {
    listener.set_nonblocking(true)?;
    let clients: Arc<Mutex<Vec<(usize, TcpStream)>>> = Arc::new(Mutex::new(Vec::new()));
    let (tx, rx) = mpsc::channel::<(usize, CanFrame, f64)>();
    let start = Instant::now();
    // The bus: one frame at a time, each for its bit time.
    let relay_clients = Arc::clone(&clients);
    let relay_stop = Arc::clone(&stop);
    let relay = std::thread::spawn(move || {
        let mut free_at = 0.0f64;
        while !relay_stop.load(Ordering::Relaxed) {
            let Ok((from, f, arrived)) = rx.recv_timeout(Duration::from_millis(20)) else {
                continue;
            };
            // From the frame's arrival and the bus's ideal free time, so a
            // late wake-up of this thread does not add up frame after frame.
            let end = arrived.max(free_at) + f.duration(opts.bitrate);
            free_at = end;
            let wait = end - start.elapsed().as_secs_f64();
            if wait > 0.0 {
                std::thread::sleep(Duration::from_secs_f64(wait));
            }
            let text = Msg::Frame(f, end).render();
            if let Ok(mut cs) = relay_clients.lock() {
                cs.retain_mut(|(id, s)| *id == from || s.write_all(text.as_bytes()).is_ok());
            }
        }
    });
    let mut next_id = 0usize;
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((s, peer)) => {
                if !peer.ip().is_loopback() && !opts.allow_remote {
                    continue;
                }
                s.set_nonblocking(false)?;
                s.set_nodelay(true)?;
                next_id += 1;
                let id = next_id;
                let (tx, clients, stop) = (tx.clone(), Arc::clone(&clients), Arc::clone(&stop));
                std::thread::spawn(move || {
                    let _ = client_loop(id, s, &tx, &clients, &stop, start);
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5))
            }
            Err(e) => return Err(e.into()),
        }
    }
    let _ = relay.join();
    Ok(())
}

fn client_loop(
    id: usize,
    s: TcpStream,
    tx: &mpsc::Sender<(usize, CanFrame, f64)>,
    clients: &Mutex<Vec<(usize, TcpStream)>>,
    stop: &AtomicBool,
    start: Instant,
) -> Result<(), Error> {
    let mut w = s.try_clone()?;
    let mut r = MsgReader::new(s, false)?;
    w.write_all(Msg::Hi.render().as_bytes())?;
    let mut registered = false;
    while !stop.load(Ordering::Relaxed) {
        let m = match r.next(Duration::from_millis(50)) {
            Ok(Next::Msg(m)) => m,
            Ok(Next::Closed) => break,
            Ok(Next::Timeout) => continue,
            Err(Error::Io(e)) => return Err(Error::Io(e)),
            Err(e) => {
                w.write_all(
                    Msg::Error(e.to_string().replace(['<', '>'], ""))
                        .render()
                        .as_bytes(),
                )?;
                continue;
            }
        };
        match m {
            Ok(Msg::Open(_)) => w.write_all(Msg::Ok.render().as_bytes())?,
            Ok(Msg::RawMode) => {
                w.write_all(Msg::Ok.render().as_bytes())?;
                if !registered {
                    clients
                        .lock()
                        .map_err(|_| std::io::Error::other("poisoned"))?
                        .push((id, w.try_clone()?));
                    registered = true;
                }
            }
            Ok(Msg::Send(f)) => {
                let _ = tx.send((id, f, start.elapsed().as_secs_f64()));
            }
            Ok(other) => w.write_all(
                Msg::Error(format!("unexpected {}", other.render()))
                    .render()
                    .as_bytes(),
            )?,
            Err(e) => w.write_all(
                Msg::Error(e.to_string().replace(['<', '>'], ""))
                    .render()
                    .as_bytes(),
            )?,
        }
    }
    if let Ok(mut cs) = clients.lock() {
        cs.retain(|(i, _)| *i != id);
    }
    Ok(())
}

impl CanBus for Client {
    type Error = Error;
    fn send(&mut self, frame: &CanFrame) -> Result<(), Self::Error> {
        Client::send(self, frame)
    }
    fn recv(&mut self, timeout: Duration) -> Result<Received, Self::Error> {
        match Client::recv(self, timeout.max(Duration::from_micros(1))) {
            Ok(Some((f, _))) => Ok(Received::Frame(f)),
            Ok(None) => Ok(Received::Timeout),
            Err(e @ Error::Parse { .. }) => Ok(Received::Bad(e.to_string())),
            Err(e) => Err(e),
        }
    }
}
