//! Command-line arguments.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Modular and reconfigurable robots: module catalog, port assemblies,
/// kinematic models, DH tables and URDF.
#[derive(Debug, Parser)]
#[command(name = "mrr", version, about, long_about = None)]
pub struct Cli {
    #[command(flatten)]
    pub global: Global,
    #[command(subcommand)]
    pub command: Command,
}

/// Options every command takes.
#[derive(Debug, Args)]
pub struct Global {
    /// Output format.
    #[arg(long, global = true, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// A catalog folder (or file) to use instead of the embedded one.
    #[arg(long, global = true, value_name = "DIR")]
    pub catalog: Option<PathBuf>,
}

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    Table,
    /// JSON, field names as documented in the README.
    Json,
    /// The same structure as JSON, in YAML.
    Yaml,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check or list the module catalog.
    Catalog {
        #[command(subcommand)]
        action: CatalogAction,
    },
    /// Screen every port assembly of a layout: singularity, manipulability,
    /// reach, workspace, self-collision, task reachability, equivalence.
    #[command(args_conflicts_with_subcommands = true)]
    Screen {
        #[command(flatten)]
        opts: ScreenOpts,
        #[command(subcommand)]
        sub: Option<ScreenSub>,
    },
    /// List every port assembly of a layout.
    Enumerate {
        /// Layout name.
        #[arg(long, default_value = "thesis")]
        layout: String,
    },
    /// The DH table of an assembly.
    Dh {
        #[command(flatten)]
        assembly: AssemblyArg,
        /// Modified (Craig) DH instead of standard DH.
        #[arg(long)]
        modified: bool,
    },
    /// Forward kinematics: the pose of every link and of the tool.
    Fk {
        #[command(flatten)]
        assembly: AssemblyArg,
        #[command(flatten)]
        q: JointArgs,
    },
    /// The 6 x n geometric Jacobian at the tool (root frame, linear rows first).
    Jacobian {
        #[command(flatten)]
        assembly: AssemblyArg,
        #[command(flatten)]
        q: JointArgs,
    },
    /// Rigid-body dynamics at one state: mass matrix, inverse-dynamics torques, gravity.
    Dynamics {
        #[command(flatten)]
        assembly: AssemblyArg,
        /// Joint angles, comma separated (radians; degrees with --deg).
        #[arg(long, value_name = "Q1,...", allow_hyphen_values = true)]
        q: String,
        /// Joint velocities (rad/s; deg/s with --deg); zero if absent.
        #[arg(long, value_name = "QD1,...", allow_hyphen_values = true)]
        qd: Option<String>,
        /// Joint accelerations (rad/s^2; deg/s^2 with --deg); zero if absent.
        #[arg(long, value_name = "QDD1,...", allow_hyphen_values = true)]
        qdd: Option<String>,
        /// Read angles and their rates in degrees.
        #[arg(long)]
        deg: bool,
        /// Accept joint angles outside the joint ranges.
        #[arg(long)]
        ignore_limits: bool,
        /// Point-mass payload at the tool centre point, kg.
        #[arg(long, value_name = "KG", default_value_t = 0.0)]
        payload: f64,
    },
    /// Joint bounds and control-law constants of the decentralized robust
    /// controller (thesis eqs. 4.8-4.11, 4.15-4.39), for the controller to load.
    Bounds {
        #[command(flatten)]
        assembly: AssemblyArg,
        /// Largest payload at the tool centre point, kg.
        #[arg(long, value_name = "KG", default_value_t = 13.6)]
        payload: f64,
        /// Desired motion of every joint: sine:AMPLITUDE_DEG,PERIOD_S (eq. 5.3).
        #[arg(long, default_value = "sine:90,10")]
        trajectory: String,
        /// Link-side proportional gain of the fictitious control, 1/s^2.
        #[arg(long, default_value_t = 100.0)]
        kp: f64,
        /// Workspace samples.
        #[arg(long, default_value_t = 512)]
        samples: usize,
    },
    /// Simulate the robot with flexible joints under constant or sinusoidal motor torques.
    Simulate {
        #[command(flatten)]
        assembly: AssemblyArg,
        /// Simulated time, s.
        #[arg(long, default_value_t = 1.0)]
        duration: f64,
        /// Integration rate, Hz (RK4).
        #[arg(long, default_value_t = 10_000.0)]
        rate: f64,
        /// Start at rest at these link angles (rad); zeros if absent.
        #[arg(long, value_name = "Q1,...", allow_hyphen_values = true)]
        q0: Option<String>,
        /// Motor torques, motor side, N m; zeros if absent.
        #[arg(long, value_name = "T1,...", allow_hyphen_values = true)]
        torque: Option<String>,
        /// Modulate the torques by sin(2 pi f t) at this frequency, Hz.
        #[arg(long, value_name = "HZ")]
        sine: Option<f64>,
        /// Hold the motors at the torques that balance gravity at the start,
        /// added to --torque.
        #[arg(long)]
        hold: bool,
        /// Point-mass payload at the tool centre point, kg.
        #[arg(long, value_name = "KG", default_value_t = 0.0)]
        payload: f64,
        /// Seed of the sensor noise.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// CSV of the states, one row per sample.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
        /// SVG plot of the link angles.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// Rows per second in the CSV.
        #[arg(long, default_value_t = 1000.0)]
        sample: f64,
    },
    /// Fit stiffness or friction from measurements, or make synthetic ones.
    Calibrate {
        #[command(subcommand)]
        action: CalibrateAction,
    },
    /// The closed loop over a simulated CAN bus: a CANopen controller node,
    /// one emulated CiA 402 drive per joint, the flexible-joint plant.
    Demo {
        /// Assembly.
        #[arg(long, short = 'a', default_value = "puma", value_name = "ID")]
        assembly: String,
        /// SYNC (control) rate, Hz.
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        /// Simulated time, s.
        #[arg(long, default_value_t = 2.0)]
        duration: f64,
        /// Bus bit rate, bit/s.
        #[arg(long, default_value_t = 1e6)]
        bitrate: f64,
        /// Seed of sensor noise and bus faults.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Cycles without feedback (controller) or command (drive) before a
        /// quick stop. Raise it on a lossy bus.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
        watchdog: u32,
        /// After a reaction, try a fault reset and enable again this many
        /// seconds later, once every drive answers. Default: stay stopped.
        #[arg(long, value_name = "SECONDS")]
        fault_reset: Option<f64>,
        /// Faults, repeatable: drop:COB[:P], delay:COB:S, corrupt:COB|all:P,
        /// silent:NODE@T, bus-off:NODE@T[..U], lost:NODE@T, drive-fault:NODE@T,
        /// inject:COB:HEX@T (a foreign frame, e.g. a wrong-length PDO).
        #[arg(long, value_name = "SPEC")]
        fault: Vec<String>,
        /// Joint law: the PID baseline, or the robust law of eqs. 4.21 and
        /// 4.43 on bounds of the assembly (the drives then also report
        /// their link encoder).
        #[arg(long, value_enum, default_value_t = LawArg::Pid)]
        law: LawArg,
        /// The robust law's compensation term of eq. 4.21: `printed` (Delta f
        /// of 4.15, K10 with a fixed sign) or `saturated[:EPS]` (K10 with the
        /// sign of the link velocity error, the reading that makes 4.20 hold).
        #[arg(long, value_parser = parse_delta_f, default_value = "printed")]
        delta_f: mrr_control::DeltaF,
    },
    /// Reproduce the thesis's experiments in simulation.
    Experiment {
        #[command(subcommand)]
        action: ExperimentAction,
    },
    /// A virtual CAN bus for several processes.
    Bus {
        #[command(subcommand)]
        action: BusAction,
    },
    /// The emulated CiA 402 drive.
    Drive {
        #[command(subcommand)]
        action: DriveAction,
    },
    /// The CANopen controller node.
    Control {
        #[command(subcommand)]
        action: ControlAction,
    },
    /// Write an assembly's URDF.
    Urdf {
        #[command(flatten)]
        assembly: AssemblyArg,
        /// Output file; standard output without it.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
}

