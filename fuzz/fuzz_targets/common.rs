// Shared by the targets (each includes this file with `#[path]`, so each uses part of it): the
// mesh loaders take paths, so each input goes to one file per process (in the temporary
// folder, tmpfs on most machines); the multi-format targets pick a reader with the first byte.
#![allow(dead_code, reason = "each target uses a part of this file")]

use std::path::PathBuf;

/// The first byte of a fuzz input (which reader a multi-format target picks) and the rest as
/// text; `None` for an empty input or a rest that is not UTF-8.
pub fn selector_and_text(data: &[u8]) -> Option<(u8, &str)> {
    let (&which, rest) = data.split_first()?;
    Some((which, std::str::from_utf8(rest).ok()?))
}

/// The PLY targets: `data` as `mesh.ply` through both PLY loaders with `fast_path`.
pub fn load_ply(data: &[u8], fast_path: bool) {
    let Some(path) = write_input("mesh.ply", data) else {
        return;
    };
    let options = renderer::mesh::PlyOptions {
        require_binary_little_endian: false,
        fast_path,
    };
    let _ = renderer::mesh::load_ply_with(&path, options);
    let _ = renderer::mesh::ReplicaQuadMesh::read_ply_with(&path, options);
}

pub fn write_input(name: &str, data: &[u8]) -> Option<PathBuf> {
    let dir = std::env::temp_dir().join(format!("replica-ssg-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let path = dir.join(name);
    std::fs::write(&path, data).ok()?;
    Some(path)
}
