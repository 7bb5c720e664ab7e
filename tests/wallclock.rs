//! The tests that run CANopen nodes in wall-clock time across processes:
//! the three-process loop and the conformance runs against python-can and
//! python-canopen. They are a test binary of their own, so that no other
//! test shares the two cores while their SYNC runs. The timing soaks
//! (`soak.rs`) are named opt-ins that `.ci/run` runs.

mod common;
mod conformance;
mod multiprocess;
mod soak;