/// `--delta-f`: `printed`, or `saturated[:EPS]` (boundary layer in rad/s, 0.05 by default).
pub fn parse_delta_f(v: &str) -> Result<mrr_control::DeltaF, String> {
    match v.split_once(':') {
        None if v == "printed" => Ok(mrr_control::DeltaF::AsPrinted),
        None if v == "saturated" => Ok(mrr_control::DeltaF::Saturated { eps: 0.05 }),
        Some(("saturated", e)) => match e.parse::<f64>() {
            Ok(eps) if eps.is_finite() && eps > 0.0 => Ok(mrr_control::DeltaF::Saturated { eps }),
            _ => Err(format!(
                "`{e}`: the boundary layer must be a positive number of rad/s"
            )),
        },
        _ => Err(format!("`{v}`: printed, saturated or saturated:EPS")),
    }
}

/// `--law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LawArg {
    /// PID on the link angle.
    Pid,
    /// The robust backstepping saturation-type law.
    Robust,
}

#[derive(Debug, Subcommand)]
pub enum ExperimentAction {
    /// Chapter 5: tune PID and the robust law on configuration 1 without
    /// load, run the four scenarios of section 5.2 (tables 5.3-5.6) with
    /// seeded trials (appendix A), sweep the control rate, and simulate the
    /// single joint of section 5.1.
    Thesis {
        /// Control rate of the tuning and the tables, Hz (divides 10 kHz).
        #[arg(long, default_value_t = 1000.0)]
        rate: f64,
        /// Seeded trials per scenario and controller.
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=100))]
        trials: u32,
        /// Seed of the first trial.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Rates of the sweep, Hz (each divides 10 kHz).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "50,100,250,500,1000",
            value_name = "HZ,..."
        )]
        sweep: Vec<f64>,
        /// Write the tables and figures as HTML into this directory.
        #[arg(long, value_name = "DIR")]
        report: Option<std::path::PathBuf>,
        /// The robust law's compensation term of eq. 4.21: `printed` (Delta f
        /// of 4.15, K10 with a fixed sign) or `saturated[:EPS]` (K10 with the
        /// sign of the link velocity error, the reading that makes 4.20 hold).
        #[arg(long, value_parser = parse_delta_f, default_value = "printed")]
        delta_f: mrr_control::DeltaF,
    },
}

