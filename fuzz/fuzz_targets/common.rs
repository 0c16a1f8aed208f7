// Shared by the mesh targets: the loaders take paths, so each input goes to one file per
// process (in the temporary folder, tmpfs on most machines).
use std::path::PathBuf;

pub fn write_input(name: &str, data: &[u8]) -> Option<PathBuf> {
    let dir = std::env::temp_dir().join(format!("replica-ssg-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let path = dir.join(name);
    std::fs::write(&path, data).ok()?;
    Some(path)
}
