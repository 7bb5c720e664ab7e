//! URDF, SRDF and ROS 2 package files of a modular robot's model. The only
//! crate that knows these formats.
//!
//! Every part of the model becomes a link (`base`, `j1_stator`, `j1_rotor`,
//! `j1_bracket`, `l1`, ..., `tool`, `tcp`), with its inertial where it has
//! mass, and one primitive as both visual and collision geometry (tubes as
//! their outer cylinder: URDF has no hollow primitive). Joints between parts
//! are fixed, except stator to rotor: revolute, about the rotor's z axis,
//! with the catalog range as limits, the rated output torque as effort, the
//! rated output speed as velocity and the output-referred friction as
//! `<dynamics>`. An optional `<ros2_control>` block names the hardware.
//!
//! The text is written with quick-xml; urdf-rs reads it back in the tests.
//! (urdf-rs's own writer cannot leave `<limit>` off a fixed joint or
//! `<inertial>` off a massless link, nor carry `<ros2_control>`.)
//!
//! ```
//! let catalog = mrr_catalog::embedded().unwrap();
//! let asm = mrr_assembly::resolve(&catalog, "puma").unwrap();
//! let model = mrr_kinematics::Model::new(&asm).unwrap();
//! let xml = mrr_urdf::to_string(&model, "puma").unwrap();
//! assert!(xml.starts_with("<?xml"));
//! assert!(xml.contains(r#"<joint name="j1" type="revolute">"#));
//! ```

pub mod ros2;
pub mod srdf;

use mrr_kinematics::{Model, PartJoint, Pose, Shape};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesText, Event};
use std::io;

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The XML writer failed.
    #[error("cannot write the {what} of `{robot}`")]
    Write {
        /// Robot name.
        robot: String,
        /// Which file: URDF, SRDF.
        what: &'static str,
        /// The cause.
        #[source]
        source: io::Error,
    },
    /// The package's settings do not fit the model.
    #[error("{robot}: {problem}")]
    Settings {
        /// Robot name.
        robot: String,
        /// What does not fit.
        problem: String,
    },
}

/// The ROS name of an assembly id: lower case, every run of characters
/// other than letters and digits turned into one `_`, no `_` at either
/// end, and `mrr_` in front when it would not start with a letter. When
/// that changed the id, `_` and the 8 hex digits of the id's 32-bit FNV-1a
/// hash follow, so that ids differing only in punctuation (`a:b`, `a,b`)
/// keep distinct names. The result is a valid ROS 2 package name (REP 144)
/// and a valid robot, node and namespace name; the same id always gives
/// the same name.
///
/// ```
/// assert_eq!(mrr_urdf::ros_name("puma"), "puma");
/// assert_eq!(mrr_urdf::ros_name("esi-config1"), "esi_config1_0938564c");
/// ```
pub fn ros_name(id: &str) -> String {
    let mut s = String::with_capacity(id.len() + 12);
    for c in id.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('_') {
            s.push('_');
        }
    }
    let mut s = s.trim_matches('_').to_owned();
    if !s.starts_with(|c: char| c.is_ascii_lowercase()) {
        s.insert_str(0, if s.is_empty() { "mrr" } else { "mrr_" });
    }
    if s != id {
        let hash = id.bytes().fold(0x811c_9dc5_u32, |h, b| {
            (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
        });
        s.push_str(&format!("_{hash:08x}"));
    }
    s
}

/// URDF origin of a pose: xyz and fixed-axis roll, pitch, yaw
/// (R = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn origin(p: &Pose) -> ([f64; 3], [f64; 3]) {
    let (r, pi, y) = rpy(&p.rot);
    (clean3([p.pos.x, p.pos.y, p.pos.z]), clean3([r, pi, y]))
}

