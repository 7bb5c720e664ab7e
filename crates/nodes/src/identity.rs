//! The identity of an emulated drive (the object
//! [`IDENTITY`](mrr_canopen::od::entries::IDENTITY), which is also its CiA
//! 305 LSS address): the toolkit's vendor id, a product code that names the
//! catalog joint module, a revision, and a serial number of its own.
//!
//! The product code is the 32-bit FNV-1a hash of the module's name, so it
//! does not depend on the catalog's other modules or their order; a master
//! maps it back with [`module_of`], which refuses a code that no module of
//! the catalog has (or that two have). Serials follow the joint's index in
//! the chain from a base ([`SERIAL_BASE`] by default), so the same assembly
//! always gets the same serials.

use mrr_canopen::lss::Address;

/// The vendor id of the emulated drives: an arbitrary value, not one CiA
/// has assigned to this toolkit (a real drive carries its maker's).
pub const VENDOR_ID: u32 = 0x0000_0A5E;

/// The revision number of the emulated drive's dictionary.
pub const REVISION: u32 = 1;

/// The default serial of the first joint's drive; joint `i` has
/// `SERIAL_BASE + i`.
pub const SERIAL_BASE: u32 = 1;

/// The product code of catalog module `module`: FNV-1a (32-bit) of its name.
pub fn product_code(module: &str) -> u32 {
    let mut h: u32 = 2_166_136_261;
    for b in module.bytes() {
        h ^= u32::from(b);
        h = h.wrapping_mul(16_777_619);
    }
    h
}

/// The catalog joint module whose product code is `code`; `None` if no
/// joint module has it, or more than one.
pub fn module_of(catalog: &mrr_catalog::Catalog, code: u32) -> Option<&str> {
    let mut hits = catalog
        .modules
        .iter()
        .filter(|(name, m)| m.joint.is_some() && product_code(name) == code)
        .map(|(name, _)| name.as_str());
    let first = hits.next()?;
    hits.next().is_none().then_some(first)
}

/// The identity of the drive of a joint of module `module`, with serial `serial`.
pub fn identity(module: &str, serial: u32) -> Address {
    Address {
        vendor: VENDOR_ID,
        product: product_code(module),
        revision: REVISION,
        serial,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_published_test_vectors() {
        // Fowler, Noll, Vo: the 32-bit FNV-1a of "" and "a" and "foobar"
        // (their table gives them in hex: 811c9dc5, e40c292c, bf9cf968).
        assert_eq!(product_code(""), 2_166_136_261);
        assert_eq!(product_code("a"), 3_826_002_220);
        assert_eq!(product_code("foobar"), 3_214_735_720);
    }

    #[test]
    fn every_joint_module_of_the_catalog_is_named_by_its_code() {
        let cat = mrr_catalog::embedded().unwrap();
        for (name, m) in &cat.modules {
            let found = module_of(&cat, product_code(name));
            if m.joint.is_some() {
                assert_eq!(found, Some(name.as_str()));
            } else {
                assert_eq!(found, None, "{name} is not a joint");
            }
        }
        assert_eq!(module_of(&cat, 12345), None);
    }
}
