//! Writing a textured OBJ the way 3RScan ships `mesh.refined.v2.obj` (docs/3rscan.md section 3):
//! the OBJ (`v`, `vt`, `usemtl`, `f v/vt v/vt v/vt`), its material library with one material
//! whose `map_Kd` is a PNG next to it. [`super::load_textured_obj`] reads it back.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::MeshError;

/// A triangle mesh with texture coordinates and one RGB8 texture.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TexturedObj {
    /// Vertex positions (`v`).
    pub positions: Vec<Vec3>,
    /// Texture coordinates (`vt`), `v` up.
    pub texcoords: Vec<[f32; 2]>,
    /// Triangles: `(position index, texcoord index)` per corner, 0-based.
    pub faces: Vec<[[u32; 2]; 3]>,
    /// Texture width in pixels.
    pub texture_width: u32,
    /// Texture height in pixels.
    pub texture_height: u32,
    /// Texture pixels, RGB8, row 0 at the top.
    pub texture_rgb: Vec<u8>,
}

/// The files [`TexturedObj::write`] writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TexturedObjFiles {
    /// The OBJ.
    pub obj: PathBuf,
    /// The material library.
    pub mtl: PathBuf,
    /// The texture PNG.
    pub texture: PathBuf,
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), MeshError> {
    schema::io::write_atomic_with(path, |out| out.write_all(bytes)).map_err(|source| {
        MeshError::Io {
            action: "write",
            source,
            path: path.to_path_buf(),
        }
    })
}

impl TexturedObj {
    /// Writes `obj_path`, the material library `mtl_name` and the texture `texture_name` (both
    /// in the OBJ's folder), each atomically. Names must be plain file names.
    ///
    /// # Errors
    /// [`MeshError::Io`] naming the file; [`MeshError::Texture`] when the texture does not
    /// encode (wrong pixel count).
    pub fn write(
        &self,
        obj_path: &Path,
        mtl_name: &str,
        texture_name: &str,
    ) -> Result<TexturedObjFiles, MeshError> {
        let dir = obj_path.parent().unwrap_or(Path::new(""));
        let files = TexturedObjFiles {
            obj: obj_path.to_path_buf(),
            mtl: dir.join(mtl_name),
            texture: dir.join(texture_name),
        };
        let mut png = Vec::new();
        image::ImageEncoder::write_image(
            image::codecs::png::PngEncoder::new(&mut png),
            &self.texture_rgb,
            self.texture_width,
            self.texture_height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| MeshError::Texture {
            texture: files.texture.clone(),
            material: "material_0".to_owned(),
            message: e.to_string(),
            path: files.obj.clone(),
        })?;
        write_file(&files.texture, &png)?;
        let mtl = format!(
            "newmtl material_0\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd {texture_name}\n"
        );
        write_file(&files.mtl, mtl.as_bytes())?;
        let mut text = String::with_capacity(40 * (self.positions.len() + self.faces.len()));
        let _ = writeln!(text, "mtllib {mtl_name}");
        for p in &self.positions {
            let _ = writeln!(text, "v {} {} {}", p.x, p.y, p.z);
        }
        for [u, v] in &self.texcoords {
            let _ = writeln!(text, "vt {u} {v}");
        }
        text.push_str("usemtl material_0\n");
        for face in &self.faces {
            text.push('f');
            for [v, t] in face {
                let _ = write!(text, " {}/{}", v + 1, t + 1);
            }
            text.push('\n');
        }
        write_file(&files.obj, text.as_bytes())?;
        Ok(files)
    }
}
