//! `mrr discover`: find the unconfigured drives on a bus (CiA 305 LSS),
//! number them in chain order and name the assembly they form.

use crate::args::Global;
use crate::failure::Failure;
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
    /// costs one; 50 ms covers a loaded machine's socketcand round trip).
    #[arg(long, default_value_t = TIMEOUT_S)]
    pub timeout: f64,
    /// Write DIR/robot.urdf, DIR/bounds.yaml (`mrr bounds`' defaults) and
    /// ros2_canopen's DIR/bus.yml with the drives' EDS files, for the
    /// assembly found and the node ids given.
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<std::path::PathBuf>,
}

/// The answer timeout of a discovery across processes, s: a loaded
/// machine's socketcand round trip.
pub const TIMEOUT_S: f64 = 0.05;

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
    let d = on_bus(&a.bus, || {}, Run { cat, cfg })?.map_err(classify)?;
    if let Some(dir) = &a.output {
        write_files(cat, &d, dir)?;
    }
    emit(g.format, &d)
}

/// The URDF, the bounds file and bus.yml (with its EDS files) of what was found.
fn write_files(cat: &Catalog, d: &Discovery, dir: &std::path::Path) -> Result<(), Failure> {
    use crate::output::write_file;
    use mrr_urdf::ros2::{Bus, Drive, Package, PackageHardware};
    let asm = mrr_assembly::resolve(cat, &d.assembly)?;
    let model = mrr_kinematics::Model::new(&asm)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("-o {}: cannot create: {e}", dir.display()))?;
    let name = mrr_urdf::ros_name(&d.assembly);
    let urdf = mrr_urdf::to_string(&model, &name).map_err(Failure::internal)?;
    write_file(&dir.join("robot.urdf"), &urdf)?;
    let f = mrr_nodes::bounds_file(
        &d.assembly,
        &model,
        cat,
        &mrr_nodes::BoundsRequest::default(),
    )?;
    write_file(
        &dir.join("bounds.yaml"),
        &serde_yaml::to_string(&f).map_err(Failure::internal)?,
    )?;
    let mut drives = Vec::new();
    let mut eds: Vec<(String, String)> = Vec::new();
    for (n, p) in d.nodes.iter().zip(&f.controller.pid) {
        let spec = cat
            .module(&n.module)
            .and_then(|m| m.joint.as_ref())
            .ok_or_else(|| anyhow::anyhow!("`{}` is not a joint module", n.module))?;
        let eds_file = format!("{}.eds", n.module);
        if !eds.iter().any(|(e, _)| *e == eds_file) {
            eds.push((
                eds_file.clone(),
                mrr_nodes::drive_eds(n.node_id, &n.module, spec),
            ));
        }
        drives.push(Drive {
            node: n.node_id,
            eds_file,
            counts_per_rev: mrr_nodes::MOTOR_COUNTS_PER_REV,
            ratio: spec.drive.ratio,
            rated_motor_torque: spec.motor.rated_torque,
            gains: [p.kp, p.ki, p.kd],
        });
    }
    let pkg = Package {
        model: &model,
        id: &d.assembly,
        hardware: PackageHardware::Canopen(Bus {
            can_interface: "can0".into(),
            master_node: 127,
            rate_hz: f.controller.rate_hz,
            heartbeat_ms: mrr_nodes::HEARTBEAT_MS,
            heartbeat_timeout_s: f.controller.supervision.heartbeat_timeout_s,
            drives,
            eds,
        }),
        disabled: &[],
        collision_note: String::new(),
        acceleration: None,
        // Only bus.yml and the EDS files are written from this package, so
        // no package.xml carries a maintainer.
        maintainer: mrr_urdf::ros2::Maintainer {
            name: String::new(),
            email: String::new(),
        },
        version: env!("CARGO_PKG_VERSION").to_owned(),
    };
    for file in pkg.files().map_err(Failure::internal)? {
        let base = file.path.rsplit('/').next().unwrap_or(&file.path);
        if base == "bus.yml" || base.ends_with(".eds") {
            write_file(&dir.join(base), &file.text)?;
        }
    }
    Ok(())
}

/// Exit codes: nothing found 5; a node that does not answer 4; a bad bus
/// (what the drives report cannot be a catalog assembly) 2.
pub fn classify(e: DiscoverError) -> Failure {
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
