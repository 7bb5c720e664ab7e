//! The faults a demo injects, and their one text form: the grammar of
//! `mrr demo --fault SPEC`, parsed by [`DemoFault`]'s `FromStr`.
//!
//! `drop:COB[:P]`, `delay:COB:S`, `corrupt:COB|all:P`, `silent:NODE@T`,
//! `bus-off:NODE@T[..U]`, `lost:NODE@T`, `drive-fault:NODE@T`,
//! `inject:COB:HEX@T`, `push:NODE@T..U:NM`. A COB-ID is decimal or `0x` hex, 11 bits.
//!
//! ```
//! use mrr_nodes::DemoFault;
//! let f: DemoFault = "lost:2@0.5".parse().unwrap();
//! assert_eq!(f, DemoFault::NodeLost { node: 2, at: 0.5 });
//! assert!("lost:0@0.5".parse::<DemoFault>().is_err());
//! ```

use mrr_canopen::CanFrame;
use mrr_canopen::bus::Fault;
use std::str::FromStr;

/// A fault to inject.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DemoFault {
    /// A bus fault rule.
    Bus(Fault),
    /// A foreign node (id 127 on the bus) sends `frame` at `at`: garbage, a
    /// wrong-length PDO, a malformed SDO, an unknown COB-ID.
    Inject {
        /// The frame.
        frame: CanFrame,
        /// When, s.
        at: f64,
    },
    /// Drive `node` (1-based) faults at time `at`.
    DriveFault {
        /// Node id.
        node: u8,
        /// When, s.
        at: f64,
    },
    /// Drive `node` goes silent at `at` (unplugged).
    NodeLost {
        /// Node id.
        node: u8,
        /// When, s.
        at: f64,
    },
    /// An external torque of `torque` N m on the link of joint `node`
    /// from `at` to `until` (a collision, a hand on the arm): not a bus
    /// fault but a disturbance of the plant, the one that pushes a joint
    /// out of its error tube.
    Push {
        /// Node id (the joint's).
        node: u8,
        /// From, s.
        at: f64,
        /// Until, s.
        until: f64,
        /// Link-side torque, N m.
        torque: f64,
    },
}

/// The forms [`DemoFault`] accepts, for messages.
const FAULT_FORMS: &str = "drop:COB[:P], delay:COB:S, corrupt:COB|all:P, silent:NODE@T, bus-off:NODE@T[..U], lost:NODE@T, drive-fault:NODE@T, inject:COB:HEX@T, push:NODE@T..U:NM";

/// Why a fault spec was refused: the spec and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("fault `{spec}`: {why}")]
pub struct FaultSpecError {
    /// The spec as given.
    pub spec: String,
    /// What is wrong.
    pub why: String,
}

fn cob(s: &str) -> Result<Option<u32>, String> {
    if s == "all" {
        return Ok(None);
    }
    let v = s.strip_prefix("0x").map_or_else(
        || s.parse::<u32>().ok(),
        |h| u32::from_str_radix(h, 16).ok(),
    );
    v.filter(|v| *v <= 0x7FF)
        .map(Some)
        .ok_or_else(|| format!("`{s}` is not an 11-bit COB-ID (0x182, 386 or all)"))
}

fn node_at(s: &str) -> Result<(u8, f64), String> {
    let (n, t) = s
        .split_once('@')
        .ok_or_else(|| format!("`{s}` is not NODE@SECONDS"))?;
    let node: u8 = n.parse().map_err(|_| format!("`{n}` is not a node id"))?;
    let at: f64 = t.parse().map_err(|_| format!("`{t}` is not a time"))?;
    if node == 0 || node > 127 || !at.is_finite() || at < 0.0 {
        return Err(format!("`{s}`: node must be 1..=127 and the time >= 0"));
    }
    Ok((node, at))
}

fn prob(s: &str) -> Result<f64, String> {
    let p: f64 = s
        .parse()
        .map_err(|_| format!("`{s}` is not a probability"))?;
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(format!("probability {p} is not in [0, 1]"))
    }
}

fn time(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(format!("`{s}` is not a time >= 0 in seconds")),
    }
}