#[derive(Debug, Subcommand)]
pub enum BusAction {
    /// Serve socketcand's protocol on a loopback address: relay frames
    /// between clients, each taking its bit time. Prints the bound address.
    Serve {
        /// Address to listen on (port 0: any free port).
        #[arg(long, default_value = "127.0.0.1:29536")]
        listen: std::net::SocketAddr,
        /// Bit rate of the modelled bus, bit/s.
        #[arg(long, default_value_t = 1e6)]
        bitrate: f64,
        /// Allow a non-loopback address.
        #[arg(long)]
        allow_remote: bool,
        /// Stop after this many seconds (default: run until killed).
        #[arg(long)]
        duration: Option<f64>,
    },
}

/// `--bus`: `HOST:PORT` of a socketcand server (`mrr bus serve`), or
/// `socketcan:IFNAME` with the `socketcan` feature on Linux.
const BUS_HELP: &str = "HOST:PORT of a socketcand server (mrr bus serve), or socketcan:IFNAME";

#[derive(Debug, Subcommand)]
pub enum ControlAction {
    /// Boot the drives on a bus (SDO, NMT, CiA 402 enable), then SYNC at
    /// the rate and run one PID per joint from a bounds file (`mrr bounds`),
    /// with the watchdog. Prints what it measured when done.
    Run {
        #[arg(long, value_name = "ADDR", help = BUS_HELP)]
        bus: String,
        /// Bounds file (YAML or JSON) from `mrr bounds`.
        #[arg(long, value_name = "FILE")]
        bounds: PathBuf,
        /// SYNC (control) rate, Hz.
        #[arg(long, default_value_t = 500.0)]
        rate: f64,
        /// Seconds to run.
        #[arg(long, default_value_t = 10.0)]
        duration: f64,
        /// Desired motion of every joint about its start: sine:AMPLITUDE_DEG,PERIOD_S
        /// (default: the bounds file's; never faster than it).
        #[arg(long)]
        trajectory: Option<String>,
        /// Cycles without feedback before a quick stop.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
        watchdog: u32,
        /// Heartbeat consumer timeout, s.
        #[arg(long, default_value_t = 0.35)]
        heartbeat_timeout: f64,
        /// After a reaction, try a fault reset this many seconds later.
        #[arg(long, value_name = "SECONDS")]
        fault_reset: Option<f64>,
        /// How long to wait for each SDO answer at boot before asking again, s.
        #[arg(long, default_value_t = 0.05)]
        sdo_timeout: f64,
        /// Joint law: PID, or the robust law on the file's bounds (the drives
        /// must offer a link encoder in 0x60E4:1).
        #[arg(long, value_enum, default_value_t = LawArg::Pid)]
        law: LawArg,
        /// The robust law's compensation term of eq. 4.21: `printed` (Delta f
        /// of 4.15, K10 with a fixed sign) or `saturated[:EPS]` (K10 with the
        /// sign of the link velocity error, the reading that makes 4.20 hold).
        #[arg(long, value_parser = parse_delta_f, default_value = "printed")]
        delta_f: mrr_control::DeltaF,
    },
}

