//! Plug and play: the robot tells the controller what it is. [`discover`]
//! finds the unconfigured drives on a bus by CiA 305 fastscan, numbers
//! them, reads each one's identity and mated ports by SDO, puts them in
//! chain order from the base, renumbers them in that order from the base
//! id, and names the assembly they form in the catalog's usual naming.
//!
//! Each drive reports its two mates ([`MATED_PORT_INPUT`],
//! [`MATED_PORT_OUTPUT`]): the neighbouring drive's serial and port, its
//! own port and the key twist. On hardware this is a connector id line;
//! the emulated drives carry it from the assembly they were started with
//! ([`mates_of`]).
//!
//! A bad bus is refused with a [`DiscoverError`] naming the node and the
//! step, and leaves no node half configured: every node this run numbered
//! is unconfigured again (node id 0xFF) before the error returns.

use crate::identity;
use embedded_can::Frame as _;
use mrr_canopen::lss::{self, Address, FastScan, Request, Response, Step};
use mrr_canopen::od::entries::{IDENTITY, MATED_PORT_INPUT, MATED_PORT_OUTPUT, Object};
use mrr_canopen::od::{SdoResponse, sdo_decode_response, sdo_upload_request};
use mrr_canopen::transport::{CanBus, Received};
use mrr_canopen::{CanFrame, Message, NmtCommand, cob};
use serde::Serialize;
use std::time::Duration;

mod chain;
mod topology;

use chain::{assembly_id, chain_order, check_serials};
pub use topology::{MatedPort, mates_of, unconfigured_drives};

/// Settings of [`discover`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscoverConfig {
    /// The node id of the drive nearest the base; the others follow.
    pub base_id: u8,
    /// How long to wait for each answer (an unanswered fastscan bit costs
    /// one timeout).
    pub timeout: Duration,
}

impl Default for DiscoverConfig {
    fn default() -> Self {
        DiscoverConfig {
            base_id: 1,
            timeout: Duration::from_millis(20),
        }
    }
}

/// One drive found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Node {
    /// Its node id now, in chain order from the base id.
    pub node_id: u8,
    /// The catalog joint module its product code names.
    pub module: String,
    /// Vendor id.
    pub vendor_id: u32,
    /// Product code.
    pub product_code: u32,
    /// Revision number.
    pub revision: u32,
    /// Serial number.
    pub serial: u32,
    /// Its mate towards the base.
    pub input: MatedPort,
    /// Its mate towards the tool.
    pub output: MatedPort,
}

/// What [`discover`] found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Discovery {
    /// The assembly's id, in the usual naming (`thesis:AA-RR-RR`).
    pub assembly: String,
    /// The drives, in chain order from the base.
    pub nodes: Vec<Node>,
}

/// Why a discovery failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DiscoverError {
    /// No unconfigured drive answered the fastscan reset.
    #[error("no unconfigured node answered the LSS fastscan reset within {timeout_s} s")]
    NoNodes {
        /// The timeout, s.
        timeout_s: f64,
    },
    /// A node stopped answering.
    #[error("no answer to {step} within {timeout_s} s")]
    Silent {
        /// The step.
        step: String,
        /// The timeout, s.
        timeout_s: f64,
    },
    /// A node answered LSS but not SDO.
    #[error(
        "node {node} (serial {serial}) answers LSS but not SDO: no answer to the read of {object} within {timeout_s} s"
    )]
    NoSdo {
        /// Its node id then.
        node: u8,
        /// Its serial.
        serial: u32,
        /// The object read, by name.
        object: String,
        /// The timeout, s.
        timeout_s: f64,
    },
    /// An SDO read was refused or its answer made no sense.
    #[error("node {node}: reading {object}: {why}")]
    Sdo {
        /// Node id.
        node: u8,
        /// Object.
        object: String,
        /// Why.
        why: String,
    },
    /// Two nodes have one serial number.
    #[error("two nodes have serial number {serial}: {} and {}", modules.0, modules.1)]
    DuplicateSerial {
        /// The serial.
        serial: u32,
        /// Their modules.
        modules: (String, String),
    },
    /// A product code no catalog joint module has.
    #[error(
        "the node with serial {serial} has product code 0x{code:08X}, which names no joint module of the catalog"
    )]
    UnknownProduct {
        /// Serial.
        serial: u32,
        /// Product code.
        code: u32,
    },
    /// The mates do not make one chain from the base.
    #[error("the drives' mates are not a chain from the base: {why}")]
    NotAChain {
        /// What is wrong.
        why: String,
    },
    /// Two neighbouring drives whose mated ports no catalog tube joins
    /// (nor do they mate directly: their interfaces differ).
    #[error(
        "node {upstream}'s {upstream_port} output ({upstream_interface}) and node {downstream}'s {downstream_port} input ({downstream_interface}) are mates, but no tube of the catalog joins {upstream_interface} to {downstream_interface}"
    )]
    NoTube {
        /// The upstream drive's node id (chain order).
        upstream: u8,
        /// Its output port, `A` or `R`.
        upstream_port: char,
        /// That port's interface.
        upstream_interface: String,
        /// The downstream drive's node id.
        downstream: u8,
        /// Its input port.
        downstream_port: char,
        /// That port's interface.
        downstream_interface: String,
    },
    /// No layout of the catalog has this chain.
    #[error("no layout of the catalog has the joints {modules} on ports {ports} with these twists")]
    NoAssembly {
        /// The modules, `.`-joined, in chain order.
        modules: String,
        /// The ports, `AA-RR-..`.
        ports: String,
    },
    /// More drives than node ids from the base id.
    #[error("{count} drives from base id {base}: node ids past 127")]
    TooMany {
        /// Drives found so far.
        count: usize,
        /// The base id.
        base: u8,
    },
    /// The transport failed.
    #[error("CAN transport")]
    Transport(#[source] Box<dyn std::error::Error + Send + Sync>),
}

