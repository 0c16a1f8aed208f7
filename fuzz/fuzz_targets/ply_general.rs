//! PLY meshes through `renderer::mesh::load_ply_with` (fast path: false), any encoding. Never
//! a panic, never an allocation beyond the file.
#![no_main]
#[path = "common.rs"]
mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| common::load_ply(data, false));
