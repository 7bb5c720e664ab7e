//! Calibration recovers known parameters from synthetic data within the
//! stated confidence, and refuses data that cannot determine them.

use mrr_dynamics::calib::{
    fit_friction, fit_stiffness, read_columns, synth_friction, synth_stiffness,
};
use mrr_dynamics::{Error, FlexJoint};

fn csf32() -> FlexJoint {
    let cat = mrr_catalog::embedded().unwrap();
    FlexJoint::from_module(cat.module("small").unwrap()).unwrap()
}

#[test]
fn stiffness_fit_recovers_k1_and_k3_within_its_intervals() {
    let j = csf32();
    // Torsions up to 0.05 rad make the cubic term (3 N m) visible above 0.5 N m noise.
    for seed in 0..20 {
        let (th, tau) = synth_stiffness(&j, 81, 0.05, 0.5, seed);
        let f = fit_stiffness(&th, &tau).unwrap();
        assert!(f.k1.contains(j.k1), "seed {seed}: K1 {:?}", f.k1);
        assert!((f.k1.value - j.k1).abs() < 1e-3 * j.k1);
        // The 95 % interval may miss on one seed in twenty; it must not miss by much.
        assert!(
            (f.k3.value - j.k3).abs() < 4.0 * f.k3.std_error,
            "seed {seed}: K3 {:?}",
            f.k3
        );
        assert!((f.rms_residual - 0.5).abs() < 0.15);
    }
    let hits = (0..40)
        .filter(|&seed| {
            let (th, tau) = synth_stiffness(&j, 81, 0.05, 0.5, seed);
            fit_stiffness(&th, &tau).unwrap().k3.contains(j.k3)
        })
        .count();
    assert!(hits >= 34, "95 % intervals held {hits} times in 40");
}

#[test]
fn noise_free_stiffness_data_fits_exactly() {
    let j = csf32();
    let (th, tau) = synth_stiffness(&j, 21, 0.01, 0.0, 1);
    let f = fit_stiffness(&th, &tau).unwrap();
    assert!((f.k1.value - j.k1).abs() < 1e-6 * j.k1 && (f.k3.value - j.k3).abs() < 1e-3 * j.k3);
    assert!(f.rms_residual < 1e-9);
}

#[test]
fn friction_fit_recovers_viscous_and_coulomb_in_both_directions() {
    let j = csf32();
    let (v, tau) = synth_friction(&j, 60, 2.0, 0.002, 3);
    let f = fit_friction(&v, &tau).unwrap();
    assert!(
        f.both.viscous.contains(j.link_friction.viscous),
        "{:?}",
        f.both.viscous
    );
    assert!(
        f.both.coulomb.contains(j.link_friction.coulomb),
        "{:?}",
        f.both.coulomb
    );
    for d in [&f.positive, &f.negative] {
        // Section 3.2.2's K_ld and K_ls, at the output (x N = 100).
        assert!((d.viscous.value - 22.6).abs() < 0.01 && (d.coulomb.value - 1.87).abs() < 0.005);
    }
    assert!(!f.asymmetric());
    // An extra 0.05 N m of Coulomb friction in the positive direction shows.
    let tau2: Vec<f64> = v
        .iter()
        .zip(&tau)
        .map(|(v, t)| if *v > 0.0 { t + 0.05 } else { *t })
        .collect();
    let f2 = fit_friction(&v, &tau2).unwrap();
    assert!(f2.asymmetric());
    assert!((f2.positive.coulomb.value - f2.negative.coulomb.value - 0.05).abs() < 0.005);
}

#[test]
fn degenerate_data_gets_a_clear_error() {
    let one_speed = fit_friction(
        &[1.0, 1.0, 1.0, -1.0, -1.0, -1.0],
        &[0.3, 0.31, 0.29, -0.3, -0.31, -0.29],
    )
    .unwrap_err();
    assert!(
        one_speed.to_string().contains("one velocity only"),
        "{one_speed}"
    );
    let one_way = fit_friction(&[1.0, 2.0, 3.0], &[0.2, 0.4, 0.7]).unwrap_err();
    assert!(
        one_way.to_string().contains("no negative velocities"),
        "{one_way}"
    );
    let flat = fit_stiffness(&[0.001, 0.002, 0.003], &[5.0, 5.0, 5.0]).unwrap_err();
    assert!(flat.to_string().contains("torque has no range"), "{flat}");
    let one_mag =
        fit_stiffness(&[0.01, -0.01, 0.01, -0.01], &[400.0, -400.0, 401.0, -399.0]).unwrap_err();
    assert!(
        one_mag.to_string().contains("one torsion magnitude"),
        "{one_mag}"
    );
    assert!(matches!(
        fit_stiffness(&[0.01, 0.02], &[1.0, 2.0]),
        Err(Error::Degenerate { .. })
    ));
}

#[test]
fn csv_errors_name_the_line() {
    let cols = ["torque_nm", "torsion_rad"];
    let ok = read_columns(
        "torsion_rad,torque_nm\n0.001,40\n# a comment\n0.002,80\n",
        "a.csv",
        cols,
    )
    .unwrap();
    assert_eq!(ok, (vec![40.0, 80.0], vec![0.001, 0.002]));
    for (text, line, words) in [
        (
            "torque_nm,torsion_rad\n1,0.1\n2,abc\n",
            3,
            "`abc` is not a number",
        ),
        (
            "torque_nm,torsion_rad\n1,0.1\n2\n",
            3,
            "found record with 1 fields",
        ),
        ("torque,torsion_rad\n1,0.1\n", 1, "no column `torque_nm`"),
        ("torque_nm,torsion_rad\n1,NaN\n", 2, "not finite"),
        ("torque_nm,torsion_rad\n", 1, "no data rows"),
    ] {
        let e = read_columns(text, "b.csv", cols).unwrap_err();
        let s = e.to_string();
        assert!(
            s.starts_with(&format!("b.csv:{line}:")) && s.contains(words),
            "{s}"
        );
    }
}
