//! The end-to-end tests of the `mrr` binary, built as one test binary
//! (`autotests = false`): each module runs the real binary on fixtures.
//! Tools a test needs beyond Rust (check_urdf, Chromium, python-can,
//! python-canopen, pinocchio, maturin and pytest) are installed by `.ci/run`; a test whose tool is missing
//! says so and skips that part, except under CI.
//!
//! The tests that run nodes in wall-clock time across processes are a
//! second binary, `tests/wallclock.rs`: cargo runs test binaries one after
//! the other, so nothing else competes for the cores while they run.

mod bad_input;
mod bounds_pin;
mod cli;
mod common;
mod dynamics_cli;
mod examples;
mod exit_codes;
mod experiment_cli;
mod folders;
mod pipeline_fuzz;
mod python;
mod readme;
mod ros2;
mod screen_cli;
