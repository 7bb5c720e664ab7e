//! Whatever an edit of the shipped catalog does, the whole pipeline (load,
//! validate, enumerate, model, DH, URDF) returns errors and never panics.

use mrr_catalog::EMBEDDED;
use proptest::prelude::*;
use std::path::PathBuf;

fn pipeline(files: &[(PathBuf, String)]) {
    let Ok(cat) = mrr_catalog::load_sources(files) else {
        return;
    };
    let _ = mrr_assembly::validate_catalog(&cat);
    let mut ids: Vec<String> = cat.assemblies.keys().cloned().collect();
    for l in cat.layouts.keys() {
        if let Ok(e) = mrr_assembly::Enumeration::new(&cat, l) {
            ids.extend((0..e.len().min(8)).map(|i| format!("{l}#{i}")));
        }
    }
    for id in ids {
        let Ok(asm) = mrr_assembly::resolve(&cat, &id) else {
            continue;
        };
        let Ok(model) = mrr_kinematics::Model::new(&asm) else {
            continue;
        };
        let _ = mrr_kinematics::DhTable::standard(&model);
        let _ = mrr_urdf::to_string(&model, &id);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn edited_catalogs_never_panic_anywhere(
        file in 0usize..6,
        at in 0usize..20_000,
        cut in 0usize..30,
        insert in prop_oneof!["[ -~\\n]{0,10}", Just("0".to_owned()), Just("-1".to_owned()), Just("180".to_owned()), Just("radial".to_owned()), Just("esi".to_owned())],
    ) {
        let mut files: Vec<(PathBuf, String)> = EMBEDDED.iter().map(|(n, t)| (PathBuf::from(*n), (*t).to_owned())).collect();
        let text = &mut files[file % EMBEDDED.len()].1;
        let mut s: Vec<char> = text.chars().collect();
        let at = at % (s.len() + 1);
        let end = (at + cut).min(s.len());
        s.splice(at..end, insert.chars());
        *text = s.into_iter().collect();
        pipeline(&files);
    }
}
