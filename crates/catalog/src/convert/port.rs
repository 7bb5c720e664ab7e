//! Ports: side, kind, frame, keyways, range and bracket.

use super::{Ctx, MM, frame_from};
use crate::error::Problem;
use crate::model::{Port, PortKind, Shape, Side, Solid};
use crate::raw;
use nalgebra::Vector3;

impl Ctx<'_> {
    pub(super) fn port(&mut self, field: &str, p: &raw::Port, bracket_mass: f64) -> Port {
        let (side, kind) = self.side_and_kind(field, p);
        let origin = self.vec3(&format!("{field}.origin_mm"), p.origin_mm, MM);
        let z = self.unit(&format!("{field}.normal"), p.normal);
        let x = self.unit(&format!("{field}.key"), p.key);
        if z.dot(&x).abs() > 1e-6 {
            self.err(&format!("{field}.key"), Problem::NotPerpendicular);
        }
        let frame = frame_from(origin, z, x);
        let keyways = self.keyways(field, &p.keyways_deg);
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
        let bracket = p
            .bracket
            .as_ref()
            .map(|b| self.bracket(&format!("{field}.bracket"), b, bracket_mass));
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

    /// The port's `side` (input or output) and `kind` (axial or radial).
    fn side_and_kind(&mut self, field: &str, p: &raw::Port) -> (Side, PortKind) {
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
        (side, kind)
    }

    /// The keyway angles, at least one, in [0, 2 pi).
    fn keyways(&mut self, field: &str, keyways_deg: &[f64]) -> Vec<f64> {
        let mut keyways = Vec::with_capacity(keyways_deg.len());
        if keyways_deg.is_empty() {
            self.err(
                &format!("{field}.keyways_deg"),
                Problem::WrongLength {
                    expected: 1,
                    found: 0,
                },
            );
        }
        for (i, k) in keyways_deg.iter().enumerate() {
            if self.finite(&format!("{field}.keyways_deg[{i}]"), *k) {
                keyways.push(k.rem_euclid(360.0).to_radians());
            }
        }
        keyways
    }

    /// The bracket `{f}` of an output port: a box whose mass is the
    /// pivotal mass less the rotational.
    fn bracket(&mut self, f: &str, b: &raw::Bracket, bracket_mass: f64) -> Solid {
        let size = Vector3::new(
            self.positive(&format!("{f}.box_mm[0]"), b.box_mm[0], MM),
            self.positive(&format!("{f}.box_mm[1]"), b.box_mm[1], MM),
            self.positive(&format!("{f}.box_mm[2]"), b.box_mm[2], MM),
        );
        let center = self.vec3(&format!("{f}.center_mm"), b.center_mm, MM);
        if bracket_mass <= 0.0 {
            self.err(
                f,
                Problem::Structure {
                    message: "a bracket needs mass.pivotal_kg above mass.rotational_kg: its mass is their difference".into(),
                },
            );
        }
        Solid {
            shape: Shape::Box { size },
            center,
            mass: bracket_mass,
        }
    }

    pub(super) fn ports(
        &mut self,
        field: &str,
        ports: &[raw::Port],
        bracket_mass: f64,
    ) -> Vec<Port> {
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
}
