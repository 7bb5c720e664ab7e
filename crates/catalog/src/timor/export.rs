//! The catalog as a Timor module database: what `mrr catalog export
//! --format timor` writes, for Timor-python (and the CoBRA tools) to load.
//!
//! Timor assembles a serial chain by mating the one free connector of a
//! module with the next module's, so each of our joint modules becomes one
//! Timor module per port choice, `NAME-XY` (X the input port's kind, Y the
//! output's: `large-AR` is the largest joint used through its axial input
//! and its radial output). Each has two bodies, the housing (the stator,
//! with the input port) and the rotor (with the output port), and a
//! revolute joint between them about the module's z axis, the joint frame
//! the module frame; a pivotal output's bracket is a third body, fixed to
//! the rotor, so its mass is carried only where the catalog mounts it. A
//! tube or a flange is one body with its ports. Connectors are our ports:
//! an output port is male, an input port female, the interface is the
//! type and the size is empty, so two connectors mate exactly when our
//! ports do. The base flange gets Timor's `base` connector (`rotX(pi)` at
//! its origin, so the flange frame is the root frame under Timor's
//! identity base placement) and the tool flange an `eef` connector at the
//! tool centre point. Mates differ by `rotX(pi)` in both tools, so a chain
//! at key twist 0 is the same robot in Timor and in mrr.
//!
//! Not exported: key twists other than 0 (Timor's connectors have none)
//! and the catalog's layouts, named assemblies and tasks (Timor's module
//! databases hold modules only). Geometry is our primitive envelopes; a
//! hollow tube is its outer cylinder.

use super::{Body, Connector, Gender, Geometry, GeometryShape, Joint, JointType, Module, ModuleDb};
use crate::error::Source;
use crate::model::{Catalog, Module as CatalogModule, Port, Role, Shape, Side, Solid};
use nalgebra::{Matrix3, Matrix4, Vector3};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The header's author of exported modules.
const AUTHOR: &str = "mrr catalog export";

/// The header's date (Timor requires one, `YYYY-MM-DD`; the catalog has
/// none): fixed, so that one catalog always exports to the same file.
const DATE: &str = "2026-12-24";

/// Timor's module database of `cat` (joint modules once per port choice),
/// named `name`, as if read from `file`.
pub fn from_catalog(cat: &Catalog, name: &str, file: PathBuf) -> ModuleDb {
    let mut modules = Vec::new();
    for m in cat.modules.values() {
        match m.role {
            Role::Joint => {
                for input in m.ports_on(Side::Input) {
                    for output in m.ports_on(Side::Output) {
                        modules.push(joint_module(m, input, output));
                    }
                }
            }
            Role::Tube | Role::Base | Role::Tool => modules.push(rigid_module(m)),
        }
    }
    ModuleDb {
        file,
        name: name.to_owned(),
        ignore_collisions: Some("rigid_via_joint".to_owned()),
        modules,
    }
}

/// The Timor module id of joint module `m` used through `input` and `output`.
pub fn variant_id(m: &CatalogModule, input: &Port, output: &Port) -> String {
    format!("{}-{}{}", m.name, input.kind.letter(), output.kind.letter())
}

fn source(m: &CatalogModule) -> Source {
    m.source.clone()
}

fn header(id: String, m: &CatalogModule) -> Module {
    Module {
        // Timor's names are unique too: the id leads the description.
        name: format!("{id}: {}", m.description),
        id,
        cost: 0.0,
        date: DATE.to_owned(),
        author: vec![AUTHOR.to_owned()],
        email: Vec::new(),
        affiliation: Vec::new(),
        bodies: Vec::new(),
        joints: Vec::new(),
        source: source(m),
    }
}

/// A body of one solid (mass, centre, inertia about the centre in the
/// module's axes, the solid as its collision and visual geometry).
fn body(id: String, solid: &Solid, connectors: Vec<Connector>, src: &Source) -> Body {
    let geometry = vec![Geometry {
        shape: match solid.shape {
            Shape::Cylinder { radius, length } => GeometryShape::Cylinder {
                r: radius,
                z: length,
            },
            Shape::Tube {
                outer_radius,
                length,
                ..
            } => GeometryShape::Cylinder {
                r: outer_radius,
                z: length,
            },
            Shape::Box { size } => GeometryShape::Box {
                x: size.x,
                y: size.y,
                z: size.z,
            },
        },
        pose: translation(&solid.center),
    }];
    Body {
        id,
        mass: solid.mass,
        inertia: solid.shape.inertia(solid.mass),
        r_com: solid.center,
        connectors,
        collision: geometry.clone(),
        visual: geometry,
        source: src.clone(),
    }
}

