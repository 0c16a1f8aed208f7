//! `render --verify`: checks, without rendering and without a GPU, that every frame the same
//! command line would render is complete and consistent: the sequence folder exists, no render
//! holds its lock, `_render.json` records the settings of the command line (and, with
//! `--renderer cpu|gpu`, that renderer), `_info.txt` is the one those settings write, and every
//! frame has its whole record in `_frames.jsonl`, its six files with the recorded sizes, and
//! the camera path's `pose.txt` ([`encode::frame_problem`]); with `--checksums`, also that every
//! file has the CRC-32 its record gives ([`encode::checksum_problem`]: reads every byte).

use std::collections::BTreeMap;
use std::io::Write as _;

use renderer::backend::RendererChoice;
use schema::layout::DatasetLayout;
use schema::render_manifest::{FrameLog, RENDERER_CPU, RENDERER_GPU, RenderSettings};
use schema::sequence::{SequenceInfo, pose_txt};

use super::encode::{self, FrameProblem};
use super::{RenderCommandConfig, RenderCommandError, batch, expected_settings, guard, plan};

/// How many examples of each kind of problem the report lists.
pub const EXAMPLES: usize = 5;

/// What [`verify`] found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VerifyReport {
    /// Scenes checked.
    pub scenes: usize,
    /// Frames checked.
    pub frames: usize,
    /// Frames complete and consistent.
    pub complete_frames: usize,
    /// Bytes of the complete frames' files.
    pub bytes: u64,
    /// The renderer each scene's manifest records, by renderer (`cpu`, `gpu`): scene count.
    pub renderers: BTreeMap<String, usize>,
    /// Problems by kind (scene problems first, then frame problems; the kind is a fixed phrase
    /// such as "frames with a file missing"): how many, and the first [`EXAMPLES`].
    pub problems: BTreeMap<(bool, &'static str), (usize, Vec<String>)>,
}

impl VerifyReport {
    fn problem(&mut self, kind: &'static str, example: String) {
        let frame_problem = kind.starts_with("frames ");
        let entry = self.problems.entry((frame_problem, kind)).or_default();
        entry.0 += 1;
        if entry.1.len() < EXAMPLES {
            entry.1.push(example);
        }
    }

    /// Whether nothing is missing or inconsistent.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.problems.is_empty()
    }
}

/// The kind of a frame's problem, as the report names it.
fn frame_kind(problem: &FrameProblem) -> &'static str {
    match problem {
        FrameProblem::NoRecord => "frames without a record in _frames.jsonl (not rendered)",
        FrameProblem::Missing(_) => "frames with a file missing",
        FrameProblem::Size { .. } => "frames with a file of another size than recorded",
        FrameProblem::Pose => "frames whose pose.txt is not the camera path's",
        FrameProblem::Checksum(_) => "frames with a file of another CRC-32 than recorded",
    }
}

