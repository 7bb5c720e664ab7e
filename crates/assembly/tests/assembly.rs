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
        prop_assert_eq!(e.index_of(0, &c), Some(index));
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

/// The module sequences of `arm6` by brute force over the 3^6 size words,
/// from an interface table written here (the drives of table 2.3): a
/// neighbour pair joins directly when its interfaces are equal, or by a
/// shipped tube (csf50 to csf40, csf40 to csf32). Returns each sequence's
/// id part.
fn arm6_by_brute_force() -> BTreeSet<String> {
    let sizes = [("large", 50), ("medium", 40), ("small", 32)];
    let tubes = [("tube_lm", 50, 40), ("tube_ms", 40, 32)];
    let links = |a: u32, b: u32| -> Vec<Option<&str>> {
        let mut v = Vec::new();
        if a == b {
            v.push(None);
        }
        v.extend(
            tubes
                .iter()
                .filter(|t| t.1 == a && t.2 == b)
                .map(|t| Some(t.0)),
        );
        v
    };
    let mut out = BTreeSet::new();
    for word in 0..3usize.pow(6) {
        let joints: Vec<(&str, u32)> = (0..6)
            .map(|k| sizes[word / 3usize.pow(5 - k) % 3])
            .collect();
        // Interfaces along the chain: the base (csf50), the joints, the tool (csf32).
        let mut partial: Vec<Vec<&str>> = vec![vec![]];
        let mut prev = 50;
        for &(name, face) in joints.iter().chain([("", 32)].iter()) {
            let options = links(prev, face);
            partial = partial
                .into_iter()
                .flat_map(|p| {
                    options.iter().map(move |o| {
                        let mut p = p.clone();
                        p.extend(o.iter().copied());
                        if !name.is_empty() {
                            p.push(name);
                        }
                        p
                    })
                })
                .collect();
            prev = face;
        }
        out.extend(partial.into_iter().map(|p| p.join(".")));
    }
    out
}

#[test]
fn a_sequence_rule_enumerates_every_interface_chain_once() {
    let e = Enumeration::new(catalog(), "arm6").unwrap();
    let expected = arm6_by_brute_force();
    // A run of largest, medium and smallest joints with at least one
    // medium (no tube joins largest to smallest): (a, c) with a + c <= 5.
    assert_eq!(expected.len(), 21);
    assert_eq!(e.sequences(), 21);
    assert_eq!(e.len(), 21 * 4096);
    let codes: BTreeSet<String> = (0..e.sequences())
        .map(|s| e.sequence_code(s).to_owned())
        .collect();
    assert_eq!(codes, expected);
    // Sequences are contiguous, in the stated order, with 4^6 each.
    let mut next = 0;
    for s in 0..e.sequences() {
        let r = e.sequence_range(s);
        assert_eq!((r.start, r.end - r.start), (next, 4096));
        next = r.end;
        let first = e.id(r.start).unwrap();
        assert!(first.starts_with(&format!("arm6/{}:", e.sequence_code(s))));
    }
}

proptest! {
    #[test]
    fn a_sequence_rule_keeps_the_index_bijection(index in 0u64..86016) {
        let e = Enumeration::new(catalog(), "arm6").unwrap();
        let (s, c) = e.locate(index).unwrap();
        prop_assert_eq!(e.index_of(s, &c), Some(index));
        let id = e.id(index).unwrap();
        let asm = resolve(catalog(), &id).unwrap();
        prop_assert_eq!(&asm.id, &id);
        let by_index = resolve(catalog(), &format!("arm6#{index}")).unwrap();
        prop_assert_eq!(&by_index.id, &id);
        // The assembly is made of the sequence's modules, in order.
        let modules: Vec<String> = e.sequence_modules(s).map(|m| m.name.clone()).collect();
        let code = id.split_once(':').unwrap().0.split_once('/').unwrap().1;
        prop_assert_eq!(modules[1..modules.len() - 1].join("."), code);
        prop_assert_eq!(asm.joints().len(), 6);
    }
}

#[test]
fn ids_of_a_sequence_rule_must_name_a_sequence_it_allows() {
    let cat = catalog();
    let ports = "AA-RR-RR-AR-RR-AA";
    let err = resolve(cat, &format!("arm6:{ports}"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("name them"), "{err}");
    let err = resolve(
        cat,
        &format!("arm6/large.small.small.small.small.small:{ports}"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("is not a module sequence of layout `arm6`"),
        "{err}"
    );
    let err = resolve(cat, "thesis/large:AA").unwrap_err().to_string();
    assert!(err.contains("fixed sequence"), "{err}");
    // The thesis-wrist arm is one of arm6's sequences, with the same joints
    // and tubes; its id with twists resolves.
    let code = "large.tube_lm.medium.tube_ms.small.small.small.small";
    let a = resolve(cat, &format!("arm6/{code}:{ports}@0,0,0,0,0,0,90,0,0")).unwrap();
    let b = resolve(cat, "puma6").unwrap();
    assert_eq!(a.joint_kinds(), b.joint_kinds());
}

#[test]
fn a_sequence_rule_that_no_chain_fits_is_reported_at_its_joints() {
    // Only the smallest joint on the csf50 base flange: nothing fits.
    let mut cat = catalog().clone();
    let l = cat.layouts.get_mut("arm6").unwrap();
    let rule = l.rule.as_mut().unwrap();
    rule.joints.retain(|e| e.module == "small");
    let Err(Error::Invalid { diagnostics }) = Enumeration::new(&cat, "arm6") else {
        panic!("must fail")
    };
    assert_eq!(diagnostics.len(), 1);
    let d = diagnostics[0].to_string();
    assert!(d.contains("no sequence of 6 joints"), "{d}");
    assert!(d.contains("layouts.arm6.joints"), "{d}");
}
