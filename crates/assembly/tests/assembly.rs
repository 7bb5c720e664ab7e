//! Enumeration is a bijection; ids are stable and resolve back; joint kinds
//! follow the used output port; graph validation reports every problem.

use mrr_assembly::{Enumeration, Error, JointKind, Problem, resolve, twist_allowed};
use mrr_catalog::Catalog;
use proptest::prelude::*;
use std::collections::BTreeSet;
use std::sync::OnceLock;

fn catalog() -> &'static Catalog {
    static C: OnceLock<Catalog> = OnceLock::new();
    C.get_or_init(|| mrr_catalog::embedded().unwrap())
}

#[test]
fn counts_are_products_of_port_choices() {
    let cat = catalog();
    assert_eq!(Enumeration::new(cat, "thesis").unwrap().len(), 64); // 4^3, equation 2.1
    assert_eq!(Enumeration::new(cat, "thesis-wrist").unwrap().len(), 4096); // 4^6
    assert_eq!(Enumeration::new(cat, "esi").unwrap().len(), 16); // 2^4: two inputs, one output
}

#[test]
fn every_thesis_index_gives_a_distinct_valid_assembly() {
    let e = Enumeration::new(catalog(), "thesis").unwrap();
    let ids: BTreeSet<String> = e.iter().map(|a| a.unwrap().id).collect();
    assert_eq!(ids.len(), 64);
    // Index order is the lexical order of ids.
    let in_order: Vec<String> = (0..64).map(|i| e.id(i).unwrap()).collect();
    let mut sorted = in_order.clone();
    sorted.sort();
    assert_eq!(in_order, sorted);
    assert!(matches!(
        e.get(64),
        Err(Error::IndexOutOfRange { count: 64, .. })
    ));
    assert_eq!(e.range(60..100).count(), 4);
}

proptest! {
    #[test]
    fn index_and_choices_are_a_bijection(index in 0u64..4096) {
        let e = Enumeration::new(catalog(), "thesis-wrist").unwrap();
        let c = e.choices(index).unwrap();
        prop_assert_eq!(e.index_of(&c), Some(index));
        let id = e.id(index).unwrap();
        let asm = resolve(catalog(), &id).unwrap();
        prop_assert_eq!(&asm.id, &id);
        let by_index = resolve(catalog(), &format!("thesis-wrist#{index}")).unwrap();
        prop_assert_eq!(by_index.id, id);
    }
}

#[test]
fn joint_kind_follows_the_output_port() {
    let cat = catalog();
    for (id, kinds) in [
        ("thesis:AA-AA-AA", ["rotational"; 3]),
        ("thesis:RR-RR-RR", ["pivotal"; 3]),
        ("thesis:RA-AR-RA", ["rotational", "pivotal", "rotational"]),
    ] {
        let got: Vec<&str> = resolve(cat, id)
            .unwrap()
            .joint_kinds()
            .iter()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(got, kinds, "{id}");
    }
    let small = cat.module("small").unwrap();
    assert_eq!(
        JointKind::of_output(small.port("out_axial").unwrap()),
        JointKind::Rotational
    );
    assert_eq!(
        JointKind::of_output(small.port("out_radial").unwrap()),
        JointKind::Pivotal
    );
}

#[test]
fn four_keyways_allow_exactly_the_quarter_turns() {
    let small = catalog().module("small").unwrap();
    let (a, b) = (
        small.port("out_axial").unwrap(),
        small.port("in_axial").unwrap(),
    );
    for deg in [0.0, 90.0, 180.0, 270.0, -90.0, 450.0] {
        assert!(twist_allowed(a, b, f64::to_radians(deg)), "{deg}");
    }
    for deg in [45.0, 1.0, 89.9, 135.0] {
        assert!(!twist_allowed(a, b, f64::to_radians(deg)), "{deg}");
    }
}

#[test]
fn named_assemblies_resolve_to_their_ids() {
    let cat = catalog();
    assert_eq!(resolve(cat, "puma").unwrap().id, "thesis:AA-RR-RR");
    assert_eq!(
        resolve(cat, "scara").unwrap().id,
        "thesis:AR-RR-RA@0,0,0,0,180,0"
    );
    assert_eq!(resolve(cat, "puma").unwrap().name.as_deref(), Some("puma"));
    // An id with twists equal to the layout's is the plain id.
    assert_eq!(
        resolve(cat, "thesis:AA-RR-RR@0,0,0,0,0,0").unwrap().id,
        "thesis:AA-RR-RR"
    );
    for bad in [
        "nonesuch",
        "thesis:AA-RR",
        "thesis:AQ-RR-RR",
        "thesis#x",
        "nolayout:AA",
        "thesis:AA-RR-RR@0,0",
    ] {
        assert!(resolve(cat, bad).is_err(), "{bad}");
    }
}

#[test]
fn a_layout_whose_tube_does_not_fit_is_rejected_at_its_element() {
    // Swap the tubes: csf50 ports meet csf40 ones.
    let mut cat = catalog().clone();
    let l = cat.layouts.get_mut("thesis").unwrap();
    l.elements.swap(2, 4);
    let Err(Error::Invalid { diagnostics }) = Enumeration::new(&cat, "thesis") else {
        panic!("must fail")
    };
    assert!(
        diagnostics
            .iter()
            .all(|d| matches!(d.problem, Problem::LayoutMismatch { .. }))
    );
    assert!(
        diagnostics
            .iter()
            .any(|d| d.to_string().contains("does not fit"))
    );
    assert!(
        diagnostics
            .iter()
            .all(|d| d.source.as_ref().is_some_and(|s| s.line > 0))
    );
}