/// Roll, pitch, yaw of a rotation matrix, by atan2 throughout: nalgebra's
/// `euler_angles` takes the pitch from an arcsine, which loses half the
/// digits near +-90 deg (1e-8 rad) where modular assemblies often sit.
pub fn rpy(r: &nalgebra::Matrix3<f64>) -> (f64, f64, f64) {
    let cp = r[(0, 0)].hypot(r[(1, 0)]);
    let pitch = (-r[(2, 0)]).atan2(cp);
    if cp > 1e-9 {
        (
            r[(2, 1)].atan2(r[(2, 2)]),
            pitch,
            r[(1, 0)].atan2(r[(0, 0)]),
        )
    } else {
        // Gimbal lock: only roll -+ yaw is defined; put it all in yaw.
        (0.0, pitch, (-r[(0, 1)]).atan2(r[(1, 1)]))
    }
}

/// Round off float noise (|x| < 1e-15 to 0) so that files are stable.
fn clean(x: f64) -> f64 {
    if x.abs() < 1e-15 { 0.0 } else { x }
}

fn clean3(v: [f64; 3]) -> [f64; 3] {
    [clean(v[0]), clean(v[1]), clean(v[2])]
}

/// Three numbers as an attribute value.
fn triple(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn material_for(name: &str) -> &'static str {
    if name.ends_with("_rotor") || name.ends_with("_bracket") {
        "rotor"
    } else if name.ends_with("_stator") {
        "housing"
    } else {
        "link"
    }
}

/// The hardware a `<ros2_control>` block names.
#[derive(Debug, Clone, PartialEq)]
pub enum Hardware {
    /// `mock_components/GenericSystem`: commands mirrored to states.
    Mock,
    /// ros2_canopen's `canopen_ros2_control/RobotSystem`, each joint a CiA
    /// 402 drive in cyclic synchronous torque.
    Canopen {
        /// `bus_config`: the path of the bus description.
        bus_config: String,
        /// `master_config`: the path of the master's DCF.
        master_config: String,
        /// `can_interface_name`.
        can_interface: String,
        /// `master_bin`: the path of the master's concise DCF.
        master_bin: String,
        /// Each joint's device name in the bus description, in chain order.
        devices: Vec<String>,
    },
}

/// A `<ros2_control>` block for a model's revolute joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2Control {
    /// The system's name.
    pub name: String,
    /// Its hardware.
    pub hardware: Hardware,
}

type Xml = Writer<Vec<u8>>;

fn element(w: &mut Xml, name: &str, attrs: &[(&str, &str)]) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().copied())
        .write_empty()
        .map(|_| ())
}

fn param(w: &mut Xml, name: &str, value: &str) -> io::Result<()> {
    w.create_element("param")
        .with_attribute(("name", name))
        .write_text_content(BytesText::new(value))
        .map(|_| ())
}

fn pose(w: &mut Xml, xyz: [f64; 3], rpy: [f64; 3]) -> io::Result<()> {
    element(w, "origin", &[("xyz", &triple(xyz)), ("rpy", &triple(rpy))])
}

fn geometry(w: &mut Xml, s: &Shape) -> io::Result<()> {
    w.create_element("geometry")
        .write_inner_content(|w| match *s {
            Shape::Cylinder { radius, length }
            | Shape::Tube {
                outer_radius: radius,
                length,
                ..
            } => element(
                w,
                "cylinder",
                &[
                    ("radius", &radius.to_string()),
                    ("length", &length.to_string()),
                ],
            ),
            Shape::Box { size } => {
                element(w, "box", &[("size", &triple([size.x, size.y, size.z]))])
            }
        })
        .map(|_| ())
}

