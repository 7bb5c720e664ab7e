//! From the raw schema to the typed catalog: unit conversion, range checks
//! and cross references, collecting every problem with its position.

use crate::error::{Diagnostic, Problem, Source};
use crate::locate::Locator;
use crate::model::*;
use crate::raw;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

const MM: f64 = 1e-3;
const RPM: f64 = std::f64::consts::PI / 30.0;

/// Validation context of one file.
pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
    pub loc: &'a Locator,
    pub diags: &'a mut Vec<Diagnostic>,
}

impl Ctx<'_> {
    pub fn at(&self, field: &str) -> Source {
        let pos = self.loc.find(field).unwrap_or_default();
        Source {
            file: self.file.to_path_buf(),
            line: pos.line,
            column: pos.column,
            field: field.to_owned(),
        }
    }

    pub fn err(&mut self, field: &str, problem: Problem) {
        let source = self.at(field);
        self.diags.push(Diagnostic { source, problem });
    }

    fn finite(&mut self, field: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.err(field, Problem::NotFinite { value: v });
            false
        }
    }

    /// `v * scale`, which must be finite, > 0 and plausible.
    fn positive(&mut self, field: &str, v: f64, scale: f64) -> f64 {
        if self.finite(field, v) {
            if v <= 0.0 {
                self.err(field, Problem::NotPositive { value: v });
            } else {
                self.plausible(field, v);
            }
        }
        v * scale
    }

    /// `v * scale`, which must be finite, >= 0 and plausible.
    fn non_negative(&mut self, field: &str, v: f64, scale: f64) -> f64 {
        if self.finite(field, v) {
            if v < 0.0 {
                self.err(field, Problem::Negative { value: v });
            } else {
                self.plausible(field, v);
            }
        }
        v * scale
    }

    /// A value beyond anything a module of a modular arm has is a typo (a
    /// mass of 1e300 kg), refused with the limit for its unit.
    fn plausible(&mut self, field: &str, v: f64) {
        let name = field.rsplit('.').next().unwrap_or(field);
        let name = name.split('[').next().unwrap_or(name);
        if let Some(&(_, max, unit)) = PLAUSIBLE.iter().find(|(suffix, ..)| name.ends_with(suffix))
        {
            if v.abs() > max {
                self.err(
                    field,
                    Problem::Implausible {
                        value: v,
                        max,
                        unit,
                    },
                );
            }
        } else if name == "ratio" && v > 1.0e4 {
            let (max, unit) = (1.0e4, "");
            self.err(
                field,
                Problem::Implausible {
                    value: v,
                    max,
                    unit,
                },
            );
        }
    }

    fn vec3(&mut self, field: &str, v: [f64; 3], scale: f64) -> Vector3<f64> {
        for (i, x) in v.iter().enumerate() {
            let f = format!("{field}[{i}]");
            if self.finite(&f, *x) {
                self.plausible(&f, *x);
            }
        }
        Vector3::from(v) * scale
    }

    fn unit(&mut self, field: &str, v: [f64; 3]) -> Vector3<f64> {
        let u = self.vec3(field, v, 1.0);
        let n = u.norm();
        if !n.is_finite() || (n - 1.0).abs() > 1e-6 {
            self.err(field, Problem::NotUnitVector { value: v });
            return Vector3::z();
        }
        u / n
    }

    fn angle_range(&mut self, field: &str, r: [f64; 2]) -> (f64, f64) {
        let ok =
            self.finite(&format!("{field}[0]"), r[0]) & self.finite(&format!("{field}[1]"), r[1]);
        if ok && r[0] >= r[1] {
            self.err(
                field,
                Problem::EmptyRange {
                    lower: r[0],
                    upper: r[1],
                },
            );
        }
        (r[0].to_radians(), r[1].to_radians())
    }

    fn shape(&mut self, field: &str, s: &raw::Shape) -> Shape {
        match *s {
            raw::Shape::Cylinder {
                diameter_mm,
                length_mm,
            } => Shape::Cylinder {
                radius: self.positive(
                    &format!("{field}.cylinder.diameter_mm"),
                    diameter_mm,
                    MM / 2.0,
                ),
                length: self.positive(&format!("{field}.cylinder.length_mm"), length_mm, MM),
            },
            raw::Shape::Tube {
                outer_diameter_mm,
                wall_mm,
                length_mm,
            } => {
                let outer_radius = self.positive(
                    &format!("{field}.tube.outer_diameter_mm"),
                    outer_diameter_mm,
                    MM / 2.0,
                );
                let wall = self.positive(&format!("{field}.tube.wall_mm"), wall_mm, MM);
                if wall >= outer_radius && outer_radius > 0.0 {
                    self.err(
                        &format!("{field}.tube.wall_mm"),
                        Problem::Structure {
                            message: "tube wall is thicker than the tube's radius".into(),
                        },
                    );
                }
                Shape::Tube {
                    outer_radius,
                    inner_radius: (outer_radius - wall).max(0.0),
                    length: self.positive(&format!("{field}.tube.length_mm"), length_mm, MM),
                }
            }
            raw::Shape::Box { size_mm } => {
                for (i, x) in size_mm.iter().enumerate() {
                    self.positive(&format!("{field}.box.size_mm[{i}]"), *x, MM);
                }
                Shape::Box {
                    size: Vector3::from(size_mm) * MM,
                }
            }
        }
    }

    fn port(&mut self, field: &str, p: &raw::Port, bracket_mass: f64) -> Port {
        let side = match p.side.as_str() {
            "input" => Side::Input,
            "output" => Side::Output,
            other => {
                self.err(
                    &format!("{field}.side"),
                    Problem::InvalidValue {
                        value: other.into(),
                        expected: "`input` or `output`",
                    },
                );
                Side::Input
            }
        };
        let kind = match p.kind.as_str() {
            "axial" => PortKind::Axial,
            "radial" => PortKind::Radial,
            other => {
                self.err(
                    &format!("{field}.kind"),
                    Problem::InvalidValue {
                        value: other.into(),
                        expected: "`axial` or `radial`",
                    },
                );
                PortKind::Axial
            }
        };
        let origin = self.vec3(&format!("{field}.origin_mm"), p.origin_mm, MM);
        let z = self.unit(&format!("{field}.normal"), p.normal);
        let x = self.unit(&format!("{field}.key"), p.key);
        if z.dot(&x).abs() > 1e-6 {
            self.err(&format!("{field}.key"), Problem::NotPerpendicular);
        }
        let frame = frame_from(origin, z, x);
        let mut keyways = Vec::with_capacity(p.keyways_deg.len());
        if p.keyways_deg.is_empty() {
            self.err(
                &format!("{field}.keyways_deg"),
                Problem::WrongLength {
                    expected: 1,
                    found: 0,
                },
            );
        }
        for (i, k) in p.keyways_deg.iter().enumerate() {
            if self.finite(&format!("{field}.keyways_deg[{i}]"), *k) {
                keyways.push(k.rem_euclid(360.0).to_radians());
            }
        }
        let range = p
            .range_deg
            .map(|r| self.angle_range(&format!("{field}.range_deg"), r));
        if side == Side::Input && range.is_some() {
            self.err(
                &format!("{field}.range_deg"),
                Problem::Structure {
                    message: "only output ports carry a joint range".into(),
                },
            );
        }
        let bracket = p.bracket.as_ref().map(|b| {
            let f = format!("{field}.bracket");
            let size = Vector3::new(
                self.positive(&format!("{f}.box_mm[0]"), b.box_mm[0], MM),
                self.positive(&format!("{f}.box_mm[1]"), b.box_mm[1], MM),
                self.positive(&format!("{f}.box_mm[2]"), b.box_mm[2], MM),
            );
            let center = self.vec3(&format!("{f}.center_mm"), b.center_mm, MM);
            if bracket_mass <= 0.0 {
                self.err(
                    &f,
                    Problem::Structure {
                        message: "a bracket needs mass.pivotal_kg above mass.rotational_kg: its mass is their difference".into(),
                    },
                );
            }
            Solid { shape: Shape::Box { size }, center, mass: bracket_mass }
        });
        if bracket.is_some() && side == Side::Input {
            self.err(
                &format!("{field}.bracket"),
                Problem::Structure {
                    message: "brackets sit on output ports".into(),
                },
            );
        }
        Port {
            name: p.name.clone(),
            side,
            kind,
            interface: p.interface.clone(),
            frame,
            keyways,
            range,
            bracket,
            source: self.at(field),
        }
    }

    fn ports(&mut self, field: &str, ports: &[raw::Port], bracket_mass: f64) -> Vec<Port> {
        let mut out: Vec<Port> = Vec::with_capacity(ports.len());
        for (i, p) in ports.iter().enumerate() {
            let f = format!("{field}.ports[{i}]");
            let port = self.port(&f, p, bracket_mass);
            if let Some(first) = out.iter().find(|q| q.name == port.name) {
                let first = first.source.to_string();
                self.err(
                    &format!("{f}.name"),
                    Problem::Duplicate {
                        kind: "port",
                        name: port.name.clone(),
                        first,
                    },
                );
            } else if let Some(first) = out
                .iter()
                .find(|q| q.side == port.side && q.kind == port.kind)
            {
                self.err(
                    &f,
                    Problem::Structure {
                        message: format!(
                            "port `{}` has the same side and kind as port `{}`: a module has at most one port of each",
                            port.name, first.name
                        ),
                    },
                );
            } else {
                out.push(port);
            }
        }
        out
    }

    /// A Stribeck velocity: positive when given; needed with an excess;
    /// 1 rad/s (unused) when there is no excess.
    fn stribeck_velocity(&mut self, section: &str, excess: f64, v: Option<f64>) -> f64 {
        let field = format!("{section}.stribeck_velocity_rad_s");
        match v {
            Some(v) => self.positive(&field, v, 1.0),
            None if excess > 0.0 => {
                self.err(
                    &field,
                    Problem::Structure {
                        message: "a Stribeck excess needs its velocity".into(),
                    },
                );
                1.0
            }
            None => 1.0,
        }
    }

    pub fn joint(&mut self, name: &str, j: &raw::Joint) -> Module {
        let f = format!("joints.{name}");
        let m = &j.motor;
        let mf = format!("{f}.motor");
        let motor = Motor {
            model: m.model.clone(),
            rated_torque: self.positive(&format!("{mf}.rated_torque_nm"), m.rated_torque_nm, 1.0),
            rated_speed: self.positive(&format!("{mf}.rated_speed_rpm"), m.rated_speed_rpm, RPM),
            rated_power: self.positive(&format!("{mf}.rated_power_w"), m.rated_power_w, 1.0),
            peak_torque: self.positive(&format!("{mf}.peak_torque_nm"), m.peak_torque_nm, 1.0),
            rotor_inertia: self.positive(
                &format!("{mf}.rotor_inertia_kgm2"),
                m.rotor_inertia_kgm2,
                1.0,
            ),
            viscous_friction: self.non_negative(
                &format!("{mf}.viscous_friction_nms"),
                m.viscous_friction_nms,
                1.0,
            ),
            coulomb_friction: self.non_negative(
                &format!("{mf}.coulomb_friction_nm"),
                m.coulomb_friction_nm,
                1.0,
            ),
            stribeck_friction: self.non_negative(
                &format!("{mf}.stribeck_friction_nm"),
                m.stribeck_friction_nm,
                1.0,
            ),
            stribeck_velocity: self.stribeck_velocity(
                &mf,
                m.stribeck_friction_nm,
                m.stribeck_velocity_rad_s,
            ),
        };
        if motor.peak_torque < motor.rated_torque {
            self.err(
                &format!("{mf}.peak_torque_nm"),
                Problem::Structure {
                    message: "peak torque is below rated torque".into(),
                },
            );
        }
        let d = &j.harmonic_drive;
        let df = format!("{f}.harmonic_drive");
        let drive = HarmonicDrive {
            model: d.model.clone(),
            ratio: self.positive(&format!("{df}.ratio"), d.ratio, 1.0),
            max_input_speed: self.positive(
                &format!("{df}.max_input_speed_rpm"),
                d.max_input_speed_rpm,
                RPM,
            ),
            rated_torque: self.positive(&format!("{df}.rated_torque_nm"), d.rated_torque_nm, 1.0),
            inertia: self.positive(&format!("{df}.inertia_kgm2"), d.inertia_kgm2, 1.0),
            k1: self.positive(
                &format!("{df}.stiffness_k1_nm_per_rad"),
                d.stiffness_k1_nm_per_rad,
                1.0,
            ),
            k3: self.non_negative(
                &format!("{df}.stiffness_k3_nm_per_rad3"),
                d.stiffness_k3_nm_per_rad3,
                1.0,
            ),
            viscous_friction: self.non_negative(
                &format!("{df}.viscous_friction_nms"),
                d.viscous_friction_nms,
                1.0,
            ),
            coulomb_friction: self.non_negative(
                &format!("{df}.coulomb_friction_nm"),
                d.coulomb_friction_nm,
                1.0,
            ),
            stribeck_friction: self.non_negative(
                &format!("{df}.stribeck_friction_nm"),
                d.stribeck_friction_nm,
                1.0,
            ),
            stribeck_velocity: self.stribeck_velocity(
                &df,
                d.stribeck_friction_nm,
                d.stribeck_velocity_rad_s,
            ),
        };
        let bearing = j.bearing.as_ref().map(|b| {
            let bf = format!("{f}.bearing");
            Bearing {
                model: b.model.clone(),
                bore: self.positive(&format!("{bf}.bore_mm"), b.bore_mm, MM),
                outside_diameter: self.positive(
                    &format!("{bf}.outside_diameter_mm"),
                    b.outside_diameter_mm,
                    MM,
                ),
                static_radial_load_kg: self.positive(
                    &format!("{bf}.static_radial_load_kg"),
                    b.static_radial_load_kg,
                    1.0,
                ),
                dynamic_radial_load_kg: self.positive(
                    &format!("{bf}.dynamic_radial_load_kg"),
                    b.dynamic_radial_load_kg,
                    1.0,
                ),
                mass: self.positive(&format!("{bf}.mass_kg"), b.mass_kg, 1.0),
            }
        });
        let driver = j.driver.as_ref().map(|d| Driver {
            power_input_vac: d.power_input_vac.clone(),
            control_modes: d.control_modes.clone(),
            feedback: d.feedback.clone(),
        });
        let o = &j.output;
        let of = format!("{f}.output");
        let output = Output {
            rated_power: self.positive(&format!("{of}.rated_power_w"), o.rated_power_w, 1.0),
            rated_speed: self.positive(&format!("{of}.rated_speed_rpm"), o.rated_speed_rpm, RPM),
            rated_torque: self.positive(&format!("{of}.rated_torque_nm"), o.rated_torque_nm, 1.0),
            peak_torque: self.positive(&format!("{of}.peak_torque_nm"), o.peak_torque_nm, 1.0),
        };
        let ms = &j.mass;
        let massf = format!("{f}.mass");
        let mass_rotational = ms
            .rotational_kg
            .map(|v| self.positive(&format!("{massf}.rotational_kg"), v, 1.0));
        let mass_pivotal = ms
            .pivotal_kg
            .map(|v| self.positive(&format!("{massf}.pivotal_kg"), v, 1.0));
        let rotor_mass = self.positive(&format!("{massf}.rotor_kg"), ms.rotor_kg, 1.0);
        if mass_rotational.is_none() && mass_pivotal.is_none() {
            self.err(
                &massf,
                Problem::Structure {
                    message: "give rotational_kg, pivotal_kg or both".into(),
                },
            );
        }
        if let (Some(r), Some(p)) = (mass_rotational, mass_pivotal)
            && p < r
        {
            self.err(
                &format!("{massf}.pivotal_kg"),
                Problem::Structure {
                    message: "pivotal mass is below rotational mass".into(),
                },
            );
        }
        let base = mass_rotational.or(mass_pivotal).unwrap_or(0.0);
        if rotor_mass >= base && base > 0.0 {
            self.err(
                &format!("{massf}.rotor_kg"),
                Problem::Structure {
                    message: "rotor mass must be below the module mass".into(),
                },
            );
        }
        let envelope = self.shape(&format!("{f}.housing"), &j.housing);
        if matches!(envelope, Shape::Tube { .. }) {
            self.err(
                &format!("{f}.housing"),
                Problem::Structure {
                    message: "a joint housing is a cylinder or a box".into(),
                },
            );
        }
        let rotor_length = self.positive(&format!("{f}.rotor_length_mm"), j.rotor_length_mm, MM);
        if rotor_length >= envelope.length() {
            self.err(
                &format!("{f}.rotor_length_mm"),
                Problem::Structure {
                    message: "rotor is longer than the housing".into(),
                },
            );
        }
        let bracket_mass = match (mass_rotational, mass_pivotal) {
            (Some(r), Some(p)) => p - r,
            _ => 0.0,
        };
        let ports = self.ports(&f, &j.ports, bracket_mass);
        for side in [Side::Input, Side::Output] {
            if !ports.iter().any(|p| p.side == side) {
                self.err(
                    &format!("{f}.ports"),
                    Problem::Structure {
                        message: format!("a joint needs at least one {side:?} port").to_lowercase(),
                    },
                );
            }
        }
        for (i, p) in ports.iter().enumerate() {
            if p.side == Side::Output && p.range.is_none() {
                self.err(
                    &format!("{f}.ports[{i}]"),
                    Problem::Structure {
                        message: "a joint's output port needs range_deg".into(),
                    },
                );
            }
        }
        Module {
            name: name.to_owned(),
            family: j.family.clone().unwrap_or_else(|| "mrr".into()),
            description: j.description.clone(),
            role: Role::Joint,
            envelope,
            mass: base,
            joint: Some(JointSpec {
                motor,
                drive,
                bearing,
                driver,
                output,
                mass_rotational,
                mass_pivotal,
                rotor_mass,
                rotor_length,
            }),
            tcp: None,
            ports,
            source: self.at(&f),
        }
    }

    pub fn link(&mut self, name: &str, l: &raw::Link) -> Module {
        let f = format!("links.{name}");
        let role = match l.role.as_str() {
            "tube" => Role::Tube,
            "base" => Role::Base,
            "tool" => Role::Tool,
            other => {
                self.err(
                    &format!("{f}.role"),
                    Problem::InvalidValue {
                        value: other.into(),
                        expected: "`tube`, `base` or `tool`",
                    },
                );
                Role::Tube
            }
        };
        let mass = self.positive(&format!("{f}.mass_kg"), l.mass_kg, 1.0);
        let envelope = self.shape(&format!("{f}.shape"), &l.shape);
        let ports = self.ports(&f, &l.ports, 0.0);
        let tcp = l.tcp_mm.map(|t| self.vec3(&format!("{f}.tcp_mm"), t, MM));
        let (ins, outs) = (
            ports.iter().filter(|p| p.side == Side::Input).count(),
            ports.iter().filter(|p| p.side == Side::Output).count(),
        );
        let (want_in, want_out, what) = match role {
            Role::Tube => (1, 1, "a tube has one input and one output port"),
            Role::Base => (0, 1, "a base flange has one output port and no input"),
            Role::Tool | Role::Joint => (1, 0, "a tool flange has one input port and no output"),
        };
        if (ins, outs) != (want_in, want_out) {
            self.err(
                &format!("{f}.ports"),
                Problem::Structure {
                    message: what.into(),
                },
            );
        }
        if role == Role::Tool && tcp.is_none() {
            self.err(
                &f,
                Problem::Structure {
                    message: "a tool flange needs tcp_mm".into(),
                },
            );
        }
        if role != Role::Tool && tcp.is_some() {
            self.err(
                &format!("{f}.tcp_mm"),
                Problem::Structure {
                    message: "only tool flanges carry tcp_mm".into(),
                },
            );
        }
        for (i, p) in ports.iter().enumerate() {
            if p.range.is_some() || p.bracket.is_some() {
                self.err(
                    &format!("{f}.ports[{i}]"),
                    Problem::Structure {
                        message: "links carry no joint range or bracket".into(),
                    },
                );
            }
        }
        Module {
            name: name.to_owned(),
            family: l.family.clone().unwrap_or_else(|| "mrr".into()),
            description: l.description.clone(),
            role,
            envelope,
            mass,
            joint: None,
            tcp,
            ports,
            source: self.at(&f),
        }
    }

    pub fn layout(&mut self, name: &str, l: &raw::Layout) -> Layout {
        let f = format!("layouts.{name}");
        let rule = self.sequence_rule(&f, l);
        if l.sequence.is_empty() && rule.is_none() && l.joints.is_none() {
            self.err(&format!("{f}.sequence"), Problem::EmptyLayout);
        }
        let elements = l
            .sequence
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let ef = format!("{f}.sequence[{i}]");
                let twist = self.twist(&format!("{ef}.twist_deg"), e.twist_deg);
                Element {
                    module: e.module.clone(),
                    twist,
                    source: self.at(&format!("{ef}.module")),
                }
            })
            .collect();
        Layout {
            name: name.to_owned(),
            description: l.description.clone(),
            elements,
            rule,
            source: self.at(&f),
        }
    }

    /// The sequence rule of a layout that gives `joints` (with `base`,
    /// `tool` and optional `tubes`), every missing or misplaced field
    /// reported; `None` for a fixed sequence.
    fn sequence_rule(&mut self, f: &str, l: &raw::Layout) -> Option<SequenceRule> {
        /// The most joints a rule may choose: 3 sizes give 3^12 x 4^12
        /// (8.9e12) assemblies, past any run, still well inside 64 bits.
        const MAX_JOINTS: usize = 12;
        let rule_fields =
            l.joints.is_some() || l.base.is_some() || l.tool.is_some() || !l.tubes.is_empty();
        if !rule_fields {
            return None;
        }
        if !l.sequence.is_empty() {
            self.err(
                &format!("{f}.sequence"),
                Problem::Structure {
                    message: "a layout gives either a fixed `sequence`, or `base`, `joints` (count and from), `tubes` and `tool`, not both".into(),
                },
            );
            return None;
        }
        let mut missing = |name: &str| {
            self.err(
                f,
                Problem::Parse {
                    message: format!("missing field `{name}` (a layout that chooses its joints names its base flange, joints and tool flange)"),
                },
            )
        };
        let (Some(base), Some(joints), Some(tool)) = (&l.base, &l.joints, &l.tool) else {
            for (given, name) in [
                (l.base.is_some(), "base"),
                (l.joints.is_some(), "joints"),
                (l.tool.is_some(), "tool"),
            ] {
                if !given {
                    missing(name);
                }
            }
            return None;
        };
        if joints.count == 0 || joints.count > MAX_JOINTS {
            self.err(
                &format!("{f}.joints.count"),
                Problem::Structure {
                    message: format!("{}: a rule chooses 1 to {MAX_JOINTS} joints", joints.count),
                },
            );
        }
        if joints.from.is_empty() {
            self.err(
                &format!("{f}.joints.from"),
                Problem::Structure {
                    message: "names no joint module to choose from".into(),
                },
            );
        }
        let element = |c: &Self, module: &str, field: String| Element {
            module: module.to_owned(),
            twist: 0.0,
            source: c.at(&field),
        };
        let list = |c: &Self, names: &[String], field: &str| -> Vec<Element> {
            names
                .iter()
                .enumerate()
                .map(|(i, m)| element(c, m, format!("{f}.{field}[{i}]")))
                .collect()
        };
        Some(SequenceRule {
            base: element(self, base, format!("{f}.base")),
            count: joints.count,
            joints: list(self, &joints.from, "joints.from"),
            tubes: list(self, &l.tubes, "tubes"),
            tool: element(self, tool, format!("{f}.tool")),
            source: self.at(&format!("{f}.joints")),
        })
    }

    fn twist(&mut self, field: &str, deg: f64) -> f64 {
        self.finite(field, deg);
        deg.to_radians()
    }

    pub fn assembly(&mut self, name: &str, a: &raw::Assembly) -> Option<AssemblyDef> {
        let f = format!("assemblies.{name}");
        let form = match (&a.layout, &a.instances) {
            (Some(layout), None) => {
                if a.mates.is_some() {
                    self.err(&format!("{f}.mates"), Problem::Structure { message: "mates belong to graph-form assemblies (instances + mates), not to layout-form ones".into() });
                }
                let Some(ports) = &a.ports else {
                    self.err(
                        &f,
                        Problem::Parse {
                            message: "missing field `ports`".into(),
                        },
                    );
                    return None;
                };
                let mut choices = Vec::with_capacity(ports.len());
                for (i, p) in ports.iter().enumerate() {
                    let pf = format!("{f}.ports[{i}]");
                    let mut cs = p.chars();
                    let parsed = match (cs.next(), cs.next(), cs.next()) {
                        (Some(a), Some(b), None) => {
                            PortKind::from_letter(a).zip(PortKind::from_letter(b))
                        }
                        _ => None,
                    };
                    match parsed {
                        Some((input, output)) => choices.push(PortChoice {
                            input,
                            output,
                            source: self.at(&pf),
                        }),
                        None => self.err(
                            &pf,
                            Problem::InvalidValue {
                                value: p.clone(),
                                expected: "an input/output pair of port kinds: AA, AR, RA or RR",
                            },
                        ),
                    }
                }
                let twists = a.twists_deg.as_ref().map(|t| {
                    t.iter()
                        .enumerate()
                        .map(|(i, d)| self.twist(&format!("{f}.twists_deg[{i}]"), *d))
                        .collect()
                });
                let ranges = a.ranges_deg.as_ref().map(|r| {
                    // Against the ports as written, so a bad port entry
                    // does not also make a count error here.
                    if r.len() != ports.len() {
                        self.err(
                            &format!("{f}.ranges_deg"),
                            Problem::Structure {
                                message: format!(
                                    "{} ranges for {} joints: one per joint",
                                    r.len(),
                                    ports.len()
                                ),
                            },
                        );
                    }
                    r.iter()
                        .enumerate()
                        .map(|(i, x)| self.angle_range(&format!("{f}.ranges_deg[{i}]"), *x))
                        .collect()
                });
                AssemblyForm::Layout {
                    layout: layout.clone(),
                    ports: choices,
                    twists,
                    ranges,
                }
            }
            (None, Some(instances)) => {
                if a.ports.is_some() || a.twists_deg.is_some() || a.ranges_deg.is_some() {
                    self.err(
                        &f,
                        Problem::Structure {
                            message:
                                "ports, twists_deg and ranges_deg belong to layout-form assemblies"
                                    .into(),
                        },
                    );
                }
                let insts = instances
                    .iter()
                    .map(|(n, m)| Instance {
                        name: n.clone(),
                        module: m.clone(),
                        source: self.at(&format!("{f}.instances.{n}")),
                    })
                    .collect();
                let mut mates = Vec::new();
                for (i, m) in a.mates.iter().flatten().enumerate() {
                    let mf = format!("{f}.mates[{i}]");
                    let parent = self.port_ref(&format!("{mf}.parent"), &m.parent);
                    let child = self.port_ref(&format!("{mf}.child"), &m.child);
                    let twist = self.twist(&format!("{mf}.twist_deg"), m.twist_deg);
                    if let (Some(parent), Some(child)) = (parent, child) {
                        mates.push(MateDef {
                            parent,
                            child,
                            twist,
                            source: self.at(&mf),
                        });
                    }
                }
                AssemblyForm::Graph {
                    instances: insts,
                    mates,
                }
            }
            _ => {
                self.err(&f, Problem::Structure { message: "an assembly gives either `layout` and `ports`, or `instances` and `mates`".into() });
                return None;
            }
        };
        Some(AssemblyDef {
            name: name.to_owned(),
            description: a.description.clone(),
            form,
            source: self.at(&f),
        })
    }

    fn port_ref(&mut self, field: &str, s: &str) -> Option<(String, String)> {
        match s.split_once('.') {
            Some((i, p)) if !i.is_empty() && !p.is_empty() => Some((i.to_owned(), p.to_owned())),
            _ => {
                self.err(
                    field,
                    Problem::InvalidValue {
                        value: s.into(),
                        expected: "INSTANCE.PORT",
                    },
                );
                None
            }
        }
    }

    pub fn task(&mut self, name: &str, t: &raw::Task) -> Task {
        let f = format!("tasks.{name}");
        if t.points.is_empty() {
            self.err(
                &format!("{f}.points"),
                Problem::WrongLength {
                    expected: 1,
                    found: 0,
                },
            );
        }
        let points = t
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let g = format!("{f}.points[{i}]");
                let tolerance = p
                    .tolerance
                    .as_ref()
                    .map_or(Tolerance::DEFAULT, |t| Tolerance {
                        position: self.positive(
                            &format!("{g}.tolerance.position_mm"),
                            t.position_mm,
                            MM,
                        ),
                        angle: t.angle_deg.map_or(Tolerance::DEFAULT.angle, |a| {
                            self.positive(&format!("{g}.tolerance.angle_deg"), a, 1.0)
                                .to_radians()
                        }),
                    });
                TaskPoint {
                    name: p.name.clone(),
                    position: self.vec3(&format!("{g}.position_mm"), p.position_mm, MM),
                    axis: p.axis.map(|a| self.unit(&format!("{g}.axis"), a)),
                    tolerance,
                }
            })
            .collect();
        let payload_kg = t
            .payload_kg
            .map(|kg| self.non_negative(&format!("{f}.payload_kg"), kg, 1.0));
        self.unique_names(
            &format!("{f}.bases"),
            "base",
            t.bases.iter().map(|b| &b.name),
        );
        let bases = t
            .bases
            .iter()
            .enumerate()
            .map(|(i, b)| TaskBase {
                name: b.name.clone(),
                pose: self.pose_mm_deg(&format!("{f}.bases[{i}]"), b.position_mm, b.rpy_deg),
            })
            .collect();
        self.unique_names(
            &format!("{f}.obstacles"),
            "obstacle",
            t.obstacles.iter().map(|o| &o.name),
        );
        let obstacles = t
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let g = format!("{f}.obstacles[{i}]");
                TaskObstacle {
                    name: o.name.clone(),
                    shape: self.shape(&format!("{g}.shape"), &o.shape),
                    pose: self.pose_mm_deg(&g, o.position_mm, o.rpy_deg),
                }
            })
            .collect();
        Task {
            name: name.to_owned(),
            description: t.description.clone(),
            payload_kg,
            bases,
            obstacles,
            points,
        }
    }

    /// Reports each entry of list `{list}` whose name an earlier entry has.
    fn unique_names<'a>(
        &mut self,
        list: &str,
        kind: &'static str,
        names: impl Iterator<Item = &'a String>,
    ) {
        let mut seen: Vec<&str> = Vec::new();
        for (i, name) in names.enumerate() {
            if let Some(first) = seen.iter().position(|n| n == name) {
                self.err(
                    &format!("{list}[{i}].name"),
                    Problem::Duplicate {
                        kind,
                        name: name.clone(),
                        first: format!("{list}[{first}]"),
                    },
                );
            }
            seen.push(name);
        }
    }

    /// A frame from `{g}.position_mm` and `{g}.rpy_deg` (URDF's roll, pitch,
    /// yaw: R = Rz(yaw) Ry(pitch) Rx(roll)).
    fn pose_mm_deg(&mut self, g: &str, position_mm: [f64; 3], rpy_deg: [f64; 3]) -> Isometry3<f64> {
        let pos = self.vec3(&format!("{g}.position_mm"), position_mm, MM);
        let rpy = self.vec3(&format!("{g}.rpy_deg"), rpy_deg, 1.0_f64.to_radians());
        Isometry3::from_parts(
            nalgebra::Translation3::from(pos),
            nalgebra::UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
        )
    }
}

