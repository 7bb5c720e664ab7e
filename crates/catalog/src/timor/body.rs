//! Bodies: mass, inertia, centre of mass, connectors and geometry.

use super::connector::Connector;
use super::geometry::Geometry;
use super::json::{Kind, Value};
use super::reader::{Obj, Reader};
use crate::error::Source;
use nalgebra::{Matrix3, Vector3};

/// A rigid body of a module.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Unique within the database.
    pub id: String,
    /// kg.
    pub mass: f64,
    /// Inertia about the centre of mass in the body's axes, kg m^2 (as
    /// pinocchio's `Inertia(mass, r_com, inertia)` takes it).
    pub inertia: Matrix3<f64>,
    /// Centre of mass in the body frame, m.
    pub r_com: Vector3<f64>,
    /// Connectors.
    pub connectors: Vec<Connector>,
    /// Collision geometry.
    pub collision: Vec<Geometry>,
    /// Visual geometry.
    pub visual: Vec<Geometry>,
    /// Where it is defined.
    pub source: Source,
}

impl Reader<'_> {
    pub(super) fn body(&mut self, v: &Value, path: &str) -> Option<Body> {
        let o = self.object(
            v,
            path,
            &[
                "ID",
                "mass",
                "inertia",
                "r_com",
                "connectors",
                "collision",
                "visual",
            ],
        )?;
        let id = o.req(self, "ID").and_then(|x| self.id(x, &o.field("ID")));
        let mass = o
            .req(self, "mass")
            .and_then(|x| self.non_negative(x, &o.field("mass"), true));
        let inertia = self.inertia(&o);
        let r_com = o
            .req(self, "r_com")
            .and_then(|x| self.vector3(x, &o.field("r_com")));
        let mut connectors = Vec::new();
        let mut ok = true;
        if let Some(list) = o
            .opt("connectors")
            .and_then(|x| self.array(x, &o.field("connectors")))
        {
            for (i, c) in list.iter().enumerate() {
                match self.connector(c, &format!("{}[{i}]", o.field("connectors"))) {
                    Some(c) => connectors.push(c),
                    None => ok = false,
                }
            }
        }
        let collision = self.geometries(&o, "collision", &mut ok);
        let visual = self.geometries(&o, "visual", &mut ok);
        Some(Body {
            id: id?,
            mass: mass?,
            inertia: inertia?,
            r_com: r_com?,
            connectors,
            collision,
            visual,
            source: self.at(v, path),
        })
        .filter(|_| ok)
    }

    /// The inertia tensor, checked symmetric and positive semi-definite (a
    /// tensor that is not is reported and still returned).
    fn inertia(&mut self, o: &Obj<'_>) -> Option<Matrix3<f64>> {
        let inertia = o
            .req(self, "inertia")
            .and_then(|x| self.matrix3(x, &o.field("inertia")));
        if let (Some(i), Some(x)) = (inertia, o.opt("inertia")) {
            let sym = (i - i.transpose()).abs().max();
            let eig = nalgebra::SymmetricEigen::new((i + i.transpose()) / 2.0).eigenvalues;
            let tol = 1e-9 * i.abs().max().max(1e-12);
            if sym > tol || eig.min() < -tol {
                self.parse(
                    x,
                    &o.field("inertia"),
                    "an inertia tensor must be symmetric and positive semi-definite",
                );
            }
        }
        inertia
    }

    /// The `collision` or `visual` geometries; one that is not valid clears
    /// `ok`.
    fn geometries(&mut self, o: &Obj<'_>, key: &str, ok: &mut bool) -> Vec<Geometry> {
        let mut out = Vec::new();
        let Some(x) = o.opt(key) else {
            return out;
        };
        let field = o.field(key);
        // Timor takes one geometry or a list of them.
        let items: Vec<(&Value, String)> = match &x.kind {
            Kind::Array(items) => items
                .iter()
                .enumerate()
                .map(|(i, g)| (g, format!("{field}[{i}]")))
                .collect(),
            _ => vec![(x, field)],
        };
        for (g, gp) in items {
            match self.geometry(g, &gp) {
                Some(g) => out.push(g),
                None => *ok = false,
            }
        }
        out
    }
}
