//! One API over both renderers: the GPU path (`renderer::gpu`, wgpu) and the CPU rasteriser
//! ([`crate::raster`]), chosen per device: [`RendererChoice::Auto`] renders on the CPU when the
//! only wgpu adapter is a CPU driver (lavapipe, where our rasteriser is several times faster)
//! or when there is none, and on the GPU otherwise.

use std::collections::VecDeque;

use crate::ptex::ToneMapping;
use crate::raster::{CPU_RENDERER_NAME, CpuRenderer, CpuScene};
use crate::{CameraView, ColorSource, CpuMesh, Outputs, RenderError, RenderedFrame};

/// Which renderer to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RendererChoice {
    /// The CPU rasteriser when the wgpu adapter is a CPU device or none exists, else the GPU.
    Auto,
    /// The CPU rasteriser ([`crate::raster`]).
    Cpu,
    /// The GPU path (wgpu); an error without an adapter or without the `gpu` feature.
    Gpu,
}

/// The device frames are rendered on.
#[derive(Debug)]
#[cfg_attr(
    feature = "gpu",
    expect(
        clippy::large_enum_variant,
        reason = "opened once per run; boxing would only add an indirection"
    )
)]
pub enum Device {
    /// The CPU rasteriser, with the reason it was chosen.
    Cpu {
        /// Why (e.g. "asked for", "the only adapter is a CPU device: llvmpipe").
        reason: String,
    },
    /// A wgpu device.
    #[cfg(feature = "gpu")]
    Gpu(crate::gpu::GpuContext),
}

impl Device {
    /// Opens the device `choice` asks for.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] for [`RendererChoice::Gpu`] without an adapter (or built
    /// without the `gpu` feature), or the errors of creating the wgpu device.
    pub fn open(choice: RendererChoice) -> Result<Self, RenderError> {
        match choice {
            RendererChoice::Cpu => Ok(Self::Cpu {
                reason: "--renderer cpu".to_owned(),
            }),
            #[cfg(feature = "gpu")]
            RendererChoice::Gpu => Ok(Self::Gpu(crate::gpu::GpuContext::new_headless()?)),
            #[cfg(not(feature = "gpu"))]
            RendererChoice::Gpu => Err(RenderError::NoAdapter {
                detail: "renderer was built without the `gpu` feature".to_owned(),
            }),
            #[cfg(feature = "gpu")]
            RendererChoice::Auto => match crate::gpu::GpuContext::new_headless() {
                Ok(ctx) if ctx.adapter_info().device_type == wgpu::DeviceType::Cpu => {
                    Ok(Self::Cpu {
                        reason: format!(
                            "the wgpu adapter is a CPU device ({})",
                            ctx.adapter_name()
                        ),
                    })
                }
                Ok(ctx) => Ok(Self::Gpu(ctx)),
                Err(RenderError::NoAdapter { .. }) => Ok(Self::Cpu {
                    reason: "no wgpu adapter".to_owned(),
                }),
                Err(e) => Err(e),
            },
            #[cfg(not(feature = "gpu"))]
            RendererChoice::Auto => Ok(Self::Cpu {
                reason: "built without the `gpu` feature".to_owned(),
            }),
        }
    }

    /// What renders: the adapter name, or the CPU rasteriser and why it was chosen.
    #[must_use]
    pub fn description(&self) -> String {
        match self {
            Self::Cpu { reason } => format!(
                "{CPU_RENDERER_NAME}, triangle setup and shading in {}; {reason}",
                crate::raster::instruction_set()
            ),
            #[cfg(feature = "gpu")]
            Self::Gpu(ctx) => format!("GPU adapter {}", ctx.adapter_name()),
        }
    }

    /// Whether frames render on the CPU rasteriser.
    #[must_use]
    pub fn is_cpu(&self) -> bool {
        matches!(self, Self::Cpu { .. })
    }
}

#[cfg_attr(
    feature = "gpu",
    expect(
        clippy::large_enum_variant,
        reason = "one per renderer, created once per run"
    )
)]
enum Inner {
    Cpu {
        scene: CpuScene,
        frames: CpuRenderer,
        /// Frames rendered by `submit`, not yet taken by `finish_into`.
        done: VecDeque<RenderedFrame>,
        /// Finished frames' allocations, reused.
        spare: Vec<RenderedFrame>,
    },
    #[cfg(feature = "gpu")]
    Gpu {
        ctx: crate::gpu::GpuContext,
        scene: crate::gpu::SceneGpu,
        frames: crate::gpu::FrameRenderer,
        tickets: VecDeque<crate::gpu::FrameTicket>,
    },
}

/// A scene on a [`Device`] with the frame buffers of one resolution: frames are submitted and
/// finished in order (the GPU renders ahead within [`SceneRenderer::num_slots`] frames; the CPU
/// renders at submission).
pub struct SceneRenderer {
    inner: Inner,
    description: String,
}