fn translation(v: &Vector3<f64>) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(v);
    t
}

/// Our port as a connector: male on an output, female on an input.
fn connector(p: &Port, src: &Source) -> Connector {
    Connector {
        id: p.name.clone(),
        pose: p.frame.to_homogeneous(),
        gender: match p.side {
            Side::Output => Gender::Male,
            Side::Input => Gender::Female,
        },
        kind: p.interface.clone(),
        size: Vec::new(),
        source: src.clone(),
    }
}

fn joint_module(m: &CatalogModule, input: &Port, output: &Port) -> Module {
    let id = variant_id(m, input, output);
    let src = source(m);
    let mut t = header(id.clone(), m);
    let spec = m.joint.as_ref().expect("a joint module has its joint data");
    let rotor = m.rotor_solid().expect("a joint module has a rotor");
    t.bodies.push(body(
        format!("{id}_housing"),
        &m.fixed_solid(),
        vec![connector(input, &src)],
        &src,
    ));
    t.bodies.push(body(
        format!("{id}_rotor"),
        &rotor,
        vec![connector(output, &src)],
        &src,
    ));
    // The joint's range is that of the output port carrying the next
    // module, as our model takes it; a full turn where the port has none.
    let (lower, upper) = output
        .range
        .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
    let n = spec.drive.ratio;
    t.joints.push(Joint {
        id: format!("{id}_joint"),
        kind: JointType::Revolute,
        parent: 0,
        child: 1,
        parent_pose: Matrix4::identity(),
        child_pose: Matrix4::identity(),
        lower,
        upper,
        velocity: spec.output.rated_speed,
        acceleration: f64::INFINITY,
        peak_torque: spec.output.peak_torque,
        gear_ratio: n,
        motor_inertia: spec.motor.rotor_inertia + spec.drive.inertia,
        // Link side, as our URDF's friction and damping.
        friction_coulomb: spec.drive.coulomb_friction + n * spec.motor.coulomb_friction,
        friction_viscous: spec.drive.viscous_friction + n * n * spec.motor.viscous_friction,
        source: src.clone(),
    });
    if let Some(b) = output.bracket.as_ref().filter(|b| b.mass > 0.0) {
        t.bodies
            .push(body(format!("{id}_bracket"), b, Vec::new(), &src));
        t.joints.push(Joint::fixed(
            format!("{id}_bracket_mount"),
            1,
            2,
            src.clone(),
        ));
    }
    t
}

/// `rotX(pi)`.
fn flip_x() -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t[(1, 1)] = -1.0;
    t[(2, 2)] = -1.0;
    t
}

fn rigid_module(m: &CatalogModule) -> Module {
    let src = source(m);
    let mut t = header(m.name.clone(), m);
    let mut connectors: Vec<Connector> = m.ports.iter().map(|p| connector(p, &src)).collect();
    match m.role {
        Role::Base => connectors.insert(
            0,
            Connector {
                id: "base".to_owned(),
                pose: flip_x(),
                gender: Gender::Female,
                kind: "base".to_owned(),
                size: Vec::new(),
                source: src.clone(),
            },
        ),
        Role::Tool => connectors.push(Connector {
            id: "tcp".to_owned(),
            pose: translation(&m.tcp.unwrap_or_else(Vector3::zeros)),
            gender: Gender::Male,
            kind: "eef".to_owned(),
            size: Vec::new(),
            source: src.clone(),
        }),
        Role::Joint | Role::Tube => {}
    }
    t.bodies.push(body(
        format!("{}_body", m.name),
        &m.fixed_solid(),
        connectors,
        &src,
    ));
    t
}

/// `db` as Timor writes a `modules.json`: an object with its `modules`,
/// infinite limits as the bare `Infinity` Python's json module reads and
/// writes.
pub fn to_json(db: &ModuleDb) -> String {
    let mut s = String::from("{\n");
    if let Some(ic) = &db.ignore_collisions {
        let _ = writeln!(s, "  \"ignore_collisions\": {},", string(ic));
    }
    s.push_str("  \"modules\": [\n");
    for (k, m) in db.modules.iter().enumerate() {
        s.push_str(&module(m));
        s.push_str(if k + 1 < db.modules.len() {
            ",\n"
        } else {
            "\n"
        });
    }
    s.push_str("  ]\n}\n");
    s
}