/// `NODE@T`, or `NODE@T..U` for a node that recovers at U.
fn bus_off(na: &str) -> Result<Fault, String> {
    let (na, until) = match na.split_once("..") {
        Some((na, u)) => (
            na,
            u.parse::<f64>()
                .map_err(|_| format!("`{u}` is not a time"))?,
        ),
        None => (na, f64::INFINITY),
    };
    let (node, at) = node_at(na)?;
    if until.is_nan() || until <= at {
        return Err("recovery must come after the bus-off".into());
    }
    Ok(Fault::BusOff {
        node: usize::from(node),
        at,
        until,
    })
}

/// `push:NODE@T..U:NM`, e.g. `push:2@0.5..0.6:150`.
fn push(window: &str, nm: &str) -> Result<DemoFault, String> {
    let (na, until) = window
        .split_once("..")
        .ok_or_else(|| format!("`{window}` is not NODE@T..U"))?;
    let (node, at) = node_at(na)?;
    let until = time(until)?;
    if until <= at {
        return Err("the push must end after it starts".into());
    }
    let torque: f64 = match nm.parse::<f64>() {
        Ok(v) if v.is_finite() && v != 0.0 => v,
        _ => return Err(format!("`{nm}` is not a torque in N m (finite, not 0)")),
    };
    Ok(DemoFault::Push {
        node,
        at,
        until,
        torque,
    })
}

/// `inject:COB:HEX@T`, e.g. `inject:0x181:0102@0.5` (a 2-byte TPDO).
fn inject(c: &str, hex_at: &str) -> Result<DemoFault, String> {
    let (hex, at) = hex_at
        .split_once('@')
        .ok_or_else(|| "expected inject:COB:HEX@SECONDS".to_string())?;
    let at = time(at)?;
    let id = cob(c)?.ok_or_else(|| "inject needs one COB-ID".to_string())?;
    if hex.len() % 2 != 0 || hex.len() > 16 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err("data is up to 8 bytes of two hex digits".into());
    }
    let data: Vec<u8> = (0..hex.len())
        .step_by(2)
        .map(|k| u8::from_str_radix(&hex[k..k + 2], 16).unwrap_or(0))
        .collect();
    let frame =
        CanFrame::standard(id as u16, &data).ok_or_else(|| "not an 11-bit frame".to_string())?;
    Ok(DemoFault::Inject { frame, at })
}

fn parse(spec: &str) -> Result<DemoFault, String> {
    let (kind, rest) = spec
        .split_once(':')
        .ok_or_else(|| "expected KIND:ARGS".to_string())?;
    let parts: Vec<&str> = rest.split(':').collect();
    Ok(match (kind, parts.as_slice()) {
        ("drop", [c]) => DemoFault::Bus(Fault::Drop {
            cob_id: cob(c)?,
            p: 1.0,
        }),
        ("drop", [c, p]) => DemoFault::Bus(Fault::Drop {
            cob_id: cob(c)?,
            p: prob(p)?,
        }),
        ("delay", [c, s]) => DemoFault::Bus(Fault::Delay {
            cob_id: cob(c)?,
            by: time(s)?,
        }),
        ("corrupt", [c, p]) => DemoFault::Bus(Fault::Corrupt {
            cob_id: cob(c)?,
            p: prob(p)?,
        }),
        ("silent", [na]) => {
            let (node, at) = node_at(na)?;
            DemoFault::Bus(Fault::Silent {
                node: usize::from(node),
                at,
            })
        }
        ("bus-off", [na]) => DemoFault::Bus(bus_off(na)?),
        ("inject", [c, hex_at]) => inject(c, hex_at)?,
        ("push", [window, nm]) => push(window, nm)?,
        ("lost", [na]) => {
            let (node, at) = node_at(na)?;
            DemoFault::NodeLost { node, at }
        }
        ("drive-fault", [na]) => {
            let (node, at) = node_at(na)?;
            DemoFault::DriveFault { node, at }
        }
        _ => return Err(format!("unknown kind or arguments ({FAULT_FORMS})")),
    })
}

impl DemoFault {
    /// The node a fault is about (1-based), and when it fires, where it has
    /// either.
    pub fn node_and_time(&self) -> (Option<usize>, Option<f64>) {
        match *self {
            DemoFault::Bus(Fault::Silent { node, at }) => (Some(node), Some(at)),
            DemoFault::Bus(Fault::BusOff { node, at, .. }) => (Some(node), Some(at)),
            DemoFault::Bus(_) => (None, None),
            DemoFault::Inject { at, .. } => (None, Some(at)),
            DemoFault::DriveFault { node, at }
            | DemoFault::NodeLost { node, at }
            | DemoFault::Push { node, at, .. } => (Some(usize::from(node)), Some(at)),
        }
    }
}

