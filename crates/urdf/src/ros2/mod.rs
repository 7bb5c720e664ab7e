//! A ROS 2 description package for a model: `package.xml`,
//! `CMakeLists.txt`, the URDF with its `<ros2_control>` block, the SRDF,
//! the controllers and joint limits, a launch file, and for CANopen
//! hardware the bus description with each drive's EDS; beside it a
//! `<name>_moveit_config` package (`moveit.rs`). `request.rs` checks a
//! request before anything is built.
//!
//! File paths that only exist once the package is installed are written as
//! `@PACKAGE_SHARE@/...`; the launch file puts the package's share
//! directory in their place, as ros2_canopen's own `@BUS_CONFIG_PATH@` is
//! put in at build time.

mod moveit;
pub mod request;

pub use request::{BoundsFit, Maintainer, Request, collision_note};

use crate::srdf::DisabledPair;
use crate::{Error, Hardware, Ros2Control};
use mrr_kinematics::Model;
use std::fmt::Write as _;

/// One CiA 402 drive of the bus.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// Its node id.
    pub node: u8,
    /// The name of its EDS file, beside the bus description.
    pub eds_file: String,
    /// Encoder counts per motor revolution (0x608F:1; 0x6064 counts the
    /// motor).
    pub counts_per_rev: u32,
    /// Gear ratio N: the joint turns 1/N of the motor.
    pub ratio: f64,
    /// The motor's rated torque (0x6076), N m: 0x6071 and 0x6077 are per
    /// mille of it, at the motor.
    pub rated_motor_torque: f64,
    /// The trajectory controller's PID gains on the joint, in link torque:
    /// N m/rad, N m/(rad s), N m s/rad.
    pub gains: [f64; 3],
}

/// A CANopen bus of drives, one per joint in chain order.
#[derive(Debug, Clone, PartialEq)]
pub struct Bus {
    /// The SocketCAN interface.
    pub can_interface: String,
    /// The master's node id.
    pub master_node: u8,
    /// Control rate, Hz: the SYNC period and the controller manager's rate.
    pub rate_hz: f64,
    /// Each drive's heartbeat period, ms.
    pub heartbeat_ms: u16,
    /// Heartbeat silence after which the master declares a drive lost, s.
    pub heartbeat_timeout_s: f64,
    /// The drives.
    pub drives: Vec<Drive>,
    /// EDS files: name and text.
    pub eds: Vec<(String, String)>,
}

/// What the package drives.
#[derive(Debug, Clone, PartialEq)]
pub enum PackageHardware {
    /// `mock_components/GenericSystem`.
    Mock,
    /// ros2_canopen drives in cyclic synchronous torque.
    Canopen(Bus),
}

/// A package to write.
#[derive(Debug, Clone)]
pub struct Package<'a> {
    /// The model.
    pub model: &'a Model,
    /// The assembly id it was built from.
    pub id: &'a str,
    /// Its hardware.
    pub hardware: PackageHardware,
    /// The SRDF's disabled collision pairs.
    pub disabled: &'a [DisabledPair],
    /// How the pairs were found, for the SRDF's comment.
    pub collision_note: String,
    /// Each joint's acceleration limit, rad/s^2, where the bounds give one.
    pub acceleration: Option<Vec<f64>>,
    /// The maintainer line of package.xml.
    pub maintainer: Maintainer,
    /// The package's version.
    pub version: String,
}

/// One file of the package: its path inside the package and its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct File {
    /// Path relative to the package's root.
    pub path: String,
    /// Contents.
    pub text: String,
}

/// Where ros2_canopen's build puts the bus files (`generate_dcf(bus)`).
const BUS_DIR: &str = "config/bus";

