//! A textured OBJ (`renderer::mesh::load_textured_obj`, 3RScan's `mesh.refined.v2.obj`): a
//! fixed triangle with `vt` and a material whose `map_Kd` PNG is the input (the PNG decoder
//! behind the toolkit's texture reader, with its size limits). Never a panic.
#![no_main]
#[path = "common.rs"]
mod common;

const OBJ: &str =
    "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n";
const MTL: &str = "newmtl m\nmap_Kd t.png\n";

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let (Some(obj), Some(_), Some(_)) = (
        common::write_input("mesh.obj", OBJ.as_bytes()),
        common::write_input("m.mtl", MTL.as_bytes()),
        common::write_input("t.png", data),
    ) else {
        return;
    };
    let _ = renderer::mesh::load_textured_obj(&obj);
});
