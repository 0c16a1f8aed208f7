//! Renders views of a [`SceneGpu`] into targets of one resolution and reads them back.

use std::sync::mpsc;
use std::time::Duration;

use super::camera::CameraUniform;
use super::readback::{InFlight, ReadbackSlot, padded_bytes_per_row};
use glam::DVec3;

use super::scene::{ColorGpu, VertexBuffers};
use super::targets::Targets;
use super::{CameraView, GpuContext, Outputs, RenderError, SceneGpu};
use crate::RenderedFrame;
use crate::error::check_image_size;

/// How long [`FrameRenderer::finish`] waits for the GPU (lavapipe can be slow on big scenes).
const GPU_TIMEOUT: Duration = Duration::from_secs(600);

/// Handle of a submitted frame, redeemed with [`FrameRenderer::finish`].
#[derive(Debug, PartialEq, Eq)]
#[must_use = "a submitted frame must be finished to free its readback slot"]
pub struct FrameTicket {
    frame: u64,
    slot: usize,
}

impl FrameTicket {
    /// Sequence number of the frame in its renderer (0, 1, 2, ...).
    #[must_use]
    pub fn frame(&self) -> u64 {
        self.frame
    }
}

/// Depth and instance id of one pixel of the last rendered frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelSample {
    /// z-depth in metres, 0 where nothing was hit.
    pub depth_meters: f32,
    /// Instance id, 0 where nothing was hit.
    pub instance_id: u32,
}

/// Targets for one resolution plus a ring of readback buffers, reused across frames.
///
/// Either [`FrameRenderer::render`] (submit and wait), or the pipelined pair
/// [`FrameRenderer::submit`] / [`FrameRenderer::finish`]: with `n` slots up to `n` frames are
/// in flight, so the GPU renders the next frame while the previous one is copied out. For
/// embedding (e.g. egui), [`FrameRenderer::encode`] records the passes into the caller's
/// encoder and the target views are available for compositing.
pub struct FrameRenderer {
    width: u32,
    height: u32,
    targets: Targets,
    camera_buffer: wgpu::Buffer,
    camera_bind_group: wgpu::BindGroup,
    slots: Vec<ReadbackSlot>,
    next_frame: u64,
}

impl std::fmt::Debug for FrameRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameRenderer")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("num_slots", &self.slots.len())
            .finish_non_exhaustive()
    }
}