impl Package<'_> {
    /// The package (and robot) name: [`crate::ros_name`] of the id.
    pub fn name(&self) -> String {
        crate::ros_name(self.id)
    }

    fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        let n = self.model.dof();
        if let Some(a) = &self.acceleration {
            if a.len() != n {
                p.push(format!("{} acceleration limits for {n} joints", a.len()));
            }
            if let Some(x) = a.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                p.push(format!("acceleration limit {x}: must be positive"));
            }
        }
        if let PackageHardware::Canopen(b) = &self.hardware {
            if b.drives.len() != n {
                p.push(format!("{} drives for {n} joints", b.drives.len()));
            }
            if !(b.rate_hz.is_finite() && b.rate_hz > 0.0) {
                p.push(format!("rate {} Hz: must be positive", b.rate_hz));
            }
            if !(b.heartbeat_timeout_s.is_finite()
                && b.heartbeat_timeout_s * 1000.0 > f64::from(b.heartbeat_ms)
                && b.heartbeat_ms > 0)
            {
                p.push(format!(
                    "heartbeat timeout {} s: must be longer than the {} ms heartbeat",
                    b.heartbeat_timeout_s, b.heartbeat_ms
                ));
            }
            let mut ids: Vec<u8> = b.drives.iter().map(|d| d.node).collect();
            ids.push(b.master_node);
            if let Some(bad) = ids.iter().find(|&&i| !(1..=127).contains(&i)) {
                p.push(format!("node id {bad}: must be 1 to 127"));
            }
            ids.sort_unstable();
            if ids.windows(2).any(|w| w[0] == w[1]) {
                p.push("node ids (the drives' and the master's) must differ".into());
            }
            for d in &b.drives {
                if !b.eds.iter().any(|(f, _)| *f == d.eds_file) {
                    p.push(format!("node {}: no EDS `{}`", d.node, d.eds_file));
                }
            }
        }
        p
    }

    /// Every file of both packages, paths relative to the workspace's
    /// `src` folder: the robot package under `<name>/`, the MoveIt
    /// configuration under `<name>_moveit_config/`.
    pub fn files(&self) -> Result<Vec<File>, Error> {
        let (robot, moveit) = (self.name(), self.moveit_name());
        let mut files: Vec<File> = self
            .robot_files()?
            .into_iter()
            .map(|f| File {
                path: format!("{robot}/{}", f.path),
                text: f.text,
            })
            .collect();
        files.extend(self.moveit_files().into_iter().map(|f| File {
            path: format!("{moveit}/{}", f.path),
            text: f.text,
        }));
        Ok(files)
    }

    /// Every file of the robot package, paths relative to its root.
    pub fn robot_files(&self) -> Result<Vec<File>, Error> {
        let name = self.name();
        let problems = self.problems();
        if !problems.is_empty() {
            return Err(Error::Settings {
                robot: name,
                problem: problems.join("; "),
            });
        }
        let hardware = match &self.hardware {
            PackageHardware::Mock => Hardware::Mock,
            PackageHardware::Canopen(b) => Hardware::Canopen {
                bus_config: format!("@PACKAGE_SHARE@/{BUS_DIR}/bus.yml"),
                master_config: format!("@PACKAGE_SHARE@/{BUS_DIR}/master.dcf"),
                can_interface: b.can_interface.clone(),
                master_bin: String::new(),
                devices: self.model.joints.iter().map(|j| j.name.clone()).collect(),
            },
        };
        let rc = Ros2Control {
            name: format!("{name}_system"),
            hardware,
        };
        let mut srdf = crate::srdf::to_string(self.model, &name, self.disabled)?;
        // The comment goes after the declaration.
        if let Some(end) = srdf.find("?>") {
            srdf.insert_str(end + 2, &format!("\n<!-- {} -->", self.collision_note));
        }
        let mut files = vec![
            File {
                path: "package.xml".into(),
                text: self.package_xml(&name),
            },
            File {
                path: "CMakeLists.txt".into(),
                text: self.cmake(&name),
            },
            File {
                path: format!("urdf/{name}.urdf"),
                text: crate::to_string_with(self.model, &name, Some(&rc))?,
            },
            File {
                path: format!("srdf/{name}.srdf"),
                text: srdf,
            },
            File {
                path: "config/ros2_controllers.yaml".into(),
                text: self.controllers(),
            },
            File {
                path: "config/joint_limits.yaml".into(),
                text: self.joint_limits(),
            },
            File {
                path: "launch/control.launch.py".into(),
                text: launch(&name),
            },
        ];
        if let PackageHardware::Canopen(b) = &self.hardware {
            files.push(File {
                path: format!("{BUS_DIR}/bus.yml"),
                text: self.bus_yml(b),
            });
            for (f, text) in &b.eds {
                files.push(File {
                    path: format!("{BUS_DIR}/{f}"),
                    text: text.clone(),
                });
            }
        }
        Ok(files)
    }

    fn package_xml(&self, name: &str) -> String {
        // Everything launch/control.launch.py imports or starts.
        let mut deps = vec![
            "launch",
            "launch_ros",
            "ament_index_python",
            "robot_state_publisher",
            "controller_manager",
            "joint_state_broadcaster",
            "joint_trajectory_controller",
        ];
        let mut build = vec![];
        match self.hardware {
            // mock_components ships in hardware_interface.
            PackageHardware::Mock => deps.push("hardware_interface"),
            PackageHardware::Canopen(_) => {
                build.push("lely_core_libraries");
                deps.extend([
                    "canopen_ros2_control",
                    "canopen_402_driver",
                    "canopen_master_driver",
                ]);
            }
        }
        let mut s = self.package_xml_head(
            name,
            &format!(
                "Description of the modular arm {}: URDF, SRDF and ros2_control configuration, written by mrr.",
                self.id
            ),
        );
        for d in build {
            let _ = writeln!(s, "  <build_depend>{d}</build_depend>");
        }
        for d in deps {
            let _ = writeln!(s, "  <exec_depend>{d}</exec_depend>");
        }
        s.push_str(
            "\n  <export>\n    <build_type>ament_cmake</build_type>\n  </export>\n</package>\n",
        );
        s
    }

    /// package.xml up to its dependencies: name, version, description,
    /// maintainer, license and the build tool.
    fn package_xml_head(&self, name: &str, description: &str) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<?xml-model href=\"http://download.ros.org/schema/package_format3.xsd\" schematypens=\"http://www.w3.org/2001/XMLSchema\"?>\n<package format=\"3\">\n",
        );
        let (who, mail) = (&self.maintainer.name, &self.maintainer.email);
        let _ = writeln!(s, "  <name>{name}</name>");
        let _ = writeln!(s, "  <version>{}</version>", xml_text(&self.version));
        let _ = writeln!(s, "  <description>{}</description>", xml_text(description));
        let _ = writeln!(
            s,
            "  <maintainer email=\"{}\">{}</maintainer>",
            xml_text(mail),
            xml_text(who)
        );
        s.push_str("  <license>MIT OR Apache-2.0</license>\n\n  <buildtool_depend>ament_cmake</buildtool_depend>\n");
        s
    }

    fn cmake(&self, name: &str) -> String {
        let mut s = format!(
            "cmake_minimum_required(VERSION 3.8)\nproject({name})\n\nfind_package(ament_cmake REQUIRED)\n"
        );
        if matches!(self.hardware, PackageHardware::Canopen(_)) {
            s.push_str(
                "# ros2_canopen: the master's DCF from config/bus/bus.yml and the drives'\n# EDS files, installed to share/${PROJECT_NAME}/config/bus.\nfind_package(lely_core_libraries REQUIRED)\ngenerate_dcf(bus)\n",
            );
        }
        s.push_str(
            "\ninstall(DIRECTORY urdf srdf launch DESTINATION share/${PROJECT_NAME})\ninstall(FILES config/ros2_controllers.yaml config/joint_limits.yaml\n  DESTINATION share/${PROJECT_NAME}/config)\n\nament_package()\n",
        );
        s
    }

    fn joints(&self) -> String {
        let names: Vec<&str> = self.model.joints.iter().map(|j| j.name.as_str()).collect();
        format!("[{}]", names.join(", "))
    }

    fn controllers(&self) -> String {
        let (rate, command) = match &self.hardware {
            PackageHardware::Mock => (100.0, "position"),
            PackageHardware::Canopen(b) => (b.rate_hz, "effort"),
        };
        let mut s = format!(
            "# ros2_control controllers for {}, written by mrr.\ncontroller_manager:\n  ros__parameters:\n    update_rate: {}\n    joint_state_broadcaster:\n      type: joint_state_broadcaster/JointStateBroadcaster\n    joint_trajectory_controller:\n      type: joint_trajectory_controller/JointTrajectoryController\n\njoint_trajectory_controller:\n  ros__parameters:\n    joints: {}\n    command_interfaces: [{command}]\n    state_interfaces: [position, velocity]\n    allow_partial_joints_goal: false\n",
            self.name(),
            rate.round().max(1.0) as u64,
            self.joints()
        );
        if let PackageHardware::Canopen(b) = &self.hardware {
            // ros2_canopen hands the effort command to 0x6071 unscaled: per
            // mille of the motor's rated torque, at the motor. A link torque
            // tau needs 1000 tau / (N rated) of it.
            s.push_str(
                "    # Gains on the joint error, in the drives' torque unit (0x6071: per\n    # mille of the motor's rated torque): the link-torque PID of mrr's\n    # bounds file times 1000 / (N x rated motor torque).\n    gains:\n",
            );
            for (j, d) in self.model.joints.iter().zip(&b.drives) {
                let k = 1000.0 / (d.ratio * d.rated_motor_torque);
                let _ = writeln!(
                    s,
                    "      {}: {{p: {:?}, i: {:?}, d: {:?}, i_clamp: {:?}}}",
                    j.name,
                    d.gains[0] * k,
                    d.gains[1] * k,
                    d.gains[2] * k,
                    1000.0
                );
            }
        }
        s
    }

    fn joint_limits(&self) -> String {
        let mut s = format!(
            "# Joint limits for MoveIt, from the mrr catalog{}.\njoint_limits:\n",
            if self.acceleration.is_some() {
                " (acceleration from the bounds file)"
            } else {
                "; no acceleration limits without `mrr ros2 --bounds FILE`\n# (the catalog has none; the bounds file's motion box gives them)"
            }
        );
        for (i, j) in self.model.joints.iter().enumerate() {
            let acc = self.acceleration.as_ref().map(|a| a[i]);
            let _ = writeln!(
                s,
                "  {}:\n    has_position_limits: true\n    min_position: {:?}\n    max_position: {:?}\n    has_velocity_limits: true\n    max_velocity: {:?}\n    has_acceleration_limits: {}\n    max_acceleration: {:?}\n    has_effort_limits: true\n    max_effort: {:?}",
                j.name,
                j.lower,
                j.upper,
                j.velocity,
                acc.is_some(),
                acc.unwrap_or(0.0),
                j.effort
            );
            // ROS parameters are typed: every figure is written as a double
            // ({:?} keeps the ".0").
        }
        s
    }

    fn bus_yml(&self, b: &Bus) -> String {
        let sync_us = (1e6 / b.rate_hz).round() as u64;
        let multiplier = b.heartbeat_timeout_s * 1000.0 / f64::from(b.heartbeat_ms);
        let mut s = format!(
            "# The CANopen bus of {}, for ros2_canopen (written by mrr).\n# SYNC every {sync_us} us (the {} Hz loop); each drive's heartbeat every\n# {} ms, lost after {} s ({multiplier} x the period).\noptions:\n  dcf_path: \"@BUS_CONFIG_PATH@\"\n\nmaster:\n  node_id: {}\n  driver: \"ros2_canopen::MasterDriver\"\n  package: \"canopen_master_driver\"\n  sync_period: {sync_us}\n  heartbeat_multiplier: {multiplier:?}\n",
            self.name(),
            b.rate_hz,
            b.heartbeat_ms,
            b.heartbeat_timeout_s,
            b.master_node,
        );
        let period_ms = (1000.0 / b.rate_hz).round().max(1.0) as u64;
        for (j, d) in self.model.joints.iter().zip(&b.drives) {
            // 0x6064 counts the motor: the joint is 1/N of it.
            let pos = std::f64::consts::TAU / (f64::from(d.counts_per_rev) * d.ratio);
            let eff = d.rated_motor_torque * d.ratio / 1000.0;
            let _ = write!(
                s,
                "\n{}:\n  node_id: {}\n  dcf: \"{}\"\n  driver: \"ros2_canopen::Cia402Driver\"\n  package: \"canopen_402_driver\"\n  period: {period_ms}\n  # cyclic synchronous torque\n  effort_mode: 10\n  heartbeat_producer: {}\n  heartbeat_consumer: true\n  # joint rad per count of 0x6064, rad/s per count/s of 0x606C, N m at the\n  # joint per unit of 0x6077 (per mille of the motor's rated torque)\n  scale_pos_from_dev: {pos:?}\n  scale_pos_to_dev: {:?}\n  scale_vel_from_dev: {pos:?}\n  scale_vel_to_dev: {:?}\n  scale_eff_from_dev: {eff:?}\n  sdo:\n    - {{index: 0x6060, sub_index: 0, value: 10}}\n  rpdo:\n    1:\n      enabled: true\n      cob_id: \"auto\"\n      mapping:\n        - {{index: 0x6040, sub_index: 0}}\n        - {{index: 0x6071, sub_index: 0}}\n  tpdo:\n    1:\n      enabled: true\n      cob_id: \"auto\"\n      transmission: 0x01\n      mapping:\n        - {{index: 0x6041, sub_index: 0}}\n        - {{index: 0x6064, sub_index: 0}}\n        - {{index: 0x6077, sub_index: 0}}\n    2:\n      enabled: true\n      cob_id: \"auto\"\n      transmission: 0x01\n      mapping:\n        - {{index: 0x6061, sub_index: 0}}\n        - {{index: 0x606C, sub_index: 0}}\n",
                j.name,
                d.node,
                d.eds_file,
                b.heartbeat_ms,
                1.0 / pos,
                1.0 / pos,
            );
        }
        s
    }
}

/// Text for an XML element or attribute.
fn xml_text(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

fn launch(name: &str) -> String {
    format!(
        r#""""ros2_control with the {name} description: robot_state_publisher, the
controller manager, the joint state broadcaster and the joint trajectory
controller. Written by mrr."""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch_ros.actions import Node


def generate_launch_description():
    share = get_package_share_directory("{name}")
    with open(os.path.join(share, "urdf", "{name}.urdf")) as f:
        # Paths of installed files are written as @PACKAGE_SHARE@/...
        urdf = f.read().replace("@PACKAGE_SHARE@", share)
    description = {{"robot_description": urdf}}
    controllers = os.path.join(share, "config", "ros2_controllers.yaml")
    spawn = lambda c: Node(
        package="controller_manager",
        executable="spawner",
        arguments=[c, "--controller-manager", "/controller_manager"],
    )
    return LaunchDescription(
        [
            Node(
                package="robot_state_publisher",
                executable="robot_state_publisher",
                parameters=[description],
            ),
            Node(
                package="controller_manager",
                executable="ros2_control_node",
                parameters=[description, controllers],
                output="screen",
            ),
            spawn("joint_state_broadcaster"),
            spawn("joint_trajectory_controller"),
        ]
    )
"#
    )
}
