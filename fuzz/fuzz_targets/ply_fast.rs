//! PLY meshes through `renderer::mesh::load_ply_with` (fast path: true), any encoding. Never
//! a panic, never an allocation beyond the file.
#![no_main]
#[path = "common.rs"]
mod common;

use renderer::mesh::PlyOptions;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some(path) = common::write_input("mesh.ply", data) else {
        return;
    };
    let options = PlyOptions {
        require_binary_little_endian: false,
        fast_path: true,
    };
    let _ = renderer::mesh::load_ply_with(&path, options);
    let _ = renderer::mesh::ReplicaQuadMesh::read_ply_with(&path, options);
});
