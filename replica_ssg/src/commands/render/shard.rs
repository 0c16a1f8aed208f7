//! `--shard I/N`: a deterministic share of a dataset's frames for task `I` of a job array of `N`
//! tasks (docs/cluster.md), computed by every task alone from the scene list and frame counts.
//!
//! Every scene's frames (scenes in name order) are cut into chunks of `--shard-chunk` frames
//! (the last chunk of a scene may be shorter); the (scene, chunk) pairs, in that order, make one
//! line of `F` frames in all. Shard `i` takes the pairs whose first frame, counted along that
//! line, falls in `[i F / N, (i + 1) F / N)`: a contiguous run of pairs. So the shares are
//! disjoint, cover every frame, and each holds `F / N` frames give or take less than one chunk;
//! and each shard touches as few scenes as it can (about one scene per `F / N` frames, plus one),
//! loading each scene's meshes and textures once. Round-robin over the pairs would balance scenes
//! of unequal cost but would make every shard load nearly every scene.

use std::ops::Range;
use std::str::FromStr;

use crate::config::ConfigError;

/// Default of `--shard-chunk`: frames per chunk (shares start and end on multiples of it within
/// a scene).
pub const DEFAULT_SHARD_CHUNK: usize = 100;

/// The environment variables that give a task's index, in the order they are looked at:
/// Slurm job arrays, Kubernetes Indexed Jobs, AWS Batch array jobs. The first one set wins.
pub const INDEX_VARIABLES: [&str; 3] = [
    "SLURM_ARRAY_TASK_ID",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
];

/// Which task of the array this is, as given on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardIndex {
    /// `--shard I/N`.
    Given(usize),
    /// `--shard auto/N`: from the first of [`INDEX_VARIABLES`] that is set.
    FromEnvironment,
}

/// `--shard I/N` or `--shard auto/N`, as parsed (the index not yet looked up).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardSpec {
    /// The task's index.
    pub index: ShardIndex,
    /// The number of tasks, at least 1.
    pub count: usize,
}

impl FromStr for ShardSpec {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let expected = "expected I/N (I from 0 to N - 1) or auto/N (I from SLURM_ARRAY_TASK_ID, \
                        JOB_COMPLETION_INDEX or AWS_BATCH_JOB_ARRAY_INDEX)";
        let Some((index, count)) = text.split_once('/') else {
            return Err(format!("shard {text:?}: {expected}"));
        };
        let count: usize = count.trim().parse().map_err(|_| {
            format!("shard {text:?}: N {count:?} is not a whole number; {expected}")
        })?;
        if count == 0 {
            return Err(format!("shard {text:?}: N must be at least 1"));
        }
        let index = if index.trim() == "auto" {
            ShardIndex::FromEnvironment
        } else {
            let index: usize = index.trim().parse().map_err(|_| {
                format!("shard {text:?}: I {index:?} is not a whole number or `auto`; {expected}")
            })?;
            if index >= count {
                return Err(format!(
                    "shard {text:?}: I must be below N (shards are numbered from 0 to {})",
                    count - 1
                ));
            }
            ShardIndex::Given(index)
        };
        Ok(Self { index, count })
    }
}

