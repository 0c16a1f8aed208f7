//! The workspace's one end-to-end test binary: the `replica-ssg` command line end to end, on the
//! golden fixture dataset (`tests/fixtures/fross`, copied into temporary roots), the published
//! annotations (`replica_ssg/data`) and generated scenes. Each module tests one command or
//! chain; the tests run in parallel threads of one process, so none changes the process's
//! environment or working directory (child processes get their own through `Command`).

/// The real `replica-ssg` program (built in this package as `replica-ssg-e2e`, the same
/// [`replica_ssg::main`]), for the tests that need its exit status, stdout or stderr.
pub const REPLICA_SSG: &str = env!("CARGO_BIN_EXE_replica-ssg-e2e");

mod architecture;
mod bench_command;
mod cli_errors;
mod dataset_exports;
mod demo_chain;
mod export_2dsg;
mod export_demo_binary;
mod export_graph_cli;
mod export_instance_cloud;
mod export_objects;
mod figure_cli;
mod fixture_chain;
mod fross_cli;
mod fross_errors;
mod fross_golden;
mod fross_trace;
mod reliability;
mod render_poses_only;
mod render_sequence;
mod render_shards;
mod rscan_labels_export;
mod rscan_render;
mod silent_drops;
mod slam_chain;
mod slam_metrics;
mod slam_published;
mod stats_cli;
mod synth_common;
mod synth_determinism;
mod synth_files;
mod synth_path;
mod synth_relationships;
mod synth_render;
mod synth_replica_scale;
mod synth_seeds;
mod validate_cli;
