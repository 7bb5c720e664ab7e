//! A slave's LSS address.

/// A slave's LSS address: its identity object's four parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Address {
    /// Vendor id.
    pub vendor: u32,
    /// Product code.
    pub product: u32,
    /// Revision number.
    pub revision: u32,
    /// Serial number.
    pub serial: u32,
}

impl Address {
    /// The four parts in LSS-sub order (0 vendor .. 3 serial).
    pub fn parts(self) -> [u32; 4] {
        [self.vendor, self.product, self.revision, self.serial]
    }
    /// The address of four parts in LSS-sub order.
    pub fn from_parts(p: [u32; 4]) -> Address {
        Address {
            vendor: p[0],
            product: p[1],
            revision: p[2],
            serial: p[3],
        }
    }
}
