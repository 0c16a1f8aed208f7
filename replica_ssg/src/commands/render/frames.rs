//! `--frames A..B`: which frames of a sequence a run renders (so that a batch scheduler, e.g. a
//! Slurm job array, can shard a scene).

use std::ops::Range;
use std::str::FromStr;

/// A half-open frame range as given on the command line: `A..B`, `A..` (to the end), `..B`
/// (from 0), `A..=B` (inclusive) or a single frame `N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame.
    pub start: usize,
    /// One past the last frame; `None` means the end of the sequence.
    pub end: Option<usize>,
}

/// The most frames one run renders or writes poses for (the published sequences have 3,599 and
/// 8,999): a longer range is an error asking for `--frames`, so that a sequence of up to 10^12
/// frames never drives an allocation of its whole length.
pub const MAX_FRAMES_PER_RUN: usize = 10_000_000;

impl FrameRange {
    /// All frames.
    pub const ALL: Self = Self {
        start: 0,
        end: None,
    };

    /// The frames of a sequence of `num_frames` frames this range selects: the end is clamped
    /// to the sequence (so the last shard of a job array may ask for more).
    ///
    /// # Errors
    /// A message when the range starts at or after the end of the sequence, or selects more
    /// than [`MAX_FRAMES_PER_RUN`] frames.
    pub fn resolve(&self, num_frames: usize) -> Result<Range<usize>, String> {
        let end = self.end.unwrap_or(num_frames).min(num_frames);
        if self.start >= end {
            return Err(format!(
                "frames {self} select nothing: the sequence has frames 0..{num_frames}"
            ));
        }
        if end - self.start > MAX_FRAMES_PER_RUN {
            return Err(format!(
                "frames {self} select {} frames of the sequence's {num_frames}: one run renders \
                 at most {MAX_FRAMES_PER_RUN} frames (the limit); pass --frames A..B to render \
                 a slice",
                end - self.start
            ));
        }
        Ok(self.start..end)
    }
}

impl std::fmt::Display for FrameRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.end {
            Some(end) => write!(f, "{}..{end}", self.start),
            None => write!(f, "{}..", self.start),
        }
    }
}

impl FromStr for FrameRange {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let number = |part: &str, what: &str| -> Result<usize, String> {
            part.trim().parse::<usize>().map_err(|_| {
                format!(
                    "frame range {text:?}: {what} {part:?} is not a non-negative integer \
                     (expected A..B, A.., ..B, A..=B or N)"
                )
            })
        };
        let range = if let Some((a, b)) = text.split_once("..=") {
            let start = if a.trim().is_empty() {
                0
            } else {
                number(a, "start")?
            };
            let last = number(b, "end")?;
            let end = last
                .checked_add(1)
                .ok_or_else(|| format!("frame range {text:?}: the end {last} is too large"))?;
            Self {
                start,
                end: Some(end),
            }
        } else if let Some((a, b)) = text.split_once("..") {
            let start = if a.trim().is_empty() {
                0
            } else {
                number(a, "start")?
            };
            let end = if b.trim().is_empty() {
                None
            } else {
                Some(number(b, "end")?)
            };
            Self { start, end }
        } else {
            let frame = number(text, "frame")?;
            let end = frame
                .checked_add(1)
                .ok_or_else(|| format!("frame range {text:?}: frame {frame} is too large"))?;
            Self {
                start: frame,
                end: Some(end),
            }
        };
        if let Some(end) = range.end
            && end <= range.start
        {
            return Err(format!(
                "frame range {text:?} is empty: the end must be greater than the start"
            ));
        }
        Ok(range)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_form() {
        let p = |s: &str| s.parse::<FrameRange>();
        assert_eq!(
            p("10..20"),
            Ok(FrameRange {
                start: 10,
                end: Some(20)
            })
        );
        assert_eq!(
            p("10.."),
            Ok(FrameRange {
                start: 10,
                end: None
            })
        );
        assert_eq!(
            p("..20"),
            Ok(FrameRange {
                start: 0,
                end: Some(20)
            })
        );
        assert_eq!(
            p("10..=19"),
            Ok(FrameRange {
                start: 10,
                end: Some(20)
            })
        );
        assert_eq!(
            p("7"),
            Ok(FrameRange {
                start: 7,
                end: Some(8)
            })
        );
        assert!(p("5..5").is_err());
        assert!(p("a..3").is_err());
        assert!(p("-1..3").is_err());
    }

    #[test]
    fn resolve_clamps_the_end() {
        let r = FrameRange {
            start: 3000,
            end: Some(4000),
        };
        assert_eq!(r.resolve(3599), Ok(3000..3599));
        assert!(
            FrameRange {
                start: 3599,
                end: None
            }
            .resolve(3599)
            .is_err()
        );
        assert_eq!(FrameRange::ALL.resolve(10), Ok(0..10));
    }

    #[test]
    fn huge_ranges_are_errors_not_panics() {
        // usize::MAX as an inclusive end or a single frame overflowed `+ 1` before.
        let max = usize::MAX;
        assert!(format!("..={max}").parse::<FrameRange>().is_err());
        assert!(max.to_string().parse::<FrameRange>().is_err());
        // A whole sequence of 10^11 frames is refused with the limit named; a slice is fine.
        let message = FrameRange::ALL
            .resolve(100_000_000_000)
            .expect_err("too long");
        assert!(message.contains("at most 10000000 frames"), "{message}");
        assert_eq!(
            "0..3"
                .parse::<FrameRange>()
                .expect("range")
                .resolve(100_000_000_000),
            Ok(0..3)
        );
    }
}
