//! The end-to-end tests of the `mrr` binary, built as one test binary
//! (`autotests = false`): each module runs the real binary on fixtures.
//! Tools a test needs beyond Rust (check_urdf, Chromium, python-can and
//! python-canopen) are installed by `.ci/run`; a test whose tool is missing
//! says so and skips that part, except under CI.

mod bad_input;
mod cli;
mod common;
mod conformance;
mod dynamics_cli;
mod examples;
mod experiment_cli;
mod multiprocess;
mod pipeline_fuzz;
mod screen_cli;