/// A COB-ID as the grammar takes it: `all`, or three hex digits.
fn cob_text(c: Option<u32>) -> String {
    c.map_or_else(|| "all".into(), |c| format!("0x{c:03X}"))
}

/// The fault in the grammar's own text, so that what a report prints can
/// be given back to `--fault`.
impl std::fmt::Display for DemoFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            DemoFault::Bus(Fault::Drop { cob_id, p }) => write!(f, "drop:{}:{p}", cob_text(cob_id)),
            DemoFault::Bus(Fault::Delay { cob_id, by }) => {
                write!(f, "delay:{}:{by}", cob_text(cob_id))
            }
            DemoFault::Bus(Fault::Corrupt { cob_id, p }) => {
                write!(f, "corrupt:{}:{p}", cob_text(cob_id))
            }
            DemoFault::Bus(Fault::Silent { node, at }) => write!(f, "silent:{node}@{at}"),
            DemoFault::Bus(Fault::BusOff { node, at, until }) if until.is_finite() => {
                write!(f, "bus-off:{node}@{at}..{until}")
            }
            DemoFault::Bus(Fault::BusOff { node, at, .. }) => write!(f, "bus-off:{node}@{at}"),
            DemoFault::Inject { frame, at } => {
                use embedded_can::Frame as _;
                let hex: String = frame.data().iter().map(|b| format!("{b:02X}")).collect();
                write!(f, "inject:0x{:03X}:{hex}@{at}", frame.raw_id())
            }
            DemoFault::NodeLost { node, at } => write!(f, "lost:{node}@{at}"),
            DemoFault::DriveFault { node, at } => write!(f, "drive-fault:{node}@{at}"),
            DemoFault::Push {
                node,
                at,
                until,
                torque,
            } => write!(f, "push:{node}@{at}..{until}:{torque}"),
        }
    }
}

impl FromStr for DemoFault {
    type Err = FaultSpecError;
    fn from_str(spec: &str) -> Result<Self, FaultSpecError> {
        parse(spec).map_err(|why| FaultSpecError {
            spec: spec.to_owned(),
            why,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fault_prints_as_the_spec_that_parses_back_to_it() {
        for spec in [
            "drop:0x181:1",
            "drop:all:0.3",
            "delay:0x181:0.002",
            "corrupt:all:0.1",
            "silent:1@0.5",
            "bus-off:2@0.5",
            "bus-off:2@0.5..0.9",
            "lost:3@1",
            "drive-fault:1@0.2",
            "inject:0x181:0102@0.5",
            "push:2@0.5..0.6:150",
            "push:1@0.5..0.6:-20.5",
        ] {
            let f: DemoFault = spec.parse().unwrap();
            assert_eq!(f.to_string(), spec);
            assert_eq!(f.to_string().parse::<DemoFault>().unwrap(), f);
        }
    }

    #[test]
    fn every_kind_parses_and_bad_specs_name_themselves() {
        for ok in [
            "drop:0x181",
            "drop:386:0.3",
            "delay:0x181:0.002",
            "corrupt:all:0.1",
            "silent:1@0.5",
            "bus-off:2@0.5",
            "bus-off:2@0.5..0.9",
            "lost:3@1",
            "drive-fault:1@0.2",
            "inject:0x181:0102@0.5",
        ] {
            ok.parse::<DemoFault>()
                .unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
        for bad in [
            "drop",
            "drop:0x800",
            "drop:1:2",
            "delay:1:-1",
            "silent:0@1",
            "silent:1@-1",
            "bus-off:1@2..1",
            "inject:0x181:012@0",
            "inject:all:01@0",
            "lost:1",
            "push:1@0.5:150",
            "push:1@0.5..0.4:150",
            "push:1@0.5..0.6:0",
            "push:1@0.5..0.6:inf",
            "push:0@0.5..0.6:10",
            "nope:1",
        ] {
            let e = bad.parse::<DemoFault>().unwrap_err();
            assert!(e.to_string().contains(bad), "{e}");
        }
    }
}