fn link(w: &mut Xml, part: &mrr_kinematics::Part) -> io::Result<()> {
    let massless = part.inertial.as_ref().is_none_or(|mp| mp.mass <= 0.0);
    if massless && part.geometry.is_none() {
        // A frame only (the tcp): no zero-mass inertial.
        return element(w, "link", &[("name", &part.name)]);
    }
    let e = w
        .create_element("link")
        .with_attribute(("name", part.name.as_str()));
    e.write_inner_content(|w| {
        if let Some(mp) = part.inertial.as_ref().filter(|mp| mp.mass > 0.0) {
            w.create_element("inertial").write_inner_content(|w| {
                pose(w, clean3([mp.com.x, mp.com.y, mp.com.z]), [0.0; 3])?;
                element(w, "mass", &[("value", &mp.mass.to_string())])?;
                let i = &mp.inertia;
                let f = |r, c| clean(i[(r, c)]).to_string();
                element(
                    w,
                    "inertia",
                    &[
                        ("ixx", &f(0, 0)),
                        ("ixy", &f(0, 1)),
                        ("ixz", &f(0, 2)),
                        ("iyy", &f(1, 1)),
                        ("iyz", &f(1, 2)),
                        ("izz", &f(2, 2)),
                    ],
                )
            })?;
        }
        if let Some(g) = &part.geometry {
            let c = clean3([g.center.x, g.center.y, g.center.z]);
            w.create_element("visual").write_inner_content(|w| {
                pose(w, c, [0.0; 3])?;
                geometry(w, &g.shape)?;
                element(w, "material", &[("name", material_for(&part.name))])
            })?;
            w.create_element("collision").write_inner_content(|w| {
                pose(w, c, [0.0; 3])?;
                geometry(w, &g.shape)
            })?;
        }
        Ok(())
    })
    .map(|_| ())
}

