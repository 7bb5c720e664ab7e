//! Library use without the CLI: load the embedded catalog, build the PUMA
//! assembly of thesis figure 2.9, print its DH table, and reach a back-seat
//! screw by inverse kinematics.
//!
//! `cargo run --example puma_dh`

use mrr_kinematics::{DhTable, IkOptions, Model};
use nalgebra::Matrix6xX;

fn main() -> anyhow::Result<()> {
    let catalog = mrr_catalog::embedded()?;
    let asm = mrr_assembly::resolve(&catalog, "puma")?;
    let model = Model::new(&asm)?;
    println!("{} ({} joints)", asm.id, model.dof());
    let dh = DhTable::standard(&model);
    println!("standard DH: a (m), alpha (deg), d (m), theta_offset (deg)");
    for (i, r) in dh.rows.iter().enumerate() {
        println!(
            "  {}: {:8.4} {:8.2} {:8.4} {:8.2}",
            i + 1,
            r.a,
            r.alpha.to_degrees(),
            r.d,
            r.theta_offset.to_degrees()
        );
    }
    let screw = &catalog.tasks["back-seat"].points[0];
    let (mut q, mut jac) = (vec![0.0; model.dof()], Matrix6xX::zeros(model.dof()));
    let outcome = model.ik_position(
        &screw.position,
        &[1.0, 0.8, 0.8],
        &mut q,
        &mut jac,
        &IkOptions::default(),
    );
    println!(
        "{} at {:?} m: reached {}, residual {:.2e} m, q = {:?} rad",
        screw.name,
        screw.position.as_slice(),
        outcome.reached(),
        outcome.residual(),
        q
    );
    Ok(())
}