impl std::fmt::Debug for SceneRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneRenderer")
            .field("device", &self.description)
            .finish_non_exhaustive()
    }
}

impl SceneRenderer {
    /// Uploads (GPU) or prepares (CPU) the scene on `device` for `width x height` frames; PTex
    /// texels are tone-mapped with `tone`.
    ///
    /// # Errors
    /// The errors of `SceneGpu::upload_with` and `FrameRenderer::new`, or of [`CpuScene`] and
    /// [`CpuRenderer::new`].
    pub fn new(
        device: Device,
        semantic: &CpuMesh,
        color: ColorSource<'_>,
        tone: ToneMapping,
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        let description = device.description();
        let inner = match device {
            Device::Cpu { .. } => Inner::Cpu {
                scene: CpuScene::with_tone_mapping(semantic, color, tone)?,
                frames: CpuRenderer::new(width, height)?,
                done: VecDeque::new(),
                spare: Vec::new(),
            },
            #[cfg(feature = "gpu")]
            Device::Gpu(ctx) => {
                let options = crate::gpu::UploadOptions {
                    tone_mapping: tone,
                    ..crate::gpu::UploadOptions::default()
                };
                let scene = crate::gpu::SceneGpu::upload_with(&ctx, semantic, color, &options)?;
                let frames = crate::gpu::FrameRenderer::new(&ctx, width, height)?;
                Inner::Gpu {
                    ctx,
                    scene,
                    frames,
                    tickets: VecDeque::new(),
                }
            }
        };
        Ok(Self { inner, description })
    }

    /// The device, as [`Device::description`].
    #[must_use]
    pub fn description(&self) -> &str {
        &self.description
    }

    /// Whether frames render on the CPU rasteriser.
    #[must_use]
    pub fn is_cpu(&self) -> bool {
        matches!(self.inner, Inner::Cpu { .. })
    }

    /// Frames that can be submitted before one must be finished.
    #[must_use]
    pub fn num_slots(&self) -> usize {
        match &self.inner {
            Inner::Cpu { .. } => 1,
            #[cfg(feature = "gpu")]
            Inner::Gpu { frames, .. } => frames.num_slots(),
        }
    }

    /// Frames submitted and not yet finished.
    #[must_use]
    pub fn num_in_flight(&self) -> usize {
        match &self.inner {
            Inner::Cpu { done, .. } => done.len(),
            #[cfg(feature = "gpu")]
            Inner::Gpu { tickets, .. } => tickets.len(),
        }
    }

    /// Starts rendering one view (the CPU renders it now).
    ///
    /// # Errors
    /// [`RenderError::RingFull`] with [`SceneRenderer::num_slots`] frames in flight, or the
    /// renderer's errors for the view.
    pub fn submit(&mut self, view: &CameraView, outputs: Outputs) -> Result<(), RenderError> {
        let num_slots = self.num_slots();
        if self.num_in_flight() >= num_slots {
            return Err(RenderError::RingFull { num_slots });
        }
        match &mut self.inner {
            Inner::Cpu {
                scene,
                frames,
                done,
                spare,
            } => {
                let mut frame = spare.pop().unwrap_or_default();
                frames.render_into(scene, view, outputs, &mut frame)?;
                done.push_back(frame);
            }
            #[cfg(feature = "gpu")]
            Inner::Gpu {
                ctx,
                scene,
                frames,
                tickets,
            } => tickets.push_back(frames.submit(ctx, scene, view, outputs)?),
        }
        Ok(())
    }

    /// Finishes the oldest submitted frame into `frame` (reusing its allocations); `Ok(false)`
    /// when nothing is in flight.
    ///
    /// # Errors
    /// The GPU's readback errors.
    pub fn finish_into(&mut self, frame: &mut RenderedFrame) -> Result<bool, RenderError> {
        match &mut self.inner {
            Inner::Cpu { done, spare, .. } => match done.pop_front() {
                Some(rendered) => {
                    spare.push(std::mem::replace(frame, rendered));
                    Ok(true)
                }
                None => Ok(false),
            },
            #[cfg(feature = "gpu")]
            Inner::Gpu {
                ctx,
                frames,
                tickets,
                ..
            } => match tickets.pop_front() {
                Some(ticket) => {
                    frames.finish_into(ctx, ticket, frame)?;
                    Ok(true)
                }
                None => Ok(false),
            },
        }
    }

    /// Renders one view and waits for it.
    ///
    /// # Errors
    /// As [`SceneRenderer::submit`] and [`SceneRenderer::finish_into`].
    pub fn render(
        &mut self,
        view: &CameraView,
        outputs: Outputs,
    ) -> Result<RenderedFrame, RenderError> {
        let mut frame = RenderedFrame::default();
        self.submit(view, outputs)?;
        while self.num_in_flight() > 0 {
            self.finish_into(&mut frame)?;
        }
        Ok(frame)
    }
}
