//! The key-twist search of an assembly its layout's twists reject.

use crate::judge::judge;
use crate::{AssemblyResult, Config, Error, screen_assembly};
use mrr_assembly::Enumeration;

/// The key-twist search of a port assembly that its layout's twists
/// reject: each other quarter turn its ports allow at one mate at a time
/// (up to 3 per mate), each screened in full. The first that passes
/// replaces the record (its id carries the twists); every one that passes
/// is named in `twists_that_work`. Pairs of mates and beyond are not
/// searched: 4^m - 1 combinations (4,095 for the thesis arm's 6 mates).
pub(crate) fn search_twists(
    e: &Enumeration<'_>,
    index: u64,
    mut own: AssemblyResult,
    cfg: &Config,
) -> Result<AssemblyResult, Error> {
    let twists = e.twists(index)?.to_vec();
    let options = e.twist_options(index)?;
    let (mut tried, mut working, mut first) = (0, Vec::new(), None);
    for (k, allowed) in options.iter().enumerate() {
        for &t in allowed {
            if (t - twists[k]).abs() < 1e-9 {
                continue;
            }
            let mut tw = twists.clone();
            tw[k] = t;
            let asm = e.get_with_twists(index, &tw)?;
            let r = screen_assembly(&asm, index, cfg)?;
            tried += 1;
            if !judge(&r).reject {
                working.push(r.id.clone());
                first.get_or_insert(r);
            }
        }
    }
    let mut out = match first {
        Some(r) => r,
        None => {
            own.twists_that_work.clear();
            own
        }
    };
    out.twists_tried = Some(tried);
    out.twists_that_work = working;
    Ok(out)
}
