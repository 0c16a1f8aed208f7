//! The process environment wgpu's Vulkan backend expects (for the CLI's renderer and the
//! annotator's eframe window alike; no wgpu types here).
//!
//! When `XDG_RUNTIME_DIR` is unset, creating a wgpu instance on Linux prints
//! `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` twice (libwayland-client,
//! probed by the Vulkan loader's WSI layer), although nothing is wrong for headless rendering.
//! [`prepare_process_environment`] points the variable at a private folder of the user, so a run
//! on a fresh machine or in CI prints no spurious `error:` line. Wayland itself is unaffected: a
//! client without `XDG_RUNTIME_DIR` could not have reached a compositor anyway.

use std::path::{Path, PathBuf};

/// The variable.
pub const RUNTIME_DIR_VARIABLE: &str = "XDG_RUNTIME_DIR";

/// What [`prepare_process_environment`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RuntimeDir {
    /// `XDG_RUNTIME_DIR` already named a folder: left alone.
    Kept,
    /// `XDG_RUNTIME_DIR` now names this private folder (mode 0700).
    Set(PathBuf),
    /// Left unset: the process already runs several threads (changing the environment would be
    /// unsound), or no private folder could be made. wgpu still works; the loader may complain.
    Unchanged(String),
}

/// Sets `XDG_RUNTIME_DIR` to `<temp>/replica-ssg-runtime-<uid>` (created with mode 0700, and
/// reused only when it is a real folder owned by the user with that mode) when the variable is
/// unset or names no folder. Call it first thing in `main`, before wgpu starts: it acts only while
/// the process has a single thread (Linux' `/proc/self/status`), since changing the environment
/// while other threads run is unsound. Not on Linux it does nothing.
#[must_use]
pub fn prepare_process_environment() -> RuntimeDir {
    if std::env::var_os(RUNTIME_DIR_VARIABLE).is_some_and(|dir| Path::new(&dir).is_dir()) {
        return RuntimeDir::Kept;
    }
    if !cfg!(target_os = "linux") {
        return RuntimeDir::Unchanged("not Linux".to_owned());
    }
    match single_threaded() {
        Some(true) => {}
        Some(false) => return RuntimeDir::Unchanged("the process runs several threads".into()),
        None => return RuntimeDir::Unchanged("cannot read /proc/self/status".into()),
    }
    let dir = match private_dir() {
        Ok(dir) => dir,
        Err(problem) => return RuntimeDir::Unchanged(problem),
    };
    set_runtime_dir_single_threaded(&dir);
    RuntimeDir::Set(dir)
}

/// Only called once [`single_threaded`] said so.
#[expect(
    unsafe_code,
    reason = "set_var is unsafe in edition 2024; the caller checked the process is single-threaded"
)]
fn set_runtime_dir_single_threaded(dir: &Path) {
    // SAFETY: the process has a single thread (checked by the caller), so no other thread can
    // read or write the environment concurrently.
    unsafe {
        std::env::set_var(RUNTIME_DIR_VARIABLE, dir);
    }
}

/// `Some(true)` when `/proc/self/status` says `Threads: 1`.
fn single_threaded() -> Option<bool> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let threads = status
        .lines()
        .find_map(|line| line.strip_prefix("Threads:"))?
        .trim()
        .parse::<u32>()
        .ok()?;
    Some(threads == 1)
}

#[cfg(unix)]
fn private_dir() -> Result<PathBuf, String> {
    use std::os::unix::fs::{DirBuilderExt as _, MetadataExt as _, PermissionsExt as _};
    let uid = std::fs::metadata("/proc/self")
        .map_err(|e| format!("cannot read /proc/self: {e}"))?
        .uid();
    let dir = std::env::temp_dir().join(format!("replica-ssg-runtime-{uid}"));
    match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(format!("cannot create {}: {e}", dir.display())),
    }
    let meta = std::fs::symlink_metadata(&dir)
        .map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    if !meta.is_dir() || meta.uid() != uid || meta.permissions().mode() & 0o777 != 0o700 {
        return Err(format!(
            "{} is not a folder of this user with mode 0700",
            dir.display()
        ));
    }
    Ok(dir)
}

#[cfg(not(unix))]
fn private_dir() -> Result<PathBuf, String> {
    Err("not a Unix system".to_owned())
}