#[derive(Debug, Subcommand)]
pub enum DriveAction {
    /// Emulate one CiA 402 drive per joint of an assembly, around its
    /// flexible-joint plant in real time, on a bus. Prints what it saw when done.
    Emulate {
        #[arg(long, value_name = "ADDR", help = BUS_HELP)]
        bus: String,
        /// Assembly.
        #[arg(long, short = 'a', value_name = "ID")]
        assembly: String,
        /// Node ids of the joints' drives, in chain order (default 1..n).
        #[arg(long, value_delimiter = ',', value_name = "ID,...")]
        nodes: Option<Vec<u8>>,
        /// Stop after this many seconds (default: run until killed).
        #[arg(long)]
        duration: Option<f64>,
        /// Seed of the plant's sensor noise.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// SYNCs without a fresh command before a drive quick-stops itself.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
        watchdog: u32,
    },
    /// Write the drive's object dictionary as an EDS file (CiA 306).
    Eds {
        /// Node id, 1 to 127.
        #[arg(long, default_value_t = 1)]
        node: u8,
        /// Catalog joint module whose motor rated torque fills 0x6076.
        #[arg(long, default_value = "small")]
        joint: String,
        /// Output file; standard output without it.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
}

#[derive(Debug, Args)]
pub struct ScreenOpts {
    /// Layout to screen.
    #[arg(long, default_value = "thesis")]
    pub layout: String,
    /// Joint-space samples per assembly (Halton sequence within limits).
    #[arg(long, default_value_t = 2048)]
    pub samples: usize,
    /// Task rows of the Jacobian: position, or pose (default: position for
    /// n <= 3 joints, pose otherwise).
    #[arg(long, value_enum)]
    pub task: Option<TaskRows>,
    /// Task points of the catalog to reach, or `none`.
    #[arg(long, default_value = "back-seat")]
    pub task_points: String,
    /// Skip self-collision checks.
    #[arg(long)]
    pub no_collision: bool,
    /// Voxel edge of the workspace volume, m.
    #[arg(long, default_value_t = 0.05)]
    pub voxel: f64,
    /// Inverse condition number below which a sample is near-singular.
    #[arg(long, default_value_t = 0.01)]
    pub near_singular: f64,
    /// Process only the K-th of N index ranges and write JSON lines.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Write a static HTML report to this folder.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TaskRows {
    /// The 3 linear rows.
    Position,
    /// All 6 rows.
    Pose,
}

#[derive(Debug, Subcommand)]
pub enum ScreenSub {
    /// Join the JSON-lines outputs of `--shard` runs into one result.
    Merge {
        /// Shard files, in any order.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

#[derive(Debug, Subcommand)]
pub enum CalibrateAction {
    /// Fit K1 and K3 of tau = K1 theta + K3 theta^3 (columns torque_nm,torsion_rad).
    Stiffness {
        /// The CSV file.
        file: PathBuf,
        /// SVG of the data and the fit (default: the CSV's path with .svg).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// Fit viscous and Coulomb friction in both directions (columns velocity_rad_s,torque_nm).
    Friction {
        /// The CSV file.
        file: PathBuf,
        /// SVG of the data and the fit (default: the CSV's path with .svg).
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// Make synthetic calibration data from a catalog joint, with seeded noise.
    Synth {
        /// Catalog joint module.
        #[arg(long, default_value = "small")]
        joint: String,
        /// Which data.
        #[arg(long, value_enum)]
        kind: CalibrationKind,
        /// Number of points.
        #[arg(long, default_value_t = 61)]
        points: usize,
        /// Largest torsion (rad) or velocity (rad/s).
        #[arg(long)]
        max: Option<f64>,
        /// Noise standard deviation, N m.
        #[arg(long)]
        noise: Option<f64>,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output CSV; standard output without it.
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CalibrationKind {
    /// torque_nm,torsion_rad
    Stiffness,
    /// velocity_rad_s,torque_nm
    Friction,
}

#[derive(Debug, Subcommand)]
pub enum CatalogAction {
    /// Validate every file, layout and named assembly; report every problem.
    Validate,
    /// List modules, layouts, named assemblies and tasks.
    List,
}

#[derive(Debug, Args)]
pub struct AssemblyArg {
    /// A named assembly (puma), an id (thesis:AA-RR-RR) or LAYOUT#INDEX.
    #[arg(long, short = 'a', value_name = "ID")]
    pub assembly: String,
}

#[derive(Debug, Args)]
pub struct JointArgs {
    /// Joint values, comma separated, in radians (degrees with --deg).
    /// A negative first value needs `=`: --q=-0.5,1,0
    #[arg(long, value_name = "Q1,Q2,...", allow_hyphen_values = true)]
    pub q: String,
    /// Read --q in degrees.
    #[arg(long)]
    pub deg: bool,
    /// Accept joint values outside the joint ranges.
    #[arg(long)]
    pub ignore_limits: bool,
}
