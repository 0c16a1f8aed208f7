//! Workspace integration tests: the `replica-ssg` command line end to end, on the golden fixture
//! dataset (`tests/fixtures/fross`, copied into temporary roots) and on generated scenes.

mod cli_errors;
mod dataset_exports;
mod demo_chain;
mod fixture_chain;
mod fross_errors;
mod reliability;
mod slam_chain;
mod slam_metrics;
mod slam_published;