/// Find, number and name the unconfigured drives on `bus`.
pub fn discover<B: CanBus>(
    bus: &mut B,
    catalog: &mrr_catalog::Catalog,
    cfg: &DiscoverConfig,
) -> Result<Discovery, DiscoverError> {
    let mut m = Master {
        bus,
        timeout: cfg.timeout,
        numbered: Vec::new(),
        hints: hints(catalog),
    };
    let r = m.run(catalog, cfg.base_id);
    if r.is_err() {
        // Leave no node half configured. A failure here is not the one to report.
        let _ = m.unconfigure_all();
    }
    r
}

struct Master<'b, B> {
    bus: &'b mut B,
    timeout: Duration,
    /// (address, node id) of every node this run numbered.
    numbered: Vec<(Address, u8)>,
    /// What the fastscan tries first for each LSS part ([`hints`]).
    hints: [Vec<u32>; 4],
}

/// The fastscan's hints ([`FastScan::with_hints`]): the toolkit's vendor
/// id, the product codes of the catalog's joint modules (sorted) and the
/// drives' revision; no serial, which is each drive's own. A drive of
/// another vendor, or of a module the catalog does not have, is still
/// found, by the bit search, and then refused by name.
fn hints(catalog: &mrr_catalog::Catalog) -> [Vec<u32>; 4] {
    let mut products: Vec<u32> = (catalog.modules.iter())
        .filter(|(_, m)| m.joint.is_some())
        .map(|(name, _)| crate::identity::product_code(name))
        .collect();
    products.sort_unstable();
    products.dedup();
    [
        vec![crate::identity::VENDOR_ID],
        products,
        vec![crate::identity::REVISION],
        Vec::new(),
    ]
}