/// A frame with origin `o`, z axis `z` and x axis `x` (made orthogonal to z).
pub fn frame_from(o: Vector3<f64>, z: Vector3<f64>, x: Vector3<f64>) -> Isometry3<f64> {
    let x = (x - z * z.dot(&x))
        .try_normalize(1e-12)
        .unwrap_or_else(|| z.cross(&Vector3::x()).normalize());
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(
        Translation3::from(o),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// A diagnostic at `source`, its field replaced by `field` when given.
fn push(diags: &mut Vec<Diagnostic>, source: &Source, field: Option<&str>, problem: Problem) {
    let mut source = source.clone();
    if let Some(f) = field {
        source.field = f.to_owned();
    }
    diags.push(Diagnostic { source, problem });
}

/// The largest plausible value by field-name unit: ten times anything a
/// module of a modular arm plausibly has (the thesis's largest joint is
/// 8.6 kg, 196 N m, 3.3e4 N m/rad, a metre long).
const PLAUSIBLE: [(&str, f64, &str); 10] = [
    // Bearing load ratings are in kg-force, far above any mass.
    ("_load_kg", 1.0e5, "kg"),
    ("_kg", 1.0e3, "kg"),
    ("_mm", 1.0e4, "mm"),
    ("_nm", 1.0e5, "N m"),
    ("_nms", 1.0e4, "N m s/rad"),
    ("_nm_per_rad", 1.0e8, "N m/rad"),
    ("_nm_per_rad3", 1.0e12, "N m/rad^3"),
    ("_rpm", 1.0e5, "rpm"),
    ("_kgm2", 1.0e2, "kg m^2"),
    ("_deg", 1.0e4, "deg"),
];

/// Names declared in catalog files that could not be read.
#[derive(Debug, Default)]
pub(crate) struct Unread {
    interfaces: BTreeSet<String>,
    modules: BTreeSet<String>,
    layouts: BTreeSet<String>,
}

impl Unread {
    /// Every name `loc`'s file declares.
    pub(crate) fn add(&mut self, loc: &Locator) {
        self.interfaces.extend(loc.keys_of("interfaces"));
        self.modules.extend(loc.keys_of("joints"));
        self.modules.extend(loc.keys_of("links"));
        self.layouts.extend(loc.keys_of("layouts"));
    }

    /// Whether `p` only repeats that a name of an unread file is missing.
    fn follows_on(&self, p: &Problem) -> bool {
        match p {
            Problem::UnknownInterface { name } => self.interfaces.contains(name),
            Problem::UnknownModule { name } => self.modules.contains(name),
            Problem::UnknownLayout { name } => self.layouts.contains(name),
            _ => false,
        }
    }
}

/// Cross-reference checks over the merged catalog: interfaces, layouts,
/// named assemblies. A reference to a name that an unreadable file
/// declares is not reported again: that file's error is the problem.
pub(crate) fn cross_check(cat: &Catalog, unread: &Unread, diags: &mut Vec<Diagnostic>) {
    let mut found = Vec::new();
    cross_check_all(cat, &mut found);
    diags.extend(found.into_iter().filter(|d| !unread.follows_on(&d.problem)));
}

fn cross_check_all(cat: &Catalog, diags: &mut Vec<Diagnostic>) {
    check_interfaces(cat, diags);
    for l in cat.layouts.values() {
        check_layout(cat, l, diags);
    }
    for a in cat.assemblies.values() {
        match &a.form {
            AssemblyForm::Layout {
                layout,
                ports,
                twists,
                ..
            } => check_layout_assembly(cat, a, (layout, ports, twists.as_deref()), diags),
            AssemblyForm::Graph { instances, mates } => {
                check_graph_assembly(cat, instances, mates, diags);
            }
        }
    }
}

/// Interfaces: declared, and each fits a port of the other side somewhere.
fn check_interfaces(cat: &Catalog, diags: &mut Vec<Diagnostic>) {
    let mut by_side: BTreeMap<(Side, &str), usize> = BTreeMap::new();
    for m in cat.modules.values() {
        for p in &m.ports {
            *by_side.entry((p.side, p.interface.as_str())).or_default() += 1;
        }
    }
    for m in cat.modules.values() {
        for p in &m.ports {
            if !cat.interfaces.contains_key(&p.interface) {
                push(
                    diags,
                    &p.source,
                    Some(&format!("{}.interface", p.source.field)),
                    Problem::UnknownInterface {
                        name: p.interface.clone(),
                    },
                );
                continue;
            }
            let other = match p.side {
                Side::Input => Side::Output,
                Side::Output => Side::Input,
            };
            if !by_side.contains_key(&(other, p.interface.as_str())) {
                let side = if other == Side::Input {
                    "input"
                } else {
                    "output"
                };
                push(
                    diags,
                    &p.source,
                    Some(&format!("{}.interface", p.source.field)),
                    Problem::InterfaceFitsNothing {
                        interface: p.interface.clone(),
                        side,
                    },
                );
            }
        }
    }
}

/// A layout: known modules, a base flange first and a tool flange last, a
/// joint; for a rule, each named module in the role its field gives it.
fn check_layout(cat: &Catalog, l: &Layout, diags: &mut Vec<Diagnostic>) {
    if let Some(r) = &l.rule {
        let roles = [
            (&r.base, Role::Base, "a base flange"),
            (&r.tool, Role::Tool, "a tool flange"),
        ];
        let listed = r
            .joints
            .iter()
            .map(|e| (e, Role::Joint, "a joint"))
            .chain(r.tubes.iter().map(|e| (e, Role::Tube, "a tube")));
        for (e, role, what) in roles.into_iter().chain(listed) {
            match cat.modules.get(&e.module) {
                None => push(
                    diags,
                    &e.source,
                    None,
                    Problem::UnknownModule {
                        name: e.module.clone(),
                    },
                ),
                Some(m) if m.role != role => push(
                    diags,
                    &e.source,
                    None,
                    Problem::Structure {
                        message: format!("`{}` is not {what}", e.module),
                    },
                ),
                Some(_) => {}
            }
        }
        return;
    }
    let n = l.elements.len();
    let mut joints = 0;
    for (i, e) in l.elements.iter().enumerate() {
        let Some(m) = cat.modules.get(&e.module) else {
            push(
                diags,
                &e.source,
                None,
                Problem::UnknownModule {
                    name: e.module.clone(),
                },
            );
            continue;
        };
        let (first, last) = (i == 0, i + 1 == n);
        let bad = match m.role {
            Role::Base if !first => Some("a base flange can only be the first element"),
            Role::Tool if !last => Some("a tool flange can only be the last element"),
            Role::Base | Role::Tool => None,
            _ if first => Some("the first element must be a base flange"),
            _ if last => Some("the last element must be a tool flange"),
            Role::Joint => {
                joints += 1;
                None
            }
            Role::Tube => None,
        };
        if let Some(message) = bad {
            push(
                diags,
                &e.source,
                None,
                Problem::Structure {
                    message: message.into(),
                },
            );
        }
    }
    if n > 0 && joints == 0 {
        push(
            diags,
            &l.source,
            None,
            Problem::Structure {
                message: "a layout needs at least one joint".into(),
            },
        );
    }
}

/// A named assembly on a layout: the layout exists, one port pair per
/// joint and each port exists, one twist per mate.
fn check_layout_assembly(
    cat: &Catalog,
    a: &AssemblyDef,
    (layout, ports, twists): (&String, &[PortChoice], Option<&[f64]>),
    diags: &mut Vec<Diagnostic>,
) {
    let Some(l) = cat.layouts.get(layout) else {
        push(
            diags,
            &a.source,
            Some(&format!("{}.layout", a.source.field)),
            Problem::UnknownLayout {
                name: layout.clone(),
            },
        );
        return;
    };
    if l.rule.is_some() {
        push(
            diags,
            &a.source,
            Some(&format!("{}.layout", a.source.field)),
            Problem::Structure {
                message: format!(
                    "layout `{layout}` chooses its modules; a named assembly needs a layout with a fixed `sequence`"
                ),
            },
        );
        return;
    }
    let joints: Vec<&Module> = l
        .elements
        .iter()
        .filter_map(|e| cat.modules.get(&e.module))
        .filter(|m| m.role == Role::Joint)
        .collect();
    if joints.len() != ports.len() {
        push(
            diags,
            &a.source,
            Some(&format!("{}.ports", a.source.field)),
            Problem::WrongLength {
                expected: joints.len(),
                found: ports.len(),
            },
        );
    }
    for (m, c) in joints.iter().zip(ports) {
        for (side, kind, word) in [
            (Side::Input, c.input, "in"),
            (Side::Output, c.output, "out"),
        ] {
            if m.port_of(side, kind).is_none() {
                let port = format!(
                    "{word}_{}",
                    if kind == PortKind::Axial {
                        "axial"
                    } else {
                        "radial"
                    }
                );
                push(
                    diags,
                    &c.source,
                    None,
                    Problem::UnknownPort {
                        module: m.name.clone(),
                        port,
                    },
                );
            }
        }
    }
    if let Some(t) = twists {
        let mates = l.elements.len().saturating_sub(1);
        if t.len() != mates {
            push(
                diags,
                &a.source,
                Some(&format!("{}.twists_deg", a.source.field)),
                Problem::WrongLength {
                    expected: mates,
                    found: t.len(),
                },
            );
        }
    }
}

/// A named assembly as an explicit graph: known modules, instances and ports.
fn check_graph_assembly(
    cat: &Catalog,
    instances: &[Instance],
    mates: &[MateDef],
    diags: &mut Vec<Diagnostic>,
) {
    let mut names = BTreeSet::new();
    for i in instances {
        names.insert(i.name.as_str());
        if !cat.modules.contains_key(&i.module) {
            push(
                diags,
                &i.source,
                None,
                Problem::UnknownModule {
                    name: i.module.clone(),
                },
            );
        }
    }
    for m in mates {
        for (end, (inst, port)) in [("parent", &m.parent), ("child", &m.child)] {
            let field = format!("{}.{end}", m.source.field);
            let Some(i) = instances.iter().find(|i| &i.name == inst) else {
                push(
                    diags,
                    &m.source,
                    Some(&field),
                    Problem::Structure {
                        message: format!("unknown instance `{inst}`"),
                    },
                );
                continue;
            };
            if let Some(module) = cat.modules.get(&i.module)
                && module.port(port).is_none()
            {
                push(
                    diags,
                    &m.source,
                    Some(&field),
                    Problem::UnknownPort {
                        module: module.name.clone(),
                        port: port.clone(),
                    },
                );
            }
        }
    }
}
