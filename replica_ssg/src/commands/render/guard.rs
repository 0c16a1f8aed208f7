//! One writer per sequence: the advisory lock on `sequence/.render.lock` and the settings
//! manifest `_render.json` (`schema::render_manifest`).
//!
//! A run first takes the lock exclusively (at once or not at all), compares its settings with
//! the manifest (refusing other settings unless `--overwrite`) and writes the manifest; then,
//! without `--overwrite`, it holds the lock shared for the rest of the run, so that shards of
//! one sequence with the same settings (`--frames` slices of a job array) run side by side while
//! a run with other settings, or with `--overwrite`, fails at once. With `--overwrite` the lock
//! stays exclusive until the run ends.
//!
//! The renderer (`cpu` or `gpu`) is one of the settings: a run or shard drawing with the other
//! renderer is refused like one of another size. A manifest without it (written before it was
//! recorded) is accepted only while no frame is recorded in `_frames.jsonl`; over recorded frames
//! it is refused (unknown is not the same), and `--overwrite` renders them again. A
//! `--poses-only` run draws nothing: it keeps the renderer the manifest records.

use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use schema::render_manifest::{FrameLog, RenderSettings};

use super::RenderCommandError;

/// The lock file's name inside `sequence/`.
pub const LOCK_FILE_NAME: &str = ".render.lock";

/// How long a run waits for another run to finish writing the manifest (the only time the lock
/// is held exclusively by a run without `--overwrite`).
const MANIFEST_WAIT: Duration = Duration::from_secs(2);

/// The lock of a sequence folder, held until dropped.
#[derive(Debug)]
pub struct SequenceLock {
    _file: File,
}

fn busy(path: &Path, detail: &str) -> RenderCommandError {
    RenderCommandError::Sequence(format!(
        "{}: another render is writing this sequence ({detail}); wait for it to finish or \
         render into another dataset root",
        path.display()
    ))
}

fn changed(
    manifest: &Path,
    existing: &RenderSettings,
    settings: &RenderSettings,
    differences: &[&str],
) -> RenderCommandError {
    let renderer = if differences.contains(&"renderer") && existing.renderer.is_none() {
        format!(
            "; it does not record which renderer drew its frames (written by an older toolkit), \
             and this run draws with the {} one (CPU and GPU frames differ on a few silhouette \
             pixels, so they are not mixed)",
            settings.renderer.as_deref().unwrap_or("unknown")
        )
    } else if differences.contains(&"renderer") {
        format!(
            "; its frames were drawn by the {} renderer, this run draws with the {} one (their \
             frames differ on a few silhouette pixels, so they are not mixed)",
            existing.renderer.as_deref().unwrap_or("unknown"),
            settings.renderer.as_deref().unwrap_or("unknown")
        )
    } else {
        String::new()
    };
    RenderCommandError::Sequence(format!(
        "{} records other settings ({}){renderer}; pass --overwrite to render over the sequence, \
         or choose another dataset root",
        manifest.display(),
        differences.join(", ")
    ))
}

/// The settings this run records, given the manifest's: a `--poses-only` run (no renderer)
/// keeps the manifest's renderer, and a manifest without one is taken over while no frame is
/// recorded in the sequence's frame log. Refuses other settings unless `overwrite`.
fn reconcile(
    dir: &Path,
    manifest_path: &Path,
    existing: &RenderSettings,
    settings: &RenderSettings,
    overwrite: bool,
) -> Result<RenderSettings, RenderCommandError> {
    let mut settings = settings.clone();
    if settings.renderer.is_none() {
        settings.renderer.clone_from(&existing.renderer);
    }
    let mut differences = existing.differences(&settings);
    if existing.renderer.is_none() && differences.contains(&"renderer") {
        let (log, _) = FrameLog::read(&dir.join(FrameLog::FILE_NAME)).map_err(Box::new)?;
        if log.frames.is_empty() {
            differences.retain(|name| *name != "renderer");
        }
    }
    if !differences.is_empty() && !overwrite {
        return Err(changed(manifest_path, existing, &settings, &differences));
    }
    Ok(settings)
}

/// Takes the lock of `dir` and checks or writes the manifest for `settings`.
///
/// # Errors
/// Another run holds the lock incompatibly, the manifest records other settings (without
/// `overwrite`), or a file cannot be read or written.
pub fn acquire(
    dir: &Path,
    settings: &RenderSettings,
    overwrite: bool,
) -> Result<SequenceLock, RenderCommandError> {
    let lock_path = dir.join(LOCK_FILE_NAME);
    let manifest_path = dir.join(RenderSettings::FILE_NAME);
    let io = |path: &PathBuf| {
        let path = path.clone();
        move |source| RenderCommandError::Io { path, source }
    };
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(io(&lock_path))?;
    match file.try_lock() {
        Ok(()) => {
            let settings = match RenderSettings::read_if_exists(&manifest_path).map_err(Box::new)? {
                Some(existing) => reconcile(dir, &manifest_path, &existing, settings, overwrite)?,
                None => settings.clone(),
            };
            settings.write(&manifest_path).map_err(Box::new)?;
            if overwrite {
                return Ok(SequenceLock { _file: file });
            }
            file.unlock().map_err(io(&lock_path))?;
            shared(file, &lock_path, &manifest_path, &settings)
        }
        Err(TryLockError::WouldBlock) => {
            if overwrite {
                return Err(busy(&lock_path, "--overwrite needs the sequence to itself"));
            }
            shared(file, &lock_path, &manifest_path, settings)
        }
        Err(TryLockError::Error(source)) => Err(RenderCommandError::Io {
            path: lock_path,
            source,
        }),
    }
}

/// Holds `file` shared once the manifest (written by whoever holds or held the lock) records
/// `settings` (any renderer for a `--poses-only` run, whose `settings.renderer` is `None`).
fn shared(
    file: File,
    lock_path: &Path,
    manifest_path: &Path,
    settings: &RenderSettings,
) -> Result<SequenceLock, RenderCommandError> {
    let started = Instant::now();
    loop {
        match file.try_lock_shared() {
            Ok(()) => break,
            Err(TryLockError::WouldBlock) if started.elapsed() < MANIFEST_WAIT => {
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(TryLockError::WouldBlock) => {
                return Err(busy(lock_path, "it renders with --overwrite"));
            }
            Err(TryLockError::Error(source)) => {
                return Err(RenderCommandError::Io {
                    path: lock_path.to_path_buf(),
                    source,
                });
            }
        }
    }
    match RenderSettings::read_if_exists(manifest_path).map_err(Box::new)? {
        Some(existing)
            if existing.differences(settings).is_empty()
                || (settings.renderer.is_none()
                    && existing.differences(settings) == ["renderer"]) =>
        {
            Ok(SequenceLock { _file: file })
        }
        Some(existing) => Err(busy(
            lock_path,
            &format!(
                "with other settings: {}",
                existing.differences(settings).join(", ")
            ),
        )),
        None => Err(busy(lock_path, "it has not written its manifest")),
    }
}
