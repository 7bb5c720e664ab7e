//! One module per subcommand: its `#[derive(Args)]` arguments and its `run`.

pub mod bounds;
pub mod bus;
pub mod calibrate;
pub mod catalog;
pub mod control;
pub mod demo;
pub mod dh;
pub mod discover;
pub mod drive;
pub mod dynamics;
pub mod enumerate;
pub mod experiment;
pub mod fk;
pub mod ik;
pub mod jacobian;
pub mod ros2;
pub mod screen;
pub mod simulate;
pub mod urdf;