impl FrameRenderer {
    /// A renderer of `width x height` images with 2 readback slots.
    ///
    /// # Errors
    /// [`RenderError::ImageSize`] when a side is 0 or above `max_texture_dimension_2d`.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, RenderError> {
        Self::with_slots(ctx, width, height, 2)
    }

    /// A renderer with `num_slots` (at least 1) readback slots.
    ///
    /// # Errors
    /// As [`FrameRenderer::new`].
    pub fn with_slots(
        ctx: &GpuContext,
        width: u32,
        height: u32,
        num_slots: usize,
    ) -> Result<Self, RenderError> {
        check_image_size(
            width,
            height,
            ctx.limits().max_texture_dimension_2d,
            ctx.adapter_name(),
        )?;
        let camera_buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: std::mem::size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera"),
            layout: &ctx.pipelines.camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: camera_buffer.as_entire_binding(),
            }],
        });
        Ok(Self {
            width,
            height,
            targets: Targets::new(&ctx.device, width, height),
            camera_buffer,
            camera_bind_group,
            slots: (0..num_slots.max(1))
                .map(|_| ReadbackSlot::new(&ctx.device, width, height))
                .collect(),
            next_frame: 0,
        })
    }

    /// Image width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Number of readback slots (frames that can be in flight).
    #[must_use]
    pub fn num_slots(&self) -> usize {
        self.slots.len()
    }

    /// The `Rgba8Unorm` colour target (usable as a texture binding, e.g. to blit into egui).
    #[must_use]
    pub fn color_view(&self) -> &wgpu::TextureView {
        &self.targets.color.view
    }

    /// The `R32Float` z-depth target (metres).
    #[must_use]
    pub fn depth_meters_view(&self) -> &wgpu::TextureView {
        &self.targets.depth_meters.view
    }

    /// The `R32Uint` instance-id target.
    #[must_use]
    pub fn instance_view(&self) -> &wgpu::TextureView {
        &self.targets.instance.view
    }

    /// Records the passes of one view into `encoder` and writes the camera uniform (through
    /// `ctx.queue`, so it applies to the next submission: encode one view per submission).
    ///
    /// # Errors
    /// [`RenderError::SizeMismatch`], [`RenderError::InvalidView`], or
    /// [`RenderError::NoColorSource`] when RGB is requested from a scene without colour.
    pub fn encode(
        &self,
        ctx: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        scene: &SceneGpu,
        view: &CameraView,
        outputs: Outputs,
    ) -> Result<(), RenderError> {
        view.check_for(self.width, self.height)?;
        if outputs.rgb && !scene.has_color() {
            return Err(RenderError::NoColorSource);
        }
        ctx.queue
            .write_buffer(&self.camera_buffer, 0, bytemuck::bytes_of(&view.uniform()));
        let planes = view.frustum_planes();
        let depth_attachment = || {
            Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.depth_buffer.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            })
        };
        let clear = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("semantic"),
                color_attachments: &[
                    clear(&self.targets.depth_meters.view),
                    clear(&self.targets.instance.view),
                ],
                depth_stencil_attachment: depth_attachment(),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&ctx.pipelines.semantic);
            pass.set_bind_group(0, &self.camera_bind_group, &[]);
            draw_visible(&mut pass, &scene.semantic, &planes, |pass, p| {
                pass.draw_indexed(3 * p.start..3 * p.end, 0, 0..1);
            });
        }
        if outputs.rgb {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("colour"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets.color.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        // habitat clears colour to (0, 0, 0, 1).
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: depth_attachment(),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.camera_bind_group, &[]);
            match &scene.color {
                ColorGpu::None => {}
                ColorGpu::VertexColors(buffers) => {
                    pass.set_pipeline(&ctx.pipelines.vertex_color);
                    draw_visible(&mut pass, buffers, &planes, |pass, p| {
                        pass.draw_indexed(3 * p.start..3 * p.end, 0, 0..1);
                    });
                }
                ColorGpu::Ptex {
                    sub_meshes,
                    quad_indices,
                } => {
                    pass.set_pipeline(&ctx.pipelines.ptex);
                    pass.set_index_buffer(quad_indices.slice(..), wgpu::IndexFormat::Uint32);
                    for sub in sub_meshes {
                        pass.set_bind_group(1, &sub.bind_group, &[]);
                        draw_visible(&mut pass, &sub.vertices, &planes, |pass, p| {
                            pass.draw_indexed(6 * p.start..6 * p.end, 0, 0..1);
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Renders one view and waits for its images.
    ///
    /// # Errors
    /// As [`FrameRenderer::submit`] and [`FrameRenderer::finish`].
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        scene: &SceneGpu,
        view: &CameraView,
        outputs: Outputs,
    ) -> Result<RenderedFrame, RenderError> {
        let ticket = self.submit(ctx, scene, view, outputs)?;
        self.finish(ctx, ticket)
    }

    /// Renders one view into a free readback slot and returns without waiting.
    ///
    /// # Errors
    /// [`RenderError::RingFull`] when every slot holds an unfinished frame, or the errors of
    /// [`FrameRenderer::encode`].
    pub fn submit(
        &mut self,
        ctx: &GpuContext,
        scene: &SceneGpu,
        view: &CameraView,
        outputs: Outputs,
    ) -> Result<FrameTicket, RenderError> {
        let Some(slot_index) = self.slots.iter().position(|s| s.in_flight.is_none()) else {
            return Err(RenderError::RingFull {
                num_slots: self.slots.len(),
            });
        };
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.encode(ctx, &mut encoder, scene, view, outputs)?;
        let slot = &self.slots[slot_index];
        let (w, h) = (self.width, self.height);
        ReadbackSlot::copy_from(
            &mut encoder,
            &self.targets.depth_meters.texture,
            &slot.depth_meters,
            w,
            h,
        );
        ReadbackSlot::copy_from(
            &mut encoder,
            &self.targets.instance.texture,
            &slot.instance,
            w,
            h,
        );
        if outputs.rgb {
            ReadbackSlot::copy_from(&mut encoder, &self.targets.color.texture, &slot.color, w, h);
        }
        let submission = ctx.queue.submit([encoder.finish()]);
        let (sender, receiver) = mpsc::channel();
        let mut buffers = vec![&slot.depth_meters, &slot.instance];
        if outputs.rgb {
            buffers.push(&slot.color);
        }
        let num_maps = buffers.len();
        for buffer in buffers {
            let sender = sender.clone();
            buffer.map_async(wgpu::MapMode::Read, .., move |result| {
                // The receiver only disappears when the renderer is dropped.
                drop(sender.send(result));
            });
        }
        let frame = self.next_frame;
        self.next_frame += 1;
        self.slots[slot_index].in_flight = Some(InFlight {
            frame,
            submission,
            with_rgb: outputs.rgb,
            receiver,
            num_maps,
        });
        Ok(FrameTicket {
            frame,
            slot: slot_index,
        })
    }

    /// Waits for a submitted frame and returns its images.
    ///
    /// # Errors
    /// [`RenderError::UnknownTicket`] or [`RenderError::Readback`].
    pub fn finish(
        &mut self,
        ctx: &GpuContext,
        ticket: FrameTicket,
    ) -> Result<RenderedFrame, RenderError> {
        let mut frame = RenderedFrame::default();
        self.finish_into(ctx, ticket, &mut frame)?;
        Ok(frame)
    }

    /// Like [`FrameRenderer::finish`], reusing the allocations of `frame`.
    ///
    /// # Errors
    /// As [`FrameRenderer::finish`].
    pub fn finish_into(
        &mut self,
        ctx: &GpuContext,
        ticket: FrameTicket,
        frame: &mut RenderedFrame,
    ) -> Result<(), RenderError> {
        let readback_error = |detail: String| RenderError::Readback {
            detail,
            adapter: ctx.adapter_name().to_owned(),
        };
        let slot = self
            .slots
            .get_mut(ticket.slot)
            .filter(|s| {
                s.in_flight
                    .as_ref()
                    .is_some_and(|f| f.frame == ticket.frame)
            })
            .ok_or(RenderError::UnknownTicket {
                ticket: ticket.frame,
            })?;
        let Some(in_flight) = slot.in_flight.take() else {
            return Err(RenderError::UnknownTicket {
                ticket: ticket.frame,
            });
        };
        ctx.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(in_flight.submission),
                timeout: Some(GPU_TIMEOUT),
            })
            .map_err(|e| readback_error(format!("waiting for frame {}: {e}", ticket.frame)))?;
        let mut results = Vec::with_capacity(in_flight.num_maps);
        while results.len() < in_flight.num_maps {
            match in_flight.receiver.recv_timeout(GPU_TIMEOUT) {
                Ok(r) => results.push(r),
                Err(e) => {
                    return Err(readback_error(format!(
                        "mapping frame {}: {e}",
                        ticket.frame
                    )));
                }
            }
        }
        let unmap = |slot: &ReadbackSlot| {
            slot.depth_meters.unmap();
            slot.instance.unmap();
            if in_flight.with_rgb {
                slot.color.unmap();
            }
        };
        if let Some(Err(e)) = results.into_iter().find(Result::is_err) {
            unmap(slot);
            return Err(readback_error(format!(
                "mapping frame {}: {e}",
                ticket.frame
            )));
        }
        let copied = copy_out(slot, self.width, self.height, in_flight.with_rgb, frame);
        unmap(slot);
        copied.map_err(|e| readback_error(format!("reading frame {}: {e}", ticket.frame)))
    }

    /// Reads depth and instance id of pixel (x, y) from the targets, i.e. of the frame most
    /// recently rendered or encoded (and submitted). Blocks until the GPU is done.
    ///
    /// # Errors
    /// [`RenderError::InvalidView`] for a pixel outside the image, [`RenderError::Readback`].
    pub fn read_pixel(&self, ctx: &GpuContext, x: u32, y: u32) -> Result<PixelSample, RenderError> {
        if x >= self.width || y >= self.height {
            return Err(RenderError::InvalidView {
                problem: format!("pixel ({x}, {y}) outside {} x {}", self.width, self.height),
            });
        }
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pixel readback"),
            size: 512,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pixel"),
            });
        for (texture, offset) in [
            (&self.targets.depth_meters.texture, 0),
            (&self.targets.instance.texture, 256),
        ] {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset,
                        bytes_per_row: Some(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT),
                        rows_per_image: None,
                    },
                },
                wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
            );
        }
        let submission = ctx.queue.submit([encoder.finish()]);
        let (sender, receiver) = mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |r| drop(sender.send(r)));
        let readback_error = |detail: String| RenderError::Readback {
            detail,
            adapter: ctx.adapter_name().to_owned(),
        };
        ctx.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(submission),
                timeout: Some(GPU_TIMEOUT),
            })
            .map_err(|e| readback_error(e.to_string()))?;
        receiver
            .recv_timeout(GPU_TIMEOUT)
            .map_err(|e| readback_error(e.to_string()))?
            .map_err(|e| readback_error(e.to_string()))?;
        let data = buffer
            .get_mapped_range(..)
            .map_err(|e| readback_error(e.to_string()))?;
        let word = |offset: usize| {
            [
                data[offset],
                data[offset + 1],
                data[offset + 2],
                data[offset + 3],
            ]
        };
        Ok(PixelSample {
            depth_meters: f32::from_le_bytes(word(0)),
            instance_id: u32::from_le_bytes(word(256)),
        })
    }
}

