//! What each emulated drive knows of its place in the chain: its two mates,
//! from the assembly it was started with, and the unconfigured drives of
//! an assembly.

use crate::drive::DriveNode;
use crate::identity;
use mrr_canopen::od::entries::{MATED_PORT_INPUT, MATED_PORT_OUTPUT};
use serde::Serialize;

/// One side's mate, as a drive reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct MatedPort {
    /// The serial number of the nearest drive on that side; 0: none (a
    /// flange).
    pub neighbour_serial: u32,
    /// That drive's port (or the flange's), `A` or `R`.
    pub neighbour_port: char,
    /// The drive's own port on that side, `A` or `R`.
    pub own_port: char,
    /// The mate's key twist, whole degrees.
    pub twist_deg: u16,
}

impl MatedPort {
    fn values(self) -> [u32; 4] {
        [
            self.neighbour_serial,
            u32::from(self.neighbour_port as u8),
            u32::from(self.own_port as u8),
            u32::from(self.twist_deg),
        ]
    }
    pub(super) fn from_values(v: [u32; 4]) -> MatedPort {
        let letter = |x: u32| char::from(x as u8);
        MatedPort {
            neighbour_serial: v[0],
            neighbour_port: letter(v[1]),
            own_port: letter(v[2]),
            twist_deg: v[3] as u16,
        }
    }
}

/// Each joint's (input, output) mates in `assembly`, whose joints' drives
/// have `serials` (chain order).
pub fn mates_of(assembly: &mrr_assembly::Assembly, serials: &[u32]) -> Vec<(MatedPort, MatedPort)> {
    use mrr_catalog::Role;
    let visits: Vec<_> = assembly.walk().collect();
    let joint_of: Vec<Option<usize>> = {
        let mut k = 0;
        visits
            .iter()
            .map(|v| {
                (v.node.module.role == Role::Joint).then(|| {
                    k += 1;
                    k - 1
                })
            })
            .collect()
    };
    let n = joint_of.iter().flatten().count();
    // Each joint's input mate (its parent's) and output mate (its child's).
    let mut input = vec![None; n];
    let mut output = vec![None; n];
    for v in &visits {
        if let Some((p, mate)) = v.parent {
            if let Some(j) = joint_of[v.index] {
                input[j] = Some(*mate);
            }
            if let Some(j) = joint_of[p] {
                output[j] = Some(*mate);
            }
        }
    }
    let deg = |t: f64| t.to_degrees().round().rem_euclid(360.0) as u16;
    let letter = |p: &mrr_catalog::Port| p.kind.letter();
    (0..n)
        .map(|j| {
            let up = input[j].map_or(MatedPort::from_values([0; 4]), |m| MatedPort {
                neighbour_serial: if j > 0 { serials[j - 1] } else { 0 },
                neighbour_port: match (j > 0).then(|| output[j - 1]).flatten() {
                    Some(prev) => letter(prev.parent_port),
                    None => letter(m.parent_port),
                },
                own_port: letter(m.child_port),
                twist_deg: deg(m.twist),
            });
            let down = output[j].map_or(MatedPort::from_values([0; 4]), |m| MatedPort {
                neighbour_serial: serials.get(j + 1).copied().unwrap_or(0),
                neighbour_port: match input.get(j + 1).copied().flatten() {
                    Some(next) => letter(next.child_port),
                    None => letter(m.child_port),
                },
                own_port: letter(m.parent_port),
                twist_deg: deg(m.twist),
            });
            (up, down)
        })
        .collect()
}

impl DriveNode {
    /// The drive that reports these mates in its mated-port objects.
    pub fn with_mates(mut self, (input, output): (MatedPort, MatedPort)) -> Self {
        for (record, m) in [(MATED_PORT_INPUT, input), (MATED_PORT_OUTPUT, output)] {
            for (o, v) in record[1..].iter().zip(m.values()) {
                self.od.set_value(*o, v);
            }
        }
        self
    }
}

/// The drives of `assembly`, one per joint, booted unconfigured, with
/// their identities (`serials`, chain order) and mates: what
/// `mrr drive emulate --unconfigured` puts on a bus, without the plant.
pub fn unconfigured_drives(
    catalog: &mrr_catalog::Catalog,
    assembly: &str,
    serials: &[u32],
) -> Result<Vec<DriveNode>, crate::Error> {
    let a = mrr_assembly::resolve(catalog, assembly)?;
    let model = mrr_kinematics::Model::new(&a)?;
    if serials.len() != model.dof() {
        return Err(crate::Error::Config {
            name: "serials",
            why: format!(
                "{} serial numbers for {} joints",
                serials.len(),
                model.dof()
            ),
        });
    }
    let mates = mates_of(&a, serials);
    Ok(model
        .joints
        .iter()
        .zip(serials)
        .zip(mates)
        .map(|((j, &s), m)| {
            DriveNode::new(1, 1.0, crate::MOTOR_COUNTS_PER_REV)
                .with_identity(identity::identity(&j.module, s))
                .with_mates(m)
                .unconfigured()
        })
        .collect())
}
