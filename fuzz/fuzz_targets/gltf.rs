//! glTF meshes (`.gltf` JSON and `.glb` binary, picked by the first byte) through
//! `renderer::mesh::load_gltf`. Never a panic.
#![no_main]
#[path = "common.rs"]
mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let name = if which % 2 == 0 {
        "mesh.gltf"
    } else {
        "mesh.glb"
    };
    let Some(path) = common::write_input(name, rest) else {
        return;
    };
    let _ = renderer::mesh::load_gltf(&path);
});