/// A task of a job array of `count` tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index, below `count`.
    pub index: usize,
    /// Number of tasks.
    pub count: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl ShardSpec {
    /// The shard, looking the index up with `env` (the process environment in the CLI) when
    /// the spec says `auto`.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the variable: none of [`INDEX_VARIABLES`] is set, or the first
    /// one set is not a whole number below `count`.
    pub fn resolve(&self, env: impl Fn(&str) -> Option<String>) -> Result<Shard, ConfigError> {
        let count = self.count;
        let index = match self.index {
            ShardIndex::Given(index) => index,
            ShardIndex::FromEnvironment => {
                let Some((name, value)) = INDEX_VARIABLES
                    .iter()
                    .find_map(|name| env(name).map(|value| (*name, value)))
                else {
                    return Err(ConfigError::new(
                        format!("--shard auto/{count}"),
                        format!(
                            "one of {} to be set (run it as a task of a job array, or pass \
                             --shard I/{count})",
                            INDEX_VARIABLES.join(", ")
                        ),
                    ));
                };
                let expected = || {
                    format!(
                        "a whole number from 0 to {} (indices are 0-based: with Slurm use \
                         --array=0-{})",
                        count - 1,
                        count - 1
                    )
                };
                let index: usize = value.trim().parse().map_err(|_| {
                    ConfigError::new(
                        format!("--shard auto/{count} with {name}={value:?}"),
                        expected(),
                    )
                })?;
                if index >= count {
                    return Err(ConfigError::new(
                        format!("--shard auto/{count} with {name}={index}"),
                        expected(),
                    ));
                }
                index
            }
        };
        Ok(Shard { index, count })
    }
}

/// The frames of `scenes` (name and frame count, in the order given, which every shard must
/// share: the CLI sorts by name) that `shard` renders, as one frame range per scene it touches,
/// in scene order; chunks of `chunk` frames (at least 1). See the module documentation.
#[must_use]
pub fn assign(
    scenes: &[(String, usize)],
    shard: Shard,
    chunk: usize,
) -> Vec<(String, Range<usize>)> {
    let chunk = chunk.max(1);
    let total: u128 = scenes.iter().map(|(_, n)| *n as u128).sum();
    if total == 0 {
        return Vec::new();
    }
    let owner = |global_start: u128| -> usize {
        // floor(start * N / F) < N because start < F; fits usize because N does.
        usize::try_from(global_start * shard.count as u128 / total).unwrap_or(usize::MAX)
    };
    let mut out: Vec<(String, Range<usize>)> = Vec::new();
    let mut offset: u128 = 0;
    for (scene, frames) in scenes {
        // Shares are contiguous, so the first and last chunk of this shard in the scene bound
        // its range: find them by bisection over the scene's chunks (owners never decrease).
        let num_chunks = frames.div_ceil(chunk);
        let first_owned = partition_point(num_chunks, |c| {
            owner(offset + (c * chunk) as u128) < shard.index
        });
        let end_owned = partition_point(num_chunks, |c| {
            owner(offset + (c * chunk) as u128) <= shard.index
        });
        if first_owned < end_owned {
            let start = first_owned * chunk;
            let end = (end_owned * chunk).min(*frames);
            out.push((scene.clone(), start..end));
        }
        offset += *frames as u128;
    }
    out
}