fn module(m: &Module) -> String {
    let list = |v: &[String]| {
        let items: Vec<String> = v.iter().map(|x| string(x)).collect();
        format!("[{}]", items.join(", "))
    };
    let header = format!(
        "{{\"ID\": {}, \"name\": {}, \"date\": {}, \"author\": {}, \"email\": {}, \"affiliation\": {}, \"cost\": {}}}",
        string(&m.id),
        string(&m.name),
        string(&m.date),
        list(&m.author),
        list(&m.email),
        list(&m.affiliation),
        number(m.cost)
    );
    let bodies: Vec<String> = m.bodies.iter().map(body_json).collect();
    let joints: Vec<String> = m.joints.iter().map(|j| joint_json(m, j)).collect();
    format!(
        "    {{\"header\": {header},\n     \"bodies\": [\n      {}\n     ],\n     \"joints\": [{}]}}",
        bodies.join(",\n      "),
        if joints.is_empty() {
            String::new()
        } else {
            format!("\n      {}\n     ", joints.join(",\n      "))
        }
    )
}

fn body_json(b: &Body) -> String {
    let connectors: Vec<String> = b
        .connectors
        .iter()
        .map(|c| {
            let size: Vec<String> = c.size.iter().map(|x| number(*x)).collect();
            format!(
                "{{\"ID\": {}, \"pose\": {}, \"gender\": \"{}\", \"type\": {}, \"size\": [{}]}}",
                string(&c.id),
                matrix4(&c.pose),
                match c.gender {
                    Gender::Female => "f",
                    Gender::Male => "m",
                    Gender::Hermaphroditic => "h",
                },
                string(&c.kind),
                size.join(", ")
            )
        })
        .collect();
    format!(
        "{{\"ID\": {}, \"mass\": {}, \"inertia\": {}, \"r_com\": {}, \"connectors\": [{}], \"collision\": [{}], \"visual\": [{}]}}",
        string(&b.id),
        number(b.mass),
        matrix3(&b.inertia),
        vector3(&b.r_com),
        connectors.join(", "),
        geometries(&b.collision),
        geometries(&b.visual)
    )
}

fn geometries(g: &[Geometry]) -> String {
    let items: Vec<String> = g
        .iter()
        .map(|g| {
            let (kind, params) = match &g.shape {
                GeometryShape::Box { x, y, z } => (
                    "box",
                    format!(
                        "{{\"x\": {}, \"y\": {}, \"z\": {}}}",
                        number(*x),
                        number(*y),
                        number(*z)
                    ),
                ),
                GeometryShape::Cylinder { r, z } => (
                    "cylinder",
                    format!("{{\"r\": {}, \"z\": {}}}", number(*r), number(*z)),
                ),
                GeometryShape::Sphere { r } => ("sphere", format!("{{\"r\": {}}}", number(*r))),
                GeometryShape::Mesh { file, scale, .. } => (
                    "mesh",
                    format!(
                        "{{\"file\": {}, \"scale\": [{}, {}, {}]}}",
                        string(&file.to_string_lossy()),
                        number(scale[0]),
                        number(scale[1]),
                        number(scale[2])
                    ),
                ),
            };
            format!(
                "{{\"type\": \"{kind}\", \"parameters\": {params}, \"pose\": {}}}",
                matrix4(&g.pose)
            )
        })
        .collect();
    items.join(", ")
}

fn joint_json(m: &Module, j: &Joint) -> String {
    format!(
        "{{\"ID\": {}, \"parent\": {}, \"child\": {}, \"type\": \"{}\", \"passive\": false, \"poseParent\": {}, \"poseChild\": {}, \
         \"limits\": {{\"positionLower\": {}, \"positionUpper\": {}, \"peakTorque\": {}, \"velocity\": {}, \"acceleration\": {}}}, \
         \"gearRatio\": {}, \"motorInertia\": {}, \"frictionCoulomb\": {}, \"frictionViscous\": {}}}",
        string(&j.id),
        string(&m.bodies[j.parent].id),
        string(&m.bodies[j.child].id),
        j.kind.as_str(),
        matrix4(&j.parent_pose),
        matrix4(&j.child_pose),
        number(j.lower),
        number(j.upper),
        number(j.peak_torque),
        number(j.velocity),
        number(j.acceleration),
        number(j.gear_ratio),
        number(j.motor_inertia),
        number(j.friction_coulomb),
        number(j.friction_viscous)
    )
}

