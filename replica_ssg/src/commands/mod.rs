//! One module per subcommand: its clap arguments and its `run` function.

pub mod bench;
pub mod demo;
pub mod eval;
pub mod export_2dsg;
pub mod export_graph;
pub mod figure;
pub mod fross;
pub mod instance_cloud;
pub mod objects;
pub mod render;
pub mod rscan;
pub mod slam;
pub mod stats;
pub mod sweep;
pub mod synth;
pub mod validate;