/// Checks every scene and frame `config` covers (as a render with the same arguments would).
///
/// # Errors
/// [`RenderCommandError`] for what stops the check itself: no scene folders, a scene without
/// keyframes or with unusable ones.
pub fn verify(config: &RenderCommandConfig) -> Result<VerifyReport, RenderCommandError> {
    let work = batch::plan_work(config)?;
    let mut report = VerifyReport::default();
    for settings in &work {
        let scene = settings.scene.as_str();
        let layout = DatasetLayout::detect(&settings.dataset);
        let (trajectory, trajectory_hash) = plan(settings)?;
        let num_frames = trajectory.num_frames();
        let range = settings
            .frames
            .resolve(num_frames)
            .map_err(RenderCommandError::Frames)?;
        report.scenes += 1;
        report.frames += range.len();
        let dir = layout.sequence_dir(scene);
        if !dir.is_dir() {
            report.problem(
                "scenes without a sequence folder",
                format!("{scene}: no {} ({} frames)", dir.display(), range.len()),
            );
            continue;
        }
        // A render holding the lock (shared or not) is still writing the folder.
        if let Ok(file) = std::fs::File::open(dir.join(guard::LOCK_FILE_NAME))
            && matches!(file.try_lock(), Err(std::fs::TryLockError::WouldBlock))
        {
            report.problem(
                "scenes a render is still writing",
                format!("{scene}: {} is held", guard::LOCK_FILE_NAME),
            );
        }
        let log = match FrameLog::read(&dir.join(FrameLog::FILE_NAME)) {
            Ok((log, _cut)) => log,
            Err(error) => {
                report.problem(
                    "scenes with an unreadable _frames.jsonl",
                    format!("{scene}: {}", schema::error::display_chain(&error)),
                );
                FrameLog::default()
            }
        };
        let manifest_path = dir.join(RenderSettings::FILE_NAME);
        let expected = expected_settings(settings, &layout, num_frames, trajectory_hash);
        match RenderSettings::read_if_exists(&manifest_path) {
            Err(error) => report.problem(
                "scenes with an unreadable _render.json",
                format!("{scene}: {}", schema::error::display_chain(&error)),
            ),
            Ok(None) => report.problem(
                "scenes without _render.json",
                format!("{scene}: no {}", manifest_path.display()),
            ),
            Ok(Some(manifest)) => {
                let mut differences = manifest.differences(&expected);
                differences.retain(|name| *name != "renderer");
                if !differences.is_empty() {
                    report.problem(
                        "scenes whose _render.json records other settings",
                        format!(
                            "{scene}: {} differ from this command line",
                            differences.join(", ")
                        ),
                    );
                }
                let wanted = match settings.renderer {
                    RendererChoice::Auto => None,
                    RendererChoice::Cpu => Some(RENDERER_CPU),
                    RendererChoice::Gpu => Some(RENDERER_GPU),
                };
                match (manifest.renderer.as_deref(), wanted) {
                    // Nothing drawn yet (a `--poses-only` folder): its frames are reported.
                    (None, _) if log.frames.is_empty() => {}
                    (None, _) => report.problem(
                        "scenes whose _render.json does not record the renderer",
                        format!(
                            "{scene}: written by an older toolkit, the renderer of its frames is \
                             unknown; render it again with --overwrite"
                        ),
                    ),
                    (Some(found), Some(wanted)) if found != wanted => report.problem(
                        "scenes drawn by another renderer",
                        format!("{scene}: drawn by {found}, --renderer {wanted} asked"),
                    ),
                    (Some(found), _) => {
                        *report.renderers.entry(found.to_owned()).or_default() += 1;
                    }
                }
            }
        }
        let info_path = dir.join(SequenceInfo::FILE_NAME);
        let info_text = SequenceInfo::new(settings.intrinsics(), num_frames).to_text();
        match std::fs::read_to_string(&info_path) {
            Err(_) => report.problem(
                "scenes without _info.txt",
                format!("{scene}: no {}", info_path.display()),
            ),
            Ok(text) if text != info_text => report.problem(
                "scenes whose _info.txt is not the one of these settings",
                format!("{scene}: {}", info_path.display()),
            ),
            Ok(_) => {}
        }
        for frame in range {
            let pose_text = pose_txt(&trajectory.published_pose_of_frame(frame));
            let problem = encode::frame_problem(&dir, frame, &pose_text, &log).or_else(|| {
                config
                    .checksums
                    .then(|| encode::checksum_problem(&dir, frame, &log))
                    .flatten()
            });
            match problem {
                Some(problem) => {
                    report.problem(
                        frame_kind(&problem),
                        format!("{scene} frame {frame}: {problem}"),
                    );
                }
                None => {
                    report.complete_frames += 1;
                    report.bytes += log.frames[&frame].files.values().sum::<u64>();
                }
            }
        }
    }
    Ok(report)
}

/// Verifies and prints the report: one summary line when complete, else every kind of
/// problem with its count and first examples.
///
/// # Errors
/// [`RenderCommandError::Incomplete`] when anything is missing or inconsistent, or the errors
/// of [`verify`].
pub fn run(config: &RenderCommandConfig) -> anyhow::Result<()> {
    let report = verify(config)?;
    let mut out = crate::config::stdout();
    let share = config
        .shard
        .map(|shard| format!(" of shard {shard}"))
        .unwrap_or_default();
    if report.is_complete() {
        let renderers: Vec<String> = report
            .renderers
            .iter()
            .map(|(name, scenes)| format!("{name} ({scenes} scenes)"))
            .collect();
        writeln!(
            out,
            "verified {} scenes, {} frames{share} ({} files, {:.1} MB): complete and consistent; \
             drawn by {}{}",
            report.scenes,
            report.frames,
            report.complete_frames * encode::FRAME_SUFFIXES.len(),
            report.bytes as f64 / 1e6,
            renderers.join(", "),
            if config.checksums {
                "; every file has its recorded CRC-32"
            } else {
                ""
            }
        )?;
        out.flush()?;
        return Ok(());
    }
    writeln!(
        out,
        "checked {} scenes, {} frames{share}: {} frames complete",
        report.scenes, report.frames, report.complete_frames
    )?;
    for ((_, kind), (count, examples)) in &report.problems {
        let more = count - examples.len();
        writeln!(
            out,
            "{count} {kind}: {}{}",
            examples.join("; "),
            if more > 0 {
                format!("; and {more} more")
            } else {
                String::new()
            }
        )?;
    }
    out.flush()?;
    let problems: usize = report.problems.values().map(|(count, _)| count).sum();
    Err(RenderCommandError::Incomplete(format!(
        "render --verify: {} of {} frames are not complete ({problems} problems, listed above)",
        report.frames - report.complete_frames,
        report.frames
    ))
    .into())
}
