//! The `render` command over a dataset: one scene (`--scene`), every scene (`--all-scenes`), a
//! job array task's share of them (`--shard I/N`, [`super::shard`]); the plan of the scenes and
//! frames is also what `--verify` checks ([`super::verify`]). Each scene's part is an ordinary [`render`] of a
//! frame range, with its lock and manifest (`guard.rs`), so shards of one sequence write it side
//! by side exactly as `--frames` slices do.

use std::io::Write as _;

use schema::layout::DatasetLayout;

use super::shard::{self, Shard};
use super::{
    FrameRange, RenderArgs, RenderCommandError, RenderConfig, plan_trajectory, print_summary,
    render,
};
use crate::config::ConfigError;

/// What `replica-ssg render` does.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderCommandConfig {
    /// The settings every scene is rendered with; `render.scene` is the one scene (empty with
    /// `all_scenes`).
    pub render: RenderConfig,
    /// Every scene folder of the dataset, in name order (`--all-scenes`; implied by `--shard`
    /// and `--verify` without `--scene`).
    pub all_scenes: bool,
    /// The job array task this is (`--shard`).
    pub shard: Option<Shard>,
    /// Frames per chunk of the shard assignment, at least 1.
    pub shard_chunk: usize,
    /// Check the rendered frames instead of rendering.
    pub verify: bool,
    /// With `verify`: compare every file's CRC-32 with the frame log's.
    pub checksums: bool,
}

impl RenderCommandConfig {
    /// Renders `config`'s one scene as configured.
    #[must_use]
    pub fn scene(config: RenderConfig) -> Self {
        Self {
            render: config,
            all_scenes: false,
            shard: None,
            shard_chunk: shard::DEFAULT_SHARD_CHUNK,
            verify: false,
            checksums: false,
        }
    }
}

impl TryFrom<RenderArgs> for RenderCommandConfig {
    type Error = ConfigError;

    fn try_from(args: RenderArgs) -> Result<Self, ConfigError> {
        if args.shard_chunk == 0 {
            return Err(ConfigError::new("--shard-chunk 0", "at least 1 frame"));
        }
        let shard = args
            .shard
            .map(|spec| {
                spec.resolve(|name| {
                    std::env::var_os(name).map(|value| value.to_string_lossy().into_owned())
                })
            })
            .transpose()?;
        Ok(Self {
            render: args.settings_for(args.scene.as_deref())?,
            all_scenes: args.scene.is_none(),
            shard,
            shard_chunk: args.shard_chunk,
            verify: args.verify,
            checksums: args.checksums,
        })
    }
}

/// The scenes `config` covers, each with its settings, and (for `--all-scenes` and `--shard`)
/// its frame count. Errors first: a scene without keyframes stops the run before anything is
/// rendered.
fn scenes(config: &RenderCommandConfig) -> Result<Vec<RenderConfig>, RenderCommandError> {
    if !config.all_scenes {
        return Ok(vec![config.render.clone()]);
    }
    let layout = DatasetLayout::detect(&config.render.dataset);
    let names = layout.scenes_on_disk().map_err(Box::new)?;
    if names.is_empty() {
        return Err(RenderCommandError::NoScenes {
            path: layout.data_dir(),
        });
    }
    names
        .into_iter()
        .map(|scene| {
            let mut settings = config.render.clone();
            settings.scene = scene;
            settings.check()?;
            Ok(settings)
        })
        .collect()
}

/// What `config` asks for, scene by scene: the settings of each scene with the frames it
/// covers (all of them, `--frames`, or the shard's share; a scene outside the share is left
/// out), in scene name order.
///
/// # Errors
/// [`RenderCommandError`] for a dataset without scene folders, a bad scene name, a scene
/// without keyframes or unusable keyframes.
pub fn plan_work(config: &RenderCommandConfig) -> Result<Vec<RenderConfig>, RenderCommandError> {
    let scenes = scenes(config)?;
    // Every scene's path is planned first, so that a scene without keyframes stops the run
    // before anything is rendered; the frame counts are what the shards split.
    let counts = scenes
        .iter()
        .map(|settings| {
            Ok((
                settings.scene.clone(),
                plan_trajectory(settings)?.num_frames(),
            ))
        })
        .collect::<Result<Vec<_>, RenderCommandError>>()?;
    let Some(shard) = config.shard else {
        return Ok(scenes);
    };
    let share = shard::assign(&counts, shard, config.shard_chunk);
    Ok(share
        .into_iter()
        .filter_map(|(scene, range)| {
            let mut settings = scenes.iter().find(|s| s.scene == scene)?.clone();
            settings.frames = FrameRange {
                start: range.start,
                end: Some(range.end),
            };
            Some(settings)
        })
        .collect())
}

/// Renders each scene's part in turn, printing a line per scene and one for the whole share.
///
/// # Errors
/// Any [`RenderCommandError`].
pub fn run(config: &RenderCommandConfig) -> anyhow::Result<()> {
    let work = plan_work(config)?;
    let mut out = crate::config::stdout();
    if let Some(shard) = config.shard {
        if work.is_empty() {
            writeln!(
                out,
                "shard {shard}: no frames (fewer chunks of {} frames than shards)",
                config.shard_chunk
            )?;
            out.flush()?;
            return Ok(());
        }
        let parts: Vec<String> = work
            .iter()
            .map(|s| format!("{} {}", s.scene, s.frames))
            .collect();
        writeln!(out, "shard {shard}: {}", parts.join(", "))?;
        out.flush()?;
    }
    drop(out);
    let (mut rendered, mut skipped, mut seconds) = (0, 0, 0.0);
    for settings in &work {
        let summary = render(settings)?;
        print_summary(settings, &summary)?;
        rendered += summary.rendered;
        skipped += summary.skipped;
        seconds += summary.seconds;
    }
    if config.all_scenes || config.shard.is_some() {
        let mut out = crate::config::stdout();
        let what = config
            .shard
            .map_or_else(|| "all scenes".to_owned(), |shard| format!("shard {shard}"));
        writeln!(
            out,
            "{what}: {} scene(s), rendered {rendered} frames, skipped {skipped} complete; \
             {seconds:.1} s rendering",
            work.len()
        )?;
        out.flush()?;
    }
    Ok(())
}