/// Draws the ranges of `buffers` whose bounding box is not entirely outside one frustum plane.
fn draw_visible(
    pass: &mut wgpu::RenderPass<'_>,
    buffers: &VertexBuffers,
    planes: &[(DVec3, f64); 6],
    mut draw: impl FnMut(&mut wgpu::RenderPass<'_>, std::ops::Range<u32>),
) {
    let mut bound = None;
    for range in &buffers.ranges {
        // Padded for f32 rounding of the vertices.
        if crate::view::box_outside(planes, range.min, range.max, 1e-3) {
            continue;
        }
        if bound != Some(range.buffer) {
            pass.set_vertex_buffer(0, buffers.buffers[range.buffer].slice(..));
            if let Some(indices) = buffers.index_buffers.get(range.buffer) {
                pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            }
            bound = Some(range.buffer);
        }
        draw(pass, range.primitives.clone());
    }
}

fn copy_out(
    slot: &ReadbackSlot,
    width: u32,
    height: u32,
    with_rgb: bool,
    frame: &mut RenderedFrame,
) -> Result<(), wgpu::MapRangeError> {
    let padded = padded_bytes_per_row(width) as usize;
    let row_bytes = 4 * width as usize;
    let num_pixels = width as usize * height as usize;
    frame.width = width;
    frame.height = height;
    frame.depth_meters.clear();
    frame.instance_ids.clear();
    frame.rgb.clear();
    frame.depth_meters.reserve(num_pixels);
    frame.instance_ids.reserve(num_pixels);
    let depth = slot.depth_meters.get_mapped_range(..)?;
    for row in depth.chunks_exact(padded) {
        frame.depth_meters.extend(
            row[..row_bytes]
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        );
    }
    drop(depth);
    let ids = slot.instance.get_mapped_range(..)?;
    for row in ids.chunks_exact(padded) {
        frame.instance_ids.extend(
            row[..row_bytes]
                .chunks_exact(4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        );
    }
    drop(ids);
    if with_rgb {
        frame.rgb.reserve(3 * num_pixels);
        let color = slot.color.get_mapped_range(..)?;
        for row in color.chunks_exact(padded) {
            for px in row[..row_bytes].chunks_exact(4) {
                frame.rgb.extend_from_slice(&px[..3]);
            }
        }
    }
    Ok(())
}