fn ros2_control(w: &mut Xml, model: &Model, rc: &Ros2Control) -> io::Result<()> {
    w.create_element("ros2_control")
        .with_attributes([("name", rc.name.as_str()), ("type", "system")])
        .write_inner_content(|w| {
            w.create_element("hardware")
                .write_inner_content(|w| match &rc.hardware {
                    Hardware::Mock => {
                        w.create_element("plugin")
                            .write_text_content(BytesText::new("mock_components/GenericSystem"))?;
                        Ok(())
                    }
                    Hardware::Canopen {
                        bus_config,
                        master_config,
                        can_interface,
                        master_bin,
                        ..
                    } => {
                        w.create_element("plugin")
                            .write_text_content(BytesText::new(
                                "canopen_ros2_control/RobotSystem",
                            ))?;
                        param(w, "bus_config", bus_config)?;
                        param(w, "master_config", master_config)?;
                        param(w, "can_interface_name", can_interface)?;
                        param(w, "master_bin", master_bin)
                    }
                })?;
            for (i, j) in model.joints.iter().enumerate() {
                w.create_element("joint")
                    .with_attribute(("name", j.name.as_str()))
                    .write_inner_content(|w| {
                        match &rc.hardware {
                            // The mock mirrors a command to the state of the
                            // same name, so a position command moves it; the
                            // effort interface is what the real drives take.
                            Hardware::Mock => {
                                element(w, "command_interface", &[("name", "position")])?;
                                element(w, "command_interface", &[("name", "effort")])?;
                            }
                            Hardware::Canopen { devices, .. } => {
                                param(w, "device_name", &devices[i])?;
                                element(w, "command_interface", &[("name", "effort")])?;
                            }
                        }
                        w.create_element("state_interface")
                            .with_attribute(("name", "position"))
                            .write_inner_content(|w| param(w, "initial_value", "0.0"))?;
                        element(w, "state_interface", &[("name", "velocity")])?;
                        if matches!(rc.hardware, Hardware::Canopen { .. }) {
                            element(w, "state_interface", &[("name", "effort")])?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })
        .map(|_| ())
}

fn write_robot(model: &Model, name: &str, rc: Option<&Ros2Control>) -> io::Result<Vec<u8>> {
    let q0 = vec![0.0; model.dof()];
    let mut frames = vec![Pose::IDENTITY; model.dof()];
    let mut poses = vec![Pose::IDENTITY; model.parts.len()];
    model.part_poses(&q0, &mut frames, &mut poses);
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("utf-8"), None)))?;
    w.create_element("robot")
        .with_attribute(("name", name))
        .write_inner_content(|w| {
            for (n, rgba) in [
                ("housing", "0.75 0.75 0.78 1"),
                ("rotor", "0.25 0.25 0.3 1"),
                ("link", "0.85 0.6 0.2 1"),
            ] {
                w.create_element("material")
                    .with_attribute(("name", n))
                    .write_inner_content(|w| element(w, "color", &[("rgba", rgba)]))?;
            }
            for part in &model.parts {
                link(w, part)?;
            }
            for (k, part) in model.parts.iter().enumerate() {
                let Some(parent) = part.parent else { continue };
                let (xyz, rpy) = origin(&(poses[parent].inverse() * poses[k]));
                let pname = &model.parts[parent].name;
                match part.joint {
                    PartJoint::Revolute(i) => {
                        let j = &model.joints[i];
                        w.create_element("joint")
                            .with_attributes([("name", j.name.as_str()), ("type", "revolute")])
                            .write_inner_content(|w| {
                                pose(w, xyz, rpy)?;
                                element(w, "parent", &[("link", pname)])?;
                                element(w, "child", &[("link", &part.name)])?;
                                element(w, "axis", &[("xyz", "0 0 1")])?;
                                element(
                                    w,
                                    "limit",
                                    &[
                                        ("lower", &j.lower.to_string()),
                                        ("upper", &j.upper.to_string()),
                                        ("effort", &j.effort.to_string()),
                                        ("velocity", &j.velocity.to_string()),
                                    ],
                                )?;
                                element(
                                    w,
                                    "dynamics",
                                    &[
                                        ("damping", &j.damping.to_string()),
                                        ("friction", &j.friction.to_string()),
                                    ],
                                )
                            })?;
                    }
                    _ => {
                        let jname = format!("{pname}_to_{}", part.name);
                        w.create_element("joint")
                            .with_attributes([("name", jname.as_str()), ("type", "fixed")])
                            .write_inner_content(|w| {
                                pose(w, xyz, rpy)?;
                                element(w, "parent", &[("link", pname)])?;
                                element(w, "child", &[("link", &part.name)])
                            })?;
                    }
                }
            }
            if let Some(rc) = rc {
                ros2_control(w, model, rc)?;
            }
            Ok(())
        })?;
    let mut out = w.into_inner();
    out.push(b'\n');
    Ok(out)
}

/// The URDF text of a model, named `name`.
pub fn to_string(model: &Model, name: &str) -> Result<String, Error> {
    to_string_with(model, name, None)
}

/// The URDF text of a model with an optional `<ros2_control>` block.
pub fn to_string_with(
    model: &Model,
    name: &str,
    rc: Option<&Ros2Control>,
) -> Result<String, Error> {
    if let Some(Ros2Control {
        hardware: Hardware::Canopen { devices, .. },
        ..
    }) = rc
        && devices.len() != model.dof()
    {
        return Err(Error::Settings {
            robot: name.to_owned(),
            problem: format!(
                "{} CANopen devices for {} joints",
                devices.len(),
                model.dof()
            ),
        });
    }
    let bytes = write_robot(model, name, rc).map_err(|source| Error::Write {
        robot: name.to_owned(),
        what: "URDF",
        source,
    })?;
    // quick-xml writes only what it was given, which is UTF-8.
    Ok(String::from_utf8(bytes).unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::ros_name;

    fn valid_package_name(s: &str) -> bool {
        // REP 144: lower-case alphanumerics and single `_` separators,
        // starting with a letter.
        s.starts_with(|c: char| c.is_ascii_lowercase())
            && s.chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !s.contains("__")
            && !s.ends_with('_')
    }

    #[test]
    fn ros_names_are_valid_stable_and_distinct() {
        let ids = [
            "puma",
            "esi-config1",
            "thesis:small@in_axial,out_radial:0/large@in_radial,out_axial:90",
            "thesis:small@in_axial,out_radial:0/large@in_radial,out_axial,90",
            "3dof",
            "::",
            "",
            "Already_OK",
        ];
        let names: Vec<String> = ids.iter().map(|i| ros_name(i)).collect();
        for (id, n) in ids.iter().zip(&names) {
            assert!(valid_package_name(n), "{id:?} -> {n:?}");
            assert_eq!(&ros_name(id), n, "stable");
        }
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "distinct: {names:?}");
        assert_eq!(ros_name("puma"), "puma");
        assert!(ros_name("3dof").starts_with("mrr_3dof_"));
    }
}
