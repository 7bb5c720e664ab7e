//! The `<robot>_moveit_config` package beside the robot's: what MoveIt 2
//! (Jazzy) needs to plan for the SRDF's group `arm` and to execute through
//! the robot package's `joint_trajectory_controller`: kinematics, joint
//! limits, OMPL, the controllers MoveIt talks to, a demo launch file and an
//! RViz configuration. The robot package's URDF and SRDF are read from its
//! share directory at launch; nothing is copied.

use super::{File, Package, PackageHardware};
use std::fmt::Write as _;

/// The planning group the SRDF declares.
const GROUP: &str = "arm";

impl Package<'_> {
    /// The MoveIt configuration package's name.
    pub fn moveit_name(&self) -> String {
        format!("{}_moveit_config", self.name())
    }

    /// Every file of the MoveIt configuration package, paths relative to
    /// its root.
    pub(super) fn moveit_files(&self) -> Vec<File> {
        let f = |path: &str, text: String| File {
            path: path.into(),
            text,
        };
        vec![
            f("package.xml", self.moveit_package_xml()),
            f("CMakeLists.txt", self.moveit_cmake()),
            f("config/kinematics.yaml", self.kinematics()),
            f("config/joint_limits.yaml", self.moveit_joint_limits()),
            f("config/ompl_planning.yaml", ompl()),
            f("config/moveit_controllers.yaml", self.moveit_controllers()),
            f("config/moveit.rviz", rviz(&self.fixed_frame())),
            f("launch/demo.launch.py", self.demo_launch()),
        ]
    }

    /// Every ROS package the MoveIt package's launch file imports or
    /// starts, besides the robot package.
    fn moveit_deps() -> [&'static str; 14] {
        [
            "launch",
            "launch_ros",
            "ament_index_python",
            "python3-yaml",
            "robot_state_publisher",
            "controller_manager",
            "joint_state_broadcaster",
            "joint_trajectory_controller",
            "moveit_ros_move_group",
            "moveit_kinematics",
            "moveit_planners_ompl",
            "moveit_simple_controller_manager",
            "moveit_ros_visualization",
            "rviz2",
        ]
    }

    fn moveit_package_xml(&self) -> String {
        let name = self.moveit_name();
        let mut s = self.package_xml_head(
            &name,
            &format!(
                "MoveIt 2 configuration of the modular arm {}: kinematics, joint limits, OMPL, controllers, a demo launch and RViz, written by mrr.",
                self.id
            ),
        );
        let _ = writeln!(s, "  <exec_depend>{}</exec_depend>", self.name());
        for d in Self::moveit_deps() {
            let _ = writeln!(s, "  <exec_depend>{d}</exec_depend>");
        }
        s.push_str(
            "\n  <export>\n    <build_type>ament_cmake</build_type>\n  </export>\n</package>\n",
        );
        s
    }

    fn moveit_cmake(&self) -> String {
        format!(
            "cmake_minimum_required(VERSION 3.8)\nproject({})\n\nfind_package(ament_cmake REQUIRED)\n\ninstall(DIRECTORY config launch DESTINATION share/${{PROJECT_NAME}})\n\nament_package()\n",
            self.moveit_name()
        )
    }

    /// KDL on the group; an arm of fewer than 6 joints solves for the
    /// position only.
    fn kinematics(&self) -> String {
        let mut s = format!(
            "# Kinematics of the group `{GROUP}` for MoveIt, written by mrr.\n{GROUP}:\n  kinematics_solver: kdl_kinematics_plugin/KDLKinematicsPlugin\n  kinematics_solver_search_resolution: 0.005\n  kinematics_solver_timeout: 0.05\n"
        );
        if self.model.dof() < 6 {
            s.push_str("  position_only_ik: true\n");
        }
        s
    }

    /// The robot's limits with MoveIt's scaling factors.
    fn moveit_joint_limits(&self) -> String {
        format!(
            "default_velocity_scaling_factor: 0.1\ndefault_acceleration_scaling_factor: 0.1\n{}",
            self.joint_limits()
        )
    }

    fn moveit_controllers(&self) -> String {
        format!(
            "# The controllers MoveIt executes through: the robot package's\n# joint_trajectory_controller ({}), written by mrr.\nmoveit_controller_manager: moveit_simple_controller_manager/MoveItSimpleControllerManager\nmoveit_simple_controller_manager:\n  controller_names:\n    - joint_trajectory_controller\n  joint_trajectory_controller:\n    type: FollowJointTrajectory\n    action_ns: follow_joint_trajectory\n    default: true\n    joints: {}\ntrajectory_execution:\n  allowed_execution_duration_scaling: 1.2\n  allowed_goal_duration_margin: 0.5\n  allowed_start_tolerance: 0.01\n",
            match self.hardware {
                PackageHardware::Mock => "mock hardware",
                PackageHardware::Canopen(_) => "ros2_canopen drives",
            },
            self.joints()
        )
    }

    /// The root link of the model: RViz's fixed frame.
    fn fixed_frame(&self) -> String {
        self.model
            .parts
            .iter()
            .find(|p| p.parent.is_none())
            .map_or_else(|| "base".to_owned(), |p| p.name.clone())
    }

    fn demo_launch(&self) -> String {
        let robot = self.name();
        let me = self.moveit_name();
        format!(
            r#""""MoveIt 2 demo of {robot}: the robot package's ros2_control (its
hardware as configured there), move_group with OMPL and KDL, and RViz with
the MotionPlanning panel. Written by mrr."""

import os

import yaml
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch_ros.actions import Node


def generate_launch_description():
    robot = get_package_share_directory("{robot}")
    config = get_package_share_directory("{me}")

    def text(*path):
        with open(os.path.join(*path)) as f:
            # Paths of installed files are written as @PACKAGE_SHARE@/...
            return f.read().replace("@PACKAGE_SHARE@", robot)

    def load(name):
        return yaml.safe_load(text(config, "config", name))

    description = {{"robot_description": text(robot, "urdf", "{robot}.urdf")}}
    semantic = {{"robot_description_semantic": text(robot, "srdf", "{robot}.srdf")}}
    kinematics = {{"robot_description_kinematics": load("kinematics.yaml")}}
    limits = {{"robot_description_planning": load("joint_limits.yaml")}}
    planning = {{"planning_pipelines": ["ompl"], "ompl": load("ompl_planning.yaml")}}
    controllers = load("moveit_controllers.yaml")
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
                parameters=[description, os.path.join(robot, "config", "ros2_controllers.yaml")],
                output="screen",
            ),
            spawn("joint_state_broadcaster"),
            spawn("joint_trajectory_controller"),
            Node(
                package="moveit_ros_move_group",
                executable="move_group",
                parameters=[description, semantic, kinematics, limits, planning, controllers],
                output="screen",
            ),
            Node(
                package="rviz2",
                executable="rviz2",
                arguments=["-d", os.path.join(config, "config", "moveit.rviz")],
                parameters=[description, semantic, kinematics, limits, planning],
            ),
        ]
    )
"#
        )
    }
}

/// OMPL for every group, RRTConnect by default (MoveIt 2 Jazzy's keys).
fn ompl() -> String {
    format!(
        "# OMPL planning for MoveIt 2, written by mrr.\nplanning_plugins:\n  - ompl_interface/OMPLPlanner\nrequest_adapters:\n  - default_planning_request_adapters/ResolveConstraintFrames\n  - default_planning_request_adapters/ValidateWorkspaceBounds\n  - default_planning_request_adapters/CheckStartStateBounds\n  - default_planning_request_adapters/CheckStartStateCollision\nresponse_adapters:\n  - default_planning_response_adapters/AddTimeOptimalParameterization\n  - default_planning_response_adapters/ValidateSolution\n  - default_planning_response_adapters/DisplayMotionPath\nstart_state_max_bounds_error: 0.1\nplanner_configs:\n  RRTConnectkConfigDefault:\n    type: geometric::RRTConnect\n    range: 0.0\n  RRTstarkConfigDefault:\n    type: geometric::RRTstar\n    range: 0.0\n{GROUP}:\n  default_planner_config: RRTConnectkConfigDefault\n  planner_configs:\n    - RRTConnectkConfigDefault\n    - RRTstarkConfigDefault\n"
    )
}

/// RViz with the grid, the robot and MoveIt's MotionPlanning display.
fn rviz(fixed_frame: &str) -> String {
    format!(
        "Panels:\n  - Class: rviz_common/Displays\n    Name: Displays\nVisualization Manager:\n  Class: \"\"\n  Displays:\n    - Class: rviz_default_plugins/Grid\n      Name: Grid\n      Enabled: true\n    - Class: moveit_rviz_plugin/MotionPlanning\n      Name: MotionPlanning\n      Enabled: true\n      Move Group Namespace: \"\"\n      Robot Description: robot_description\n      Planning Scene Topic: /monitored_planning_scene\n      Planning Request:\n        Planning Group: {GROUP}\n        Interactive Marker Size: 0\n      Scene Robot:\n        Show Robot Visual: true\n  Global Options:\n    Fixed Frame: {fixed_frame}\n  Tools:\n    - Class: rviz_default_plugins/Interact\n  Views:\n    Current:\n      Class: rviz_default_plugins/Orbit\n      Distance: 3.0\n      Focal Point: {{X: 0.0, Y: 0.0, Z: 0.5}}\n"
    )
}
