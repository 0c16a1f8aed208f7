//! The render targets of one resolution.

use super::pipelines::{COLOR_FORMAT, DEPTH_BUFFER_FORMAT, DEPTH_METERS_FORMAT, INSTANCE_FORMAT};

pub(crate) struct Target {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

pub(crate) struct Targets {
    /// Reverse-z visibility buffer, shared by the semantic and the colour pass (cleared by each).
    pub depth_buffer: Target,
    /// Linear z-depth in metres (`R32Float`), 0 = nothing.
    pub depth_meters: Target,
    /// Instance ids (`R32Uint`), 0 = nothing.
    pub instance: Target,
    /// Colour (`Rgba8Unorm`).
    pub color: Target,
}

fn target(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
) -> Target {
    let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
    if format != DEPTH_BUFFER_FORMAT {
        usage |= wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING;
    }
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Target { texture, view }
}

impl Targets {
    pub(crate) fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        Self {
            depth_buffer: target(device, "depth buffer", width, height, DEPTH_BUFFER_FORMAT),
            depth_meters: target(device, "depth meters", width, height, DEPTH_METERS_FORMAT),
            instance: target(device, "instance ids", width, height, INSTANCE_FORMAT),
            color: target(device, "colour", width, height, COLOR_FORMAT),
        }
    }
}