/// The first `c` in `0..n` for which `pred(c)` is false (`pred` true then false along `0..n`).
fn partition_point(n: usize, pred: impl Fn(usize) -> bool) -> usize {
    let (mut lo, mut hi) = (0, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenes(counts: &[usize]) -> Vec<(String, usize)> {
        counts
            .iter()
            .enumerate()
            .map(|(i, &n)| (format!("scene_{i}"), n))
            .collect()
    }

    /// Every frame of every scene with the shard that renders it (panics on a frame given twice).
    fn owners(scenes: &[(String, usize)], count: usize, chunk: usize) -> Vec<Vec<Option<usize>>> {
        let mut owners: Vec<Vec<Option<usize>>> =
            scenes.iter().map(|(_, n)| vec![None; *n]).collect();
        for index in 0..count {
            for (scene, range) in assign(scenes, Shard { index, count }, chunk) {
                let s = scenes
                    .iter()
                    .position(|(name, _)| *name == scene)
                    .expect("known");
                for frame in range {
                    assert_eq!(owners[s][frame], None, "{scene} frame {frame} given twice");
                    owners[s][frame] = Some(index);
                }
            }
        }
        owners
    }

    #[test]
    fn shares_are_disjoint_covering_contiguous_and_balanced_within_a_chunk() {
        // The published frame counts of the 18 scenes (docs/replica-format.md section 6.2) and
        // small odd cases: more shards than chunks, chunks larger than scenes, one frame each.
        let published = [
            8997, 3600, 3600, 3599, 3601, 3603, 3596, 3599, 3598, 3600, 3601, 3598, 3602, 3602,
            3600, 3601, 3599, 3602,
        ];
        let cases: Vec<(Vec<usize>, usize, usize)> = vec![
            (published.to_vec(), 8, DEFAULT_SHARD_CHUNK),
            (published.to_vec(), 100, DEFAULT_SHARD_CHUNK),
            (published.to_vec(), 7, 1),
            (vec![7, 5, 9], 3, 2),
            (vec![7, 5, 9], 40, 2),
            (vec![3, 1, 2], 2, 10),
            (vec![1, 1, 1, 1], 4, 1),
            (vec![5], 1, 3),
        ];
        for (counts, count, chunk) in cases {
            let scenes = scenes(&counts);
            let owners = owners(&scenes, count, chunk);
            let total: usize = counts.iter().sum();
            let mut per_shard = vec![0usize; count];
            let mut along = Vec::new();
            for frames in &owners {
                for owner in frames {
                    let owner = owner.expect("every frame is given to a shard");
                    per_shard[owner] += 1;
                    along.push(owner);
                }
            }
            assert!(
                along.windows(2).all(|w| w[0] <= w[1]),
                "shares are contiguous along the scene order ({counts:?}, {count}, {chunk})"
            );
            // Each share's boundaries are chunk starts within less than one chunk after the
            // ideal i F / N, so each share is within one chunk of F / N.
            let ideal = total as f64 / count as f64;
            for (index, &n) in per_shard.iter().enumerate() {
                assert!(
                    (n as f64 - ideal).abs() < chunk as f64,
                    "shard {index} has {n} frames, ideal {ideal} ({counts:?}, {count}, {chunk})"
                );
            }
        }
    }

    #[test]
    fn the_published_dataset_on_32_tasks_as_docs_cluster_md_says() {
        // docs/cluster.md section 2: the 18 scenes in name order (docs/replica-format.md
        // section 6.2), 70,198 frames; 2,193.7 per task, each share within 2,100..=2,203.
        let names = [
            "apartment_0",
            "apartment_1",
            "apartment_2",
            "frl_apartment_0",
            "frl_apartment_1",
            "frl_apartment_2",
            "frl_apartment_3",
            "frl_apartment_4",
            "frl_apartment_5",
            "hotel_0",
            "office_0",
            "office_1",
            "office_2",
            "office_3",
            "office_4",
            "room_0",
            "room_1",
            "room_2",
        ];
        let counts = [
            8997, 3600, 3600, 3599, 3601, 3603, 3596, 3599, 3598, 3600, 3601, 3598, 3602, 3602,
            3600, 3601, 3599, 3602,
        ];
        let scenes: Vec<(String, usize)> = names
            .iter()
            .zip(counts)
            .map(|(name, n)| ((*name).to_owned(), n))
            .collect();
        let share = |index| assign(&scenes, Shard { index, count: 32 }, DEFAULT_SHARD_CHUNK);
        let named = |parts: &[(&str, Range<usize>)]| -> Vec<(String, Range<usize>)> {
            parts
                .iter()
                .map(|(name, range)| ((*name).to_owned(), range.clone()))
                .collect()
        };
        assert_eq!(
            share(4),
            named(&[("apartment_0", 8800..8997), ("apartment_1", 0..2000)])
        );
        assert_eq!(
            share(5),
            named(&[("apartment_1", 2000..3600), ("apartment_2", 0..600)])
        );
        let sizes: Vec<usize> = (0..32)
            .map(|i| share(i).iter().map(|(_, r)| r.len()).sum())
            .collect();
        assert_eq!(sizes.iter().sum::<usize>(), 70_198);
        assert_eq!(
            (sizes.iter().min(), sizes.iter().max()),
            (Some(&2100), Some(&2203))
        );
    }

    #[test]
    fn the_assignment_is_a_function_of_its_inputs_alone() {
        let scenes = scenes(&[250, 130, 401]);
        let shard = Shard { index: 2, count: 5 };
        assert_eq!(assign(&scenes, shard, 50), assign(&scenes, shard, 50));
        // Hand computation: 781 frames; shard 2 of 5 takes the chunks starting (along the line)
        // in [2 * 781 / 5, 3 * 781 / 5) = [312.4, 468.6). Chunk starts: scene_0 at 0, 50, ..
        // 200; scene_1 (from 250) at 250, 300, 350; scene_2 (from 380) at 380, 430, 480, ...
        // So: scene_1's chunk from 350 (its frames 100..130) and scene_2's from 380 and 430
        // (its frames 0..100).
        assert_eq!(
            assign(&scenes, shard, 50),
            vec![
                ("scene_1".to_owned(), 100..130),
                ("scene_2".to_owned(), 0..100)
            ]
        );
    }

    #[test]
    fn specs_parse_and_bad_ones_say_why() {
        assert_eq!(
            "3/8".parse::<ShardSpec>(),
            Ok(ShardSpec {
                index: ShardIndex::Given(3),
                count: 8
            })
        );
        assert_eq!(
            "auto/8".parse::<ShardSpec>(),
            Ok(ShardSpec {
                index: ShardIndex::FromEnvironment,
                count: 8
            })
        );
        for (bad, says) in [
            ("8/8", "below N"),
            ("3", "expected I/N"),
            ("3/0", "at least 1"),
            ("x/4", "not a whole number or `auto`"),
            ("-1/4", "not a whole number"),
            ("1/four", "N \"four\""),
        ] {
            let message = bad.parse::<ShardSpec>().expect_err(bad);
            assert!(message.contains(says), "{bad}: {message}");
        }
    }

    #[test]
    fn the_index_comes_from_the_first_variable_set() {
        let auto = ShardSpec {
            index: ShardIndex::FromEnvironment,
            count: 4,
        };
        let env = |vars: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                vars.iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| (*v).to_owned())
            }
        };
        let shard = |index| Ok(Shard { index, count: 4 });
        assert_eq!(auto.resolve(env(&[("SLURM_ARRAY_TASK_ID", "2")])), shard(2));
        assert_eq!(
            auto.resolve(env(&[("JOB_COMPLETION_INDEX", "1")])),
            shard(1)
        );
        assert_eq!(
            auto.resolve(env(&[("AWS_BATCH_JOB_ARRAY_INDEX", "3")])),
            shard(3)
        );
        // Slurm first, then Kubernetes, then AWS Batch.
        assert_eq!(
            auto.resolve(env(&[
                ("AWS_BATCH_JOB_ARRAY_INDEX", "3"),
                ("JOB_COMPLETION_INDEX", "1"),
                ("SLURM_ARRAY_TASK_ID", "0"),
            ])),
            shard(0)
        );
        // An explicit index ignores the environment.
        let given = ShardSpec {
            index: ShardIndex::Given(1),
            count: 4,
        };
        assert_eq!(
            given.resolve(env(&[("SLURM_ARRAY_TASK_ID", "x")])),
            shard(1)
        );
        let message = auto.resolve(env(&[])).expect_err("none set").to_string();
        assert!(message.contains("SLURM_ARRAY_TASK_ID"), "{message}");
        let message = auto
            .resolve(env(&[("JOB_COMPLETION_INDEX", "one")]))
            .expect_err("not a number")
            .to_string();
        assert!(
            message.contains("JOB_COMPLETION_INDEX=\"one\""),
            "{message}"
        );
        let message = auto
            .resolve(env(&[("SLURM_ARRAY_TASK_ID", "4")]))
            .expect_err("too large")
            .to_string();
        assert!(
            message.contains("SLURM_ARRAY_TASK_ID=4") && message.contains("--array=0-3"),
            "{message}"
        );
    }
}
