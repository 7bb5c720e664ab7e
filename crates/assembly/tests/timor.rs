//! Chains and the Science2019 space of the hand-written Timor database
//! (tests/fixtures/timor/good): connectors mate as Timor's rule says, and
//! the space's size is counted by hand.

use mrr_assembly::timor_space::{ModuleClass, classify};
use mrr_assembly::{Error, Science2019, SpaceSettings, TimorChain};
use mrr_catalog::timor::{self, ModuleDb};
use std::path::Path;

fn db() -> ModuleDb {
    timor::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/timor/good/modules.json"),
    )
    .unwrap()
}

#[test]
fn a_chain_joins_each_module_by_its_one_mating_pair() {
    let db = db();
    let c = TimorChain::parse(&db, "modules:base,R,L,R,E").unwrap();
    assert_eq!(c.id, "modules:base,R,L,R,E");
    assert_eq!(c.module_ids(), ["base", "R", "L", "R", "E"]);
    // The base's floor connector is the base; each mate runs from the
    // module before's male connector to the next one's female connector.
    let con = |r: &mrr_assembly::timor_space::ConnectorRef| {
        db.modules[c.modules[r.module]].bodies[r.body].connectors[r.connector]
            .id
            .as_str()
    };
    assert_eq!(con(&c.base), "base_floor");
    let mates: Vec<(&str, &str)> = c.mates.iter().map(|(a, b)| (con(a), con(b))).collect();
    assert_eq!(
        mates,
        [
            ("base_out", "R_in"),
            ("R_out", "L_in"),
            ("L_out", "R_in"),
            ("R_out", "E_in")
        ]
    );
    assert_eq!(con(&c.tool), "E_tcp");
}

#[test]
fn chains_that_do_not_join_are_refused_with_the_reason() {
    let db = db();
    let reason = |id: &str| match TimorChain::parse(&db, id) {
        Err(Error::BadId { reason, .. }) => reason,
        other => panic!("{id}: {other:?}"),
    };
    assert!(reason("modules:base,X").contains("no module `X`"));
    assert!(reason("modules:R,L").contains("`base` connectors"));
    // The gripper has no free male flange: nothing mates after it.
    assert!(reason("modules:base,E,L").contains("no unique way"));
}

#[test]
fn modules_are_classed_as_timor_classes_them() {
    let db = db();
    let classes: Vec<ModuleClass> = db.modules.iter().map(|m| classify(m).unwrap()).collect();
    assert_eq!(
        classes,
        [
            ModuleClass::Base,
            ModuleClass::Joint,
            ModuleClass::Joint,
            ModuleClass::Link,
            ModuleClass::EndEffector
        ]
    );
}

#[test]
fn the_space_has_the_size_counted_by_hand_and_walks_it() {
    let db = db();
    // Joints {P, R}, 1 to 3 DoF, directly or through L: k joints give
    // 2^k combinations and 2^(k-1) link choices.
    let s = SpaceSettings {
        min_dof: 1,
        max_dof: 3,
        max_links_between: 1,
        ..SpaceSettings::default()
    };
    let space = Science2019::new(&db, s).unwrap();
    assert_eq!(space.count(), 2 + 4 * 2 + 8 * 4);
    let mut cursor = space.cursor();
    let mut n = 0;
    let mut seen = std::collections::BTreeSet::new();
    while let Some(m) = cursor.next() {
        // Every walked sequence is a chain that joins.
        TimorChain::from_serial(&db, m).unwrap();
        seen.insert(m.to_vec());
        n += 1;
    }
    assert_eq!((n, seen.len()), (42, 42));
    // Two links between joints: L or L,L as well.
    let two = Science2019::new(
        &db,
        SpaceSettings {
            max_links_between: 2,
            ..s
        },
    )
    .unwrap();
    assert_eq!(two.count(), 2 + 4 * 3 + 8 * 9);
    // Settings that cannot hold are refused.
    let bad = SpaceSettings {
        min_dof: 4,
        max_dof: 3,
        ..s
    };
    assert!(matches!(
        Science2019::new(&db, bad),
        Err(Error::Space { .. })
    ));
}
