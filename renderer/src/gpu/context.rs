//! The wgpu device the renderer draws with: created headless, or handed in by the caller.

use std::sync::Arc;

use super::RenderError;
use super::pipelines::Pipelines;

/// Which adapter [`GpuContext::new_headless_with`] picks when several exist.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AdapterPreference {
    /// Fastest first: discrete, integrated, virtual, then CPU adapters.
    #[default]
    HighPerformance,
    /// CPU adapters (lavapipe, llvmpipe) first: deterministic output for golden-image tests.
    Cpu,
}

/// A wgpu device and queue plus the renderer's pipelines. Cheap to clone (shared handles).
#[derive(Clone)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    adapter_info: wgpu::AdapterInfo,
    pub(crate) pipelines: Arc<Pipelines>,
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.adapter_info.name)
            .field("backend", &self.adapter_info.backend)
            .finish_non_exhaustive()
    }
}

impl GpuContext {
    /// A headless device on the fastest adapter found ([`AdapterPreference::HighPerformance`]).
    /// Backends come from `WGPU_BACKEND` (default: all native backends).
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] (its message says how to install lavapipe) or
    /// [`RenderError::RequestDevice`].
    pub fn new_headless() -> Result<Self, RenderError> {
        Self::new_headless_with(AdapterPreference::HighPerformance)
    }

    /// A headless device on the adapter `preference` ranks first. `WGPU_ADAPTER_NAME` (a
    /// case-insensitive substring of the adapter name) overrides the choice.
    ///
    /// # Errors
    /// As [`GpuContext::new_headless`].
    pub fn new_headless_with(preference: AdapterPreference) -> Result<Self, RenderError> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
        descriptor.backends = wgpu::Backends::all();
        let instance = wgpu::Instance::new(descriptor.with_env());
        let adapters =
            pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all().with_env()));
        let wanted_name = std::env::var("WGPU_ADAPTER_NAME")
            .ok()
            .map(|n| n.to_lowercase());
        let rank = |info: &wgpu::AdapterInfo| -> u32 {
            use wgpu::DeviceType as T;
            let by_type = match (preference, info.device_type) {
                (AdapterPreference::Cpu, T::Cpu) => 0,
                (_, T::DiscreteGpu) => 1,
                (_, T::IntegratedGpu) => 2,
                (_, T::VirtualGpu) => 3,
                (_, T::Cpu) => 4,
                (_, T::Other) => 5,
            };
            // Vulkan before GL for the same device type (GL lacks features on lavapipe hosts).
            let backend = u32::from(info.backend != wgpu::Backend::Vulkan);
            by_type * 2 + backend
        };
        let names: Vec<String> = adapters
            .iter()
            .map(|a| {
                let i = a.get_info();
                format!("{} ({:?})", i.name, i.backend)
            })
            .collect();
        let adapter = adapters
            .into_iter()
            .filter(|a| {
                wanted_name
                    .as_ref()
                    .is_none_or(|n| a.get_info().name.to_lowercase().contains(n))
            })
            .min_by_key(|a| rank(&a.get_info()))
            .ok_or_else(|| RenderError::NoAdapter {
                detail: if names.is_empty() {
                    "wgpu enumerated no adapters".to_owned()
                } else {
                    format!("none of {names:?} matches WGPU_ADAPTER_NAME")
                },
            })?;
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("renderer"),
            required_features: wgpu::Features::empty(),
            // The adapter's own limits: large scenes need large buffers and textures.
            required_limits: adapter.limits(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::RequestDevice {
            adapter: adapter_info.name.clone(),
            detail: e.to_string(),
        })?;
        Ok(Self::from_device(device, queue, adapter_info))
    }

    /// Wraps a device created elsewhere (e.g. egui's `RenderState`). The renderer then stays
    /// within `device.limits()` and needs no optional features.
    #[must_use]
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
    ) -> Self {
        let pipelines = Arc::new(Pipelines::new(&device));
        Self {
            device,
            queue,
            adapter_info,
            pipelines,
        }
    }

    /// The adapter's name (e.g. `llvmpipe (LLVM 15.0.6, 256 bits)` for lavapipe).
    #[must_use]
    pub fn adapter_name(&self) -> &str {
        &self.adapter_info.name
    }

    /// Full adapter information.
    #[must_use]
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.adapter_info
    }

    /// The device limits the renderer works within.
    #[must_use]
    pub fn limits(&self) -> wgpu::Limits {
        self.device.limits()
    }

    /// Waits until all submitted work is done.
    ///
    /// # Errors
    /// [`RenderError::Readback`] when the device is lost or the wait times out.
    pub fn wait_idle(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(std::time::Duration::from_secs(600)),
            })
            .map(|_| ())
            .map_err(|e| RenderError::Readback {
                detail: e.to_string(),
                adapter: self.adapter_info.name.clone(),
            })
    }

    pub(crate) fn wgpu_error(&self, action: &'static str, error: &wgpu::Error) -> RenderError {
        RenderError::Wgpu {
            action,
            detail: error.to_string(),
            adapter: self.adapter_info.name.clone(),
        }
    }
}
