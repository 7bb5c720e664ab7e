//! `mrr discover`: find the unconfigured drives on a bus (CiA 305 LSS),
//! number them in chain order and name the assembly they form.

use crate::Failure;
use crate::cli::Global;
use crate::input::{BUS_HELP, BusSpec, OnBus, on_bus};
use crate::output::{Table, emit};
use mrr_catalog::Catalog;
use mrr_nodes::discover::{DiscoverConfig, DiscoverError, Discovery, discover};
use std::fmt::Write as _;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[arg(long, value_name = "ADDR", help = BUS_HELP)]
    pub bus: BusSpec,
    /// Node id of the drive nearest the base; the others follow in chain order.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=127))]
    pub base_id: u8,
    /// How long to wait for each answer, s (an unanswered fastscan bit
    /// costs one).
    #[arg(long, default_value_t = 0.02)]
    pub timeout: f64,
}

struct Run<'a> {
    cat: &'a Catalog,
    cfg: DiscoverConfig,
}

impl OnBus for Run<'_> {
    type Out = Result<Discovery, DiscoverError>;
    fn run<B: mrr_canopen::transport::CanBus>(
        self,
        bus: &mut B,
    ) -> Result<Self::Out, mrr_nodes::Error> {
        Ok(discover(bus, self.cat, &self.cfg))
    }
}

pub fn run(g: &Global, cat: &Catalog, a: &Args) -> Result<(), Failure> {
    if !(a.timeout.is_finite() && a.timeout > 0.0 && a.timeout <= 10.0) {
        return Err(anyhow::anyhow!("--timeout must be in (0, 10] s, is {}", a.timeout).into());
    }
    let cfg = DiscoverConfig {
        base_id: a.base_id,
        timeout: Duration::from_secs_f64(a.timeout),
    };
    match on_bus(&a.bus, Run { cat, cfg })? {
        Ok(d) => emit(g.format, &d),
        Err(e) => Err(classify(e)),
    }
}

/// Exit codes: nothing found 5; a node that does not answer 4; a bad bus
/// (what the drives report cannot be a catalog assembly) 2.
fn classify(e: DiscoverError) -> Failure {
    let msg = anyhow::anyhow!("discover: {e}");
    match e {
        DiscoverError::NoNodes { .. } => Failure::NotFound(msg),
        DiscoverError::Silent { .. } | DiscoverError::NoSdo { .. } | DiscoverError::Sdo { .. } => {
            Failure::NotStarted(msg)
        }
        DiscoverError::Transport(_) => Failure::Internal(msg),
        _ => Failure::Input(msg),
    }
}

impl Table for Discovery {
    fn table(&self) -> String {
        let mut s = format!("{}\n", self.assembly);
        for n in &self.nodes {
            let _ = writeln!(
                s,
                "node {:>3}  {:<8} serial {:<10} product 0x{:08X}  in {}<-{} {} deg  out {}->{} {} deg",
                n.node_id,
                n.module,
                n.serial,
                n.product_code,
                n.input.own_port,
                n.input.neighbour_port,
                n.input.twist_deg,
                n.output.own_port,
                n.output.neighbour_port,
                n.output.twist_deg
            );
        }
        s
    }
}
