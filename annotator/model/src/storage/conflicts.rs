//! Changed-on-disk detection, and taking the disk version (reload, or merge with
//! [`super::merge`]) when the user resolves a conflict.

use std::path::Path;

use schema::{ClassMapping, RelationshipsFile, SchemaError, Trajectories};

use super::{Conflict, Documents, FileKind, Resolution, SaveStatus, Storage, disk_bytes, merge};

impl Storage {
    /// Compares the files on disk with what was last read or written; records a conflict for
    /// the first one that changed (a file now holding exactly our bytes is taken as known).
    pub fn check_disk(&mut self, docs: &Documents) {
        if self.conflict.is_some() {
            return;
        }
        for kind in FileKind::ALL {
            let Some(f) = self.files.get(&kind) else {
                continue;
            };
            let Ok(disk) = disk_bytes(&f.path) else {
                continue;
            };
            if disk != f.known {
                let same_as_ours = disk.as_deref() == Some(self.bytes(kind, docs).as_slice());
                if same_as_ours {
                    if let Some(f) = self.files.get_mut(&kind) {
                        f.known = disk;
                    }
                    continue;
                }
                self.conflict = Some(Conflict { kind, disk });
                self.set_status(kind, SaveStatus::Conflict);
                return;
            }
        }
    }
}

impl Documents {
    /// Takes the disk version of one file (`Reload`), or merges it with ours since `base`
    /// (`Merge`); `Overwrite` keeps ours. `disk` and `base` are the file's bytes (`None`: no
    /// file).
    ///
    /// # Errors
    /// When the disk or base version does not parse (nothing changes then).
    pub fn take_from_disk(
        &mut self,
        kind: FileKind,
        path: &Path,
        disk: Option<&[u8]>,
        base: Option<&[u8]>,
        resolution: Resolution,
    ) -> Result<(), SchemaError> {
        if resolution == Resolution::Overwrite {
            return Ok(());
        }
        let merge = resolution == Resolution::Merge;
        match kind {
            FileKind::Relationships => {
                let parse = |bytes| parse_or_default(bytes, path, RelationshipsFile::from_json_str);
                let theirs = parse(disk)?;
                self.relationships = if merge {
                    merge::merge_relationships(&parse(base)?, &self.relationships, &theirs)
                } else {
                    theirs
                };
            }
            FileKind::Mapping => {
                let Some(disk) = disk else {
                    return Err(SchemaError::Invalid {
                        place: "$".into(),
                        line_column: None,
                        message: "the class mapping was deleted on disk".into(),
                        path: path.to_owned(),
                    });
                };
                let theirs = parse_bytes(disk, path, ClassMapping::from_json_str)?;
                self.mapping = if merge {
                    let base = base
                        .map(|b| parse_bytes(b, path, ClassMapping::from_json_str))
                        .transpose()?;
                    merge::merge_mapping(base.as_ref(), &self.mapping, &theirs)
                } else {
                    theirs
                };
            }
            FileKind::Trajectories => {
                let parse = |bytes| parse_or_default(bytes, path, Trajectories::from_json_str);
                let theirs = parse(disk)?;
                self.trajectories = if merge {
                    merge::merge_trajectories(&parse(base)?, &self.trajectories, &theirs)
                } else {
                    theirs
                };
            }
        }
        Ok(())
    }
}

/// Parses the bytes of a file with one of schema's readers; `path` names it in messages.
fn parse_bytes<T>(
    bytes: &[u8],
    path: &Path,
    parse: impl FnOnce(&str, &Path) -> schema::Result<T>,
) -> Result<T, SchemaError> {
    let text = std::str::from_utf8(bytes).map_err(|e| SchemaError::Read {
        path: path.to_owned(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    })?;
    parse(text, path)
}

/// [`parse_bytes`], or the empty document when there are no bytes (no file).
fn parse_or_default<T: Default>(
    bytes: Option<&[u8]>,
    path: &Path,
    parse: impl FnOnce(&str, &Path) -> schema::Result<T>,
) -> Result<T, SchemaError> {
    bytes.map_or_else(|| Ok(T::default()), |b| parse_bytes(b, path, parse))
}
