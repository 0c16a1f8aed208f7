//! The colour image of a frame, `frame-XXXXXX.color.jpg` (docs/replica-format.md section 5): an
//! RGB JPEG, 8 bits per channel. This module is its reader; `replica-ssg render` writes it with
//! libjpeg-turbo (quality 75, 4:2:0 as Pillow, the published sequences' writer).

use std::path::Path;

use crate::error::{Result, SchemaError};
use crate::sequence::MAX_IMAGE_SIDE;

/// A decoded colour image: row-major RGB bytes, 3 per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColorImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes, rows top to bottom.
    pub rgb: Vec<u8>,
}

impl ColorImage {
    /// Reads and decodes a colour JPEG; greyscale JPEGs are expanded to RGB. Images larger than
    /// [`MAX_IMAGE_SIDE`] on a side are refused before any pixel is decoded.
    ///
    /// # Errors
    /// [`SchemaError::Read`] when the file cannot be read, [`SchemaError::Image`] when it is
    /// not a decodable JPEG within the size limit.
    pub fn read_jpg(path: &Path) -> Result<Self> {
        let bytes = crate::io::read_bytes(path)?;
        Self::parse_jpg(&bytes, path)
    }

    /// Decodes JPEG bytes; `path` is used in messages.
    ///
    /// # Errors
    /// [`SchemaError::Image`] when `bytes` are not a decodable JPEG within the size limit.
    pub fn parse_jpg(bytes: &[u8], path: &Path) -> Result<Self> {
        let error = |source: image::ImageError| SchemaError::Image {
            expected: "a JPEG image".to_owned(),
            path: path.to_path_buf(),
            source,
        };
        let mut reader =
            image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Jpeg);
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_IMAGE_SIDE);
        limits.max_image_height = Some(MAX_IMAGE_SIDE);
        reader.limits(limits);
        let image = reader.decode().map_err(error)?.into_rgb8();
        let (width, height) = image.dimensions();
        Ok(Self {
            width,
            height,
            rgb: image.into_raw(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn not_a_jpeg_names_the_file() {
        let err = ColorImage::parse_jpg(b"PNG?", Path::new("f.color.jpg")).expect_err("bad");
        assert!(matches!(err, SchemaError::Image { .. }));
        assert_eq!(err.to_string(), "\"f.color.jpg\": expected a JPEG image");
    }

    #[test]
    fn reads_a_jpeg() {
        // A 16 x 8 grey JPEG written by `image`'s encoder: decodes to 16 x 8 RGB.
        let mut bytes = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 90)
            .encode(&[128u8; 16 * 8], 16, 8, image::ExtendedColorType::L8)
            .expect("encode");
        let image = ColorImage::parse_jpg(&bytes, Path::new("g.jpg")).expect("decodes");
        assert_eq!(
            (image.width, image.height, image.rgb.len()),
            (16, 8, 16 * 8 * 3)
        );
        assert!(image.rgb.iter().all(|&v| v.abs_diff(128) <= 1));
    }
}
