//! Render pipelines and bind group layouts, created once per device.

use super::SHADER_SOURCES;

/// Format of the linear z-depth target.
pub(crate) const DEPTH_METERS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// Format of the instance-id target.
pub(crate) const INSTANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// Format of the colour target (UNORM: habitat writes tone-mapped values, no sRGB encoding).
pub(crate) const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Format of the visibility depth buffer (reverse z).
pub(crate) const DEPTH_BUFFER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Format of PTex atlases on the GPU.
pub(crate) const ATLAS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// Bytes per semantic vertex: position f32x3 + instance id u32.
pub(crate) const SEMANTIC_VERTEX_BYTES: u64 = 16;
/// Bytes per colour vertex: position f32x3 + RGBA8.
pub(crate) const COLOR_VERTEX_BYTES: u64 = 16;
/// Bytes per PTex vertex: position f32x3 + face id u32.
pub(crate) const PTEX_VERTEX_BYTES: u64 = 16;
/// Bytes of the PTex parameter uniform.
pub(crate) const PTEX_PARAMS_BYTES: u64 = 32;

pub(crate) struct Pipelines {
    pub camera_layout: wgpu::BindGroupLayout,
    pub ptex_layout: wgpu::BindGroupLayout,
    pub semantic: wgpu::RenderPipeline,
    pub vertex_color: wgpu::RenderPipeline,
    pub ptex: wgpu::RenderPipeline,
}

fn depth_state() -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_BUFFER_FORMAT,
        depth_write_enabled: Some(true),
        // Reverse z: nearer is larger.
        depth_compare: Some(wgpu::CompareFunction::Greater),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

fn primitive_state() -> wgpu::PrimitiveState {
    wgpu::PrimitiveState {
        topology: wgpu::PrimitiveTopology::TriangleList,
        strip_index_format: None,
        front_face: wgpu::FrontFace::Ccw,
        cull_mode: None,
        unclipped_depth: false,
        polygon_mode: wgpu::PolygonMode::Fill,
        conservative: false,
    }
}

fn target(format: wgpu::TextureFormat) -> Option<wgpu::ColorTargetState> {
    Some(wgpu::ColorTargetState {
        format,
        blend: None,
        write_mask: wgpu::ColorWrites::ALL,
    })
}

impl Pipelines {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let module = |name: &str, source: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        };
        let [
            (semantic_name, semantic_src),
            (color_name, color_src),
            (ptex_name, ptex_src),
        ] = SHADER_SOURCES;
        let semantic_module = module(semantic_name, semantic_src);
        let color_module = module(color_name, color_src);
        let ptex_module = module(ptex_name, ptex_src);

        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(80),
                },
                count: None,
            }],
        });
        let ptex_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ptex sub-mesh"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(PTEX_PARAMS_BYTES),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: true },
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(4),
                    },
                    count: None,
                },
            ],
        });
        let camera_only = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("camera only"),
            bind_group_layouts: &[Some(&camera_layout)],
            immediate_size: 0,
        });
        let ptex_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("ptex"),
            bind_group_layouts: &[Some(&camera_layout), Some(&ptex_layout)],
            immediate_size: 0,
        });

        let semantic_attributes = [
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x3,
                offset: 0,
                shader_location: 0,
            },
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Uint32,
                offset: 12,
                shader_location: 1,
            },
        ];
        let color_attributes = [
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Float32x3,
                offset: 0,
                shader_location: 0,
            },
            wgpu::VertexAttribute {
                format: wgpu::VertexFormat::Unorm8x4,
                offset: 12,
                shader_location: 1,
            },
        ];
        let ptex_attributes = semantic_attributes;

        let pipeline = |label: &str,
                        layout: &wgpu::PipelineLayout,
                        module: &wgpu::ShaderModule,
                        stride: u64,
                        attributes: &[wgpu::VertexAttribute],
                        targets: &[Option<wgpu::ColorTargetState>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes,
                    })],
                },
                primitive: primitive_state(),
                depth_stencil: Some(depth_state()),
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let semantic = pipeline(
            "semantic",
            &camera_only,
            &semantic_module,
            SEMANTIC_VERTEX_BYTES,
            &semantic_attributes,
            &[target(DEPTH_METERS_FORMAT), target(INSTANCE_FORMAT)],
        );
        let vertex_color = pipeline(
            "vertex colour",
            &camera_only,
            &color_module,
            COLOR_VERTEX_BYTES,
            &color_attributes,
            &[target(COLOR_FORMAT)],
        );
        let ptex = pipeline(
            "ptex",
            &ptex_pipeline_layout,
            &ptex_module,
            PTEX_VERTEX_BYTES,
            &ptex_attributes,
            &[target(COLOR_FORMAT)],
        );
        Self {
            camera_layout,
            ptex_layout,
            semantic,
            vertex_color,
            ptex,
        }
    }
}
