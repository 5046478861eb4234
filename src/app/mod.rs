//! The application layer (feature `app`, on by default): scene files, the stepping loop with
//! its recorders, output files and plots. An app that embeds rapier-rods in its own rapier
//! world does not need it: depend on the crate with `default-features = false`.

pub mod bulk;
pub mod calibrate;
pub mod insert;
pub mod measure;
pub mod output;
pub mod packing;
pub mod region;
pub mod run;
pub mod scene;
pub mod sink;
pub mod sweep;
pub mod viewer;