/// A number as JSON takes it, infinities as Python writes them; every
/// digit kept (the shortest text that reads back to the same f64).
fn number(x: f64) -> String {
    if x == f64::INFINITY {
        "Infinity".to_owned()
    } else if x == f64::NEG_INFINITY {
        "-Infinity".to_owned()
    } else if x == 0.0 {
        // No `-0.0`: both read as zero.
        "0.0".to_owned()
    } else {
        format!("{x:?}")
    }
}

fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn vector3(v: &Vector3<f64>) -> String {
    format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z))
}

fn matrix3(m: &Matrix3<f64>) -> String {
    let rows: Vec<String> = (0..3)
        .map(|r| {
            format!(
                "[{}, {}, {}]",
                number(m[(r, 0)]),
                number(m[(r, 1)]),
                number(m[(r, 2)])
            )
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

fn matrix4(m: &Matrix4<f64>) -> String {
    let rows: Vec<String> = (0..4)
        .map(|r| {
            format!(
                "[{}, {}, {}, {}]",
                number(m[(r, 0)]),
                number(m[(r, 1)]),
                number(m[(r, 2)]),
                number(m[(r, 3)])
            )
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What is written reads back, by the reader of Timor's files, as the
    /// database it was written from: every module, body, connector and
    /// joint, every number to the last bit.
    #[test]
    fn the_export_reads_back_as_itself() {
        let cat = crate::embedded().unwrap();
        let file = PathBuf::from("export/modules.json");
        let db = from_catalog(&cat, "export", file.clone());
        let text = to_json(&db);
        let back = super::super::load_text(&file, &text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.modules.len(), db.modules.len());
        for (a, b) in db.modules.iter().zip(&back.modules) {
            assert_eq!(a.id, b.id);
            assert_eq!(a.bodies.len(), b.bodies.len(), "{}", a.id);
            for (x, y) in a.bodies.iter().zip(&b.bodies) {
                assert_eq!((x.mass, x.inertia, x.r_com), (y.mass, y.inertia, y.r_com));
                assert_eq!(x.collision, y.collision, "{}", x.id);
                let strip = |c: &Connector| (c.id.clone(), c.pose, c.gender, c.kind.clone());
                let (cx, cy): (Vec<_>, Vec<_>) = (
                    x.connectors.iter().map(strip).collect(),
                    y.connectors.iter().map(strip).collect(),
                );
                assert_eq!(cx, cy, "{}", x.id);
            }
            for (x, y) in a.joints.iter().zip(&b.joints) {
                assert_eq!(
                    (x.kind, x.parent, x.child, x.lower, x.upper, x.gear_ratio),
                    (y.kind, y.parent, y.child, y.lower, y.upper, y.gear_ratio)
                );
                assert_eq!(
                    (x.motor_inertia, x.friction_coulomb, x.friction_viscous),
                    (y.motor_inertia, y.friction_coulomb, y.friction_viscous)
                );
                assert_eq!((x.velocity, x.acceleration), (y.velocity, y.acceleration));
            }
        }
        // Four port choices of each of the three joints, three tubes and
        // flanges at least, and the bracket only on a radial output.
        for j in ["small", "medium", "large"] {
            for v in ["AA", "AR", "RA", "RR"] {
                let m = db.module(&format!("{j}-{v}")).unwrap();
                let bracket = m.bodies.iter().any(|b| b.id.ends_with("_bracket"));
                assert_eq!(bracket, v.ends_with('R'), "{j}-{v}");
            }
        }
    }

    #[test]
    fn numbers_are_json_and_keep_every_bit() {
        for x in [0.1, 1e-300, -2.5e17, std::f64::consts::PI] {
            assert_eq!(number(x).parse::<f64>().unwrap(), x);
        }
        assert_eq!(number(-0.0), "0.0");
        assert_eq!(number(f64::INFINITY), "Infinity");
        assert_eq!(string("a\"b\\c\n"), "\"a\\\"b\\\\c\\n\"");
    }
}
