//! Wavefront OBJ meshes through `renderer::mesh::load_obj`. Never a panic.
#![no_main]
#[path = "common.rs"]
mod common;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some(path) = common::write_input("mesh.obj", data) else {
        return;
    };
    let _ = renderer::mesh::load_obj(&path);
});
