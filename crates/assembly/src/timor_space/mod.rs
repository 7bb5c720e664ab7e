//! Assemblies of a Timor module database: serial chains joined by
//! connectors, as Timor's `ModuleAssembly.from_serial_modules` joins them,
//! and the space of Timor's `Science2019` iterator (Althoff et al., Science
//! Robotics 2019), walked in Timor's order without holding it.

mod chain;
mod cursor;
mod setup;
mod space;

pub use chain::{CHAIN_PREFIX, ConnectorRef, TimorChain};
pub use cursor::Cursor;
pub use space::{ModuleClass, Science2019, SpaceSettings, classify};
