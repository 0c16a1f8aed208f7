//! The schema crate's integration tests, one binary: every reader and writer on the fixture
//! files, the published annotations and malformed input.

mod fixture_files;
mod malformed;
mod published;
mod roundtrip;
mod sequence_files;