impl<B: CanBus> Master<'_, B> {
    fn timeout_s(&self) -> f64 {
        self.timeout.as_secs_f64()
    }

    fn send(&mut self, f: CanFrame) -> Result<(), DiscoverError> {
        self.bus
            .send(&f)
            .map_err(|e| DiscoverError::Transport(Box::new(e)))
    }

    fn lss(&mut self, r: Request) -> Result<(), DiscoverError> {
        self.send(CanFrame::standard(lss::MASTER_TO_SLAVE, &r.encode()).expect("8 bytes"))
    }

    /// Send `r` and wait for its answer; `None` at the timeout.
    fn ask(&mut self, r: Request) -> Result<Option<Response>, DiscoverError> {
        self.lss(r)?;
        self.wait_for(|f| {
            (f.raw_id() == u32::from(lss::SLAVE_TO_MASTER))
                .then(|| Response::decode(f.data()).ok())
                .flatten()
                .filter(|a| r.is_answered_by(*a))
        })
    }

    /// Frames until `pick` takes one, or the timeout.
    fn wait_for<T>(
        &mut self,
        mut pick: impl FnMut(&CanFrame) -> Option<T>,
    ) -> Result<Option<T>, DiscoverError> {
        let start = std::time::Instant::now();
        let mut budget = self.timeout;
        loop {
            match self
                .bus
                .recv(budget)
                .map_err(|e| DiscoverError::Transport(Box::new(e)))?
            {
                Received::Frame(f) => {
                    if let Some(t) = pick(&f) {
                        return Ok(Some(t));
                    }
                }
                Received::Bad(_) => {}
                Received::Timeout => return Ok(None),
            }
            // What is left of the timeout, in wall-clock time. (On a
            // simulated bus, whose time is virtual, an unrelated frame
            // restarts the wait: its timeouts run in bus time.)
            budget = self.timeout.saturating_sub(start.elapsed());
            if budget.is_zero() {
                return Ok(None);
            }
        }
    }

    fn run(
        &mut self,
        catalog: &mrr_catalog::Catalog,
        base: u8,
    ) -> Result<Discovery, DiscoverError> {
        self.lss(Request::SwitchGlobal(false))?;
        // 1. Fastscan and temporary ids in scan order.
        loop {
            let Some(address) = self.fastscan()? else {
                break;
            };
            let id = self.next_id(base)?;
            self.configure(address, id, false)?;
            self.lss(Request::SwitchGlobal(false))?;
            self.numbered.push((address, id));
        }
        if self.numbered.is_empty() {
            return Err(DiscoverError::NoNodes {
                timeout_s: self.timeout_s(),
            });
        }
        // 2. Identity and mates by SDO.
        let mut nodes = Vec::new();
        for (address, id) in self.numbered.clone() {
            nodes.push(self.read_node(catalog, address, id)?);
        }
        check_serials(&nodes)?;
        // 3. Chain order, then ids in that order.
        let order = chain_order(&nodes)?;
        let mut chain: Vec<Node> = order.iter().map(|&k| nodes[k].clone()).collect();
        self.renumber(&mut chain, base)?;
        let assembly = assembly_id(catalog, &chain)?;
        Ok(Discovery {
            assembly,
            nodes: chain,
        })
    }

    fn next_id(&self, base: u8) -> Result<u8, DiscoverError> {
        let id = usize::from(base) + self.numbered.len();
        if id > 127 {
            return Err(DiscoverError::TooMany {
                count: self.numbered.len() + 1,
                base,
            });
        }
        Ok(id as u8)
    }

    /// One fastscan: the address found (that slave now in configuration
    /// state), or `None` when no unconfigured slave is left.
    fn fastscan(&mut self) -> Result<Option<Address>, DiscoverError> {
        let mut scan = FastScan::with_hints(self.hints.clone());
        loop {
            self.send(CanFrame::standard(lss::MASTER_TO_SLAVE, &scan.request()).expect("8 bytes"))?;
            let answered = self
                .wait_for(|f| {
                    (f.raw_id() == u32::from(lss::SLAVE_TO_MASTER)
                        && Response::decode(f.data()) == Ok(Response::Identify))
                    .then_some(())
                })?
                .is_some();
            match scan.answer(answered) {
                Step::Continue => {}
                Step::Found(a) => return Ok(Some(a)),
                Step::NoneLeft => return Ok(None),
                Step::Lost { sub } => {
                    return Err(DiscoverError::Silent {
                        step: format!(
                            "the LSS fastscan confirmation of {} (node {} of the scan)",
                            [
                                "the vendor id",
                                "the product code",
                                "the revision",
                                "the serial number"
                            ][usize::from(sub)],
                            self.numbered.len() + 1
                        ),
                        timeout_s: self.timeout_s(),
                    });
                }
            }
        }
    }

    /// Give the slave at `address` (in configuration state unless
    /// `select`) node id `id`.
    fn configure(&mut self, address: Address, id: u8, select: bool) -> Result<(), DiscoverError> {
        let silent = |what: &str, me: &Self| DiscoverError::Silent {
            step: format!("LSS {what} of serial {}", address.serial),
            timeout_s: me.timeout_s(),
        };
        if select {
            for (k, part) in address.parts().into_iter().enumerate().take(3) {
                self.lss(Request::SwitchSelective(k as u8, part))?;
            }
            if self
                .ask(Request::SwitchSelective(3, address.serial))?
                .is_none()
            {
                return Err(silent("switch state selective", self));
            }
        }
        match self.ask(Request::ConfigureNodeId(id))? {
            Some(Response::Configured(0)) => Ok(()),
            Some(Response::Configured(code)) => Err(DiscoverError::Silent {
                step: format!(
                    "LSS configure node id {id} of serial {} (error {code})",
                    address.serial
                ),
                timeout_s: self.timeout_s(),
            }),
            _ => Err(silent("configure node id", self)),
        }
    }

    fn sdo_read(&mut self, node: u8, serial: u32, o: Object) -> Result<u32, DiscoverError> {
        let req = sdo_upload_request(o.index, o.sub);
        let tx = cob::SDO_TX + u32::from(node);
        for _try in 0..3 {
            self.send(
                CanFrame::standard((cob::SDO_RX + u32::from(node)) as u16, &req).expect("8 bytes"),
            )?;
            let got = self.wait_for(|f| {
                (f.raw_id() == tx)
                    .then(|| sdo_decode_response(tx, f.data(), o.index, o.sub).ok())
                    .flatten()
            })?;
            match got {
                Some(SdoResponse::Uploaded(v, _)) => return Ok(v),
                Some(other) => {
                    return Err(DiscoverError::Sdo {
                        node,
                        object: o.name.into(),
                        why: format!("{other:?}"),
                    });
                }
                None => {}
            }
        }
        Err(DiscoverError::NoSdo {
            node,
            serial,
            object: o.name.into(),
            timeout_s: self.timeout_s(),
        })
    }

    fn read_node(
        &mut self,
        catalog: &mrr_catalog::Catalog,
        address: Address,
        id: u8,
    ) -> Result<Node, DiscoverError> {
        let [_, vendor, product, revision, serial] = IDENTITY;
        let mut ident = [0u32; 4];
        for (v, o) in ident.iter_mut().zip([vendor, product, revision, serial]) {
            *v = self.sdo_read(id, address.serial, o)?;
        }
        if Address::from_parts(ident) != address {
            return Err(DiscoverError::Sdo {
                node: id,
                object: "Identity".into(),
                why: format!(
                    "SDO gives {:?}, LSS gave {address:?}",
                    Address::from_parts(ident)
                ),
            });
        }
        let mut mates = [[0u32; 4]; 2];
        for (m, record) in mates.iter_mut().zip([MATED_PORT_INPUT, MATED_PORT_OUTPUT]) {
            for (v, o) in m.iter_mut().zip(&record[1..]) {
                *v = self.sdo_read(id, address.serial, *o)?;
            }
        }
        let module =
            identity::module_of(catalog, address.product).ok_or(DiscoverError::UnknownProduct {
                serial: address.serial,
                code: address.product,
            })?;
        Ok(Node {
            node_id: id,
            module: module.into(),
            vendor_id: address.vendor,
            product_code: address.product,
            revision: address.revision,
            serial: address.serial,
            input: MatedPort::from_values(mates[0]),
            output: MatedPort::from_values(mates[1]),
        })
    }

    /// Node ids in chain order from `base`: every node whose id changes is
    /// configured by switch state selective, then all reset communication.
    fn renumber(&mut self, chain: &mut [Node], base: u8) -> Result<(), DiscoverError> {
        let mut resets = Vec::new();
        for (p, n) in chain.iter_mut().enumerate() {
            let want = base + p as u8;
            if n.node_id != want {
                let a = Address {
                    vendor: n.vendor_id,
                    product: n.product_code,
                    revision: n.revision,
                    serial: n.serial,
                };
                self.configure(a, want, true)?;
                self.lss(Request::SwitchGlobal(false))?;
                resets.push(n.node_id);
                if let Some(e) = self.numbered.iter_mut().find(|(x, _)| *x == a) {
                    e.1 = want;
                }
                n.node_id = want;
            }
        }
        for old in resets {
            self.send(
                Message::Nmt {
                    command: NmtCommand::ResetCommunication,
                    node: old,
                }
                .encode(),
            )?;
        }
        Ok(())
    }

    /// Every node numbered here back to node id 0xFF.
    fn unconfigure_all(&mut self) -> Result<(), DiscoverError> {
        self.lss(Request::SwitchGlobal(false))?;
        for (a, id) in std::mem::take(&mut self.numbered) {
            // It may be the one that is silent; go on with the others.
            let _ = self.configure(a, lss::UNCONFIGURED, true);
            self.lss(Request::SwitchGlobal(false))?;
            self.send(
                Message::Nmt {
                    command: NmtCommand::ResetCommunication,
                    node: id,
                }
                .encode(),
            )?;
        }
        Ok(())
    }
}
