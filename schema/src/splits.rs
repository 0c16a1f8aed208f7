//! `ReplicaSSG/{train,validation,test}_scans.txt`: one scene name per line.

use std::path::Path;

use crate::error::{Result, SchemaError};
use crate::io;

/// A dataset split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Split {
    /// `train_scans.txt`, `2DSG/train.json`.
    Train,
    /// `validation_scans.txt`, `2DSG/val.json`.
    Validation,
    /// `test_scans.txt`, `2DSG/test.json`.
    Test,
}

impl Split {
    /// The three splits in the order `rel.json` lists them.
    pub const ALL: [Self; 3] = [Self::Train, Self::Validation, Self::Test];

    /// The scene list file name inside `ReplicaSSG/`.
    #[must_use]
    pub fn scans_file_name(self) -> &'static str {
        match self {
            Self::Train => "train_scans.txt",
            Self::Validation => "validation_scans.txt",
            Self::Test => "test_scans.txt",
        }
    }

    /// The short name used by the 2D scene graph files: `train`, `val`, `test`.
    #[must_use]
    pub fn short_name(self) -> &'static str {
        match self {
            Self::Train => "train",
            Self::Validation => "val",
            Self::Test => "test",
        }
    }

    /// Parses `train`, `val`/`validation` or `test`.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "train" => Some(Self::Train),
            "val" | "validation" => Some(Self::Validation),
            "test" => Some(Self::Test),
            _ => None,
        }
    }
}

impl std::fmt::Display for Split {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.short_name())
    }
}

/// The scenes of a split, in file order (FROSS runs them in this order).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct SceneList {
    /// Scene names in file order.
    pub scenes: Vec<String>,
    /// Whether the last line ends with a newline (the published `test_scans.txt` and
    /// `validation_scans.txt` do not). Kept so files round-trip byte for byte.
    pub trailing_newline: bool,
}

impl SceneList {
    /// A list written with a trailing newline (none for an empty list, which has no last
    /// line: what the reader gives back for it).
    #[must_use]
    pub fn new(scenes: Vec<String>) -> Self {
        Self {
            trailing_newline: !scenes.is_empty(),
            scenes,
        }
    }

    /// Parses the text; `path` is used in messages. `\r\n` line ends are accepted.
    ///
    /// # Errors
    /// [`SchemaError::TextLine`] for an empty line before the end, or a name that breaks the
    /// scene name rule ([`crate::scene_name::check_scene_name`]).
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let trailing_newline = text.ends_with('\n');
        let body = text.strip_suffix('\n').unwrap_or(text);
        let mut scenes = Vec::new();
        if !body.is_empty() {
            for (index, line) in body.split('\n').enumerate() {
                let line = line.strip_suffix('\r').unwrap_or(line);
                if let Err(rule) = crate::scene_name::check_scene_name(line) {
                    return Err(SchemaError::TextLine {
                        line: index + 1,
                        expected: format!("a scene name ({rule})"),
                        found: line.to_owned(),
                        path: path.to_path_buf(),
                    });
                }
                scenes.push(line.to_owned());
            }
        }
        // An empty list has no last line to end: `"\n"` reads as `""` does, and writes back as
        // `""` (the writer never ends an empty list with a newline).
        Ok(Self {
            trailing_newline: trailing_newline && !scenes.is_empty(),
            scenes,
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// The file's text.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut text = self.scenes.join("\n");
        if self.trailing_newline && !self.scenes.is_empty() {
            text.push('\n');
        }
        text
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`SchemaError::Invalid`] for a name that breaks the scene name rule (so that every file
    /// written here reads back), [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        for (index, scene) in self.scenes.iter().enumerate() {
            if let Err(rule) = crate::scene_name::check_scene_name(scene) {
                return Err(SchemaError::Invalid {
                    place: format!("line {}", index + 1),
                    line_column: None,
                    message: rule,
                    path: path.to_path_buf(),
                });
            }
        }
        io::write_atomic(path, self.to_text().as_bytes())
    }

    /// Whether the list names `scene`.
    #[must_use]
    pub fn contains(&self, scene: &str) -> bool {
        self.scenes.iter().any(|name| name == scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_list_reads_back_equal() {
        // Fuzz crash (annotation_json, input ";\n"): "\n" read as an empty list with a trailing
        // newline, written as "", and read back as a different value.
        let path = Path::new("train_scans.txt");
        for text in ["", "\n"] {
            let list = SceneList::parse(text, path).expect("an empty list");
            assert_eq!(list, SceneList::default());
            assert_eq!(
                SceneList::parse(&list.to_text(), path).expect("again"),
                list
            );
        }
    }

    #[test]
    fn trailing_newline_round_trips() {
        for text in ["a\nb", "a\nb\n", ""] {
            let list = SceneList::parse(text, Path::new("s.txt")).unwrap();
            assert_eq!(list.to_text(), text);
        }
        let list = SceneList::parse("a\r\nb\r\n", Path::new("s.txt")).unwrap();
        assert_eq!(list.scenes, ["a", "b"]);
    }

    #[test]
    fn one_scene_name_rule_for_the_writer_and_the_reader() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("test_scans.txt");
        // Every published name passes.
        let published = [
            "room_0",
            "frl_apartment_0",
            "apartment_1",
            "office_3",
            "hotel_0",
        ];
        let list = SceneList::new(published.iter().map(|s| (*s).to_owned()).collect());
        list.write(&path).expect("write");
        assert_eq!(SceneList::read(&path).expect("read"), list);
        // A name the reader refuses is refused by the writer first (`a b` was written before).
        for bad in ["a b", "", ".x", "-x", "a/b", "a\tb", "\u{e9}"] {
            let list = SceneList::new(vec!["room_0".into(), bad.to_owned()]);
            let message = list.write(&path).expect_err(bad).to_string();
            assert!(message.contains("line 2"), "{bad:?}: {message}");
            assert!(
                SceneList::parse(&format!("room_0\n{bad}\n"), &path).is_err(),
                "{bad:?}"
            );
        }
        let long = "a".repeat(crate::scene_name::MAX_SCENE_NAME_BYTES + 1);
        assert!(crate::scene_name::check_scene_name(&long).is_err());
        assert!(crate::scene_name::check_scene_name(&long[1..]).is_ok());
    }

    #[test]
    fn blank_line_is_an_error() {
        let message = SceneList::parse("a\n\nb\n", Path::new("s.txt"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("line 2"), "{message}");
        assert!(message.contains("s.txt"), "{message}");
    }
}
