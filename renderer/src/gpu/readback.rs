//! Readback buffers: one slot holds the copies of one frame until it is read.

use std::sync::mpsc;

/// Bytes per row of a 4-byte-per-texel image, padded to `COPY_BYTES_PER_ROW_ALIGNMENT` (256).
pub(crate) fn padded_bytes_per_row(width: u32) -> u32 {
    (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

pub(crate) type MapResult = Result<(), wgpu::BufferAsyncError>;

pub(crate) struct InFlight {
    pub frame: u64,
    pub submission: wgpu::SubmissionIndex,
    pub with_rgb: bool,
    pub receiver: mpsc::Receiver<MapResult>,
    pub num_maps: usize,
}

pub(crate) struct ReadbackSlot {
    pub depth_meters: wgpu::Buffer,
    pub instance: wgpu::Buffer,
    pub color: wgpu::Buffer,
    pub in_flight: Option<InFlight>,
}

impl ReadbackSlot {
    pub(crate) fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let size = u64::from(padded_bytes_per_row(width)) * u64::from(height);
        let buffer = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })
        };
        Self {
            depth_meters: buffer("depth readback"),
            instance: buffer("instance readback"),
            color: buffer("colour readback"),
            in_flight: None,
        }
    }

    pub(crate) fn copy_from(
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        buffer: &wgpu::Buffer,
        width: u32,
        height: u32,
    ) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_bytes_per_row(width)),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn rows_are_padded_to_256_bytes() {
        assert_eq!(super::padded_bytes_per_row(1), 256);
        assert_eq!(super::padded_bytes_per_row(64), 256);
        assert_eq!(super::padded_bytes_per_row(65), 512);
        // 960 * 4 = 3840 = 15 * 256.
        assert_eq!(super::padded_bytes_per_row(960), 3840);
        // 128 * 4 = 512; 100 * 4 = 400 -> 512.
        assert_eq!(super::padded_bytes_per_row(100), 512);
    }
}
