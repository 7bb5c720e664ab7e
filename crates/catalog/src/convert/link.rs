//! Link modules: tubes, base flanges and tool flanges.

use super::{Ctx, MM};
use crate::error::Problem;
use crate::model::{Module, Role, Side};
use crate::raw;

impl Ctx<'_> {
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
}
