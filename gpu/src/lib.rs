//! # fiberlut-wgpu
//!
//! Upload a loaded `.flut` material to wgpu textures in the layout of
//! [`fiberlut::lut::gpu_layout`] and evaluate and sample it with
//! `runtime/shaders/fiberlut.wgsl` ([`SHADER_SOURCE`]), the WGSL port of
//! `fiberlut::Material::{eval, pdf, sample}` (docs/engines.md).
//!
//! * [`validate_shader`] parses and validates the shader with naga, with no device.
//! * [`Gpu::new`] opens a Vulkan adapter (in CI, Mesa's lavapipe CPU device).
//! * [`GpuMaterial::upload`] creates the material's uniform buffer, its five 2D-array
//!   textures and the bind group of the shader's group 0.
//! * [`Evaluator`] runs the shader's compute entry points over a batch of points (tests,
//!   benchmarks).

pub mod translate;

use std::num::NonZeroU64;

use fiberlut::format::Dtype;
use fiberlut::lut::gpu_layout::{GpuTables, UNIFORM_WORDS};
use fiberlut::{LobeMask, Lod, Material, Rgb};
use wgpu::util::DeviceExt;

/// The WGSL source of the evaluator, `runtime/shaders/fiberlut.wgsl` ([`fiberlut::shaders::WGSL`]).
pub const SHADER_SOURCE: &str = fiberlut::shaders::WGSL;

/// The library part of [`SHADER_SOURCE`]: everything above its "Harness" line (types,
/// bindings of group 0, `flut_eval`, `flut_eval_world`), which an engine pastes into its own
/// shader; the harness's compute entry points and group-1 bindings are left out.
pub fn library_source() -> &'static str {
    match SHADER_SOURCE.find("// Harness:") {
        Some(i) => &SHADER_SOURCE[..i],
        None => SHADER_SOURCE,
    }
}

/// Entry point writing every lobe, the residual and the total (6 × vec4 per point).
pub const ENTRY_EVAL_ALL: &str = "flut_eval_all";
/// Entry point writing only the total and the pdf (1 × vec4 per point).
pub const ENTRY_EVAL_TOTAL: &str = "flut_eval_total";
/// Entry point sampling one direction per point (3 × vec4 per point).
pub const ENTRY_SAMPLE_ALL: &str = "flut_sample_all";
/// Entry point sampling world-space directions (3 × vec4 per point; tangent +z, ωi in the
/// point's `params`, materials without parameter axes).
pub const ENTRY_SAMPLE_WORLD_ALL: &str = "flut_sample_world_all";
/// Workgroup size of the entry points.
const WORKGROUP: u32 = 64;

/// What went wrong on the GPU side.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("fiberlut.wgsl does not parse: {0}")]
    Parse(String),
    #[error("fiberlut.wgsl does not validate: {0}")]
    Validate(String),
    #[error("naga cannot translate fiberlut.wgsl to {0}")]
    Translate(String),
    #[error(
        "no Vulkan adapter (install a Vulkan driver, e.g. Debian's mesa-vulkan-drivers for \
         the lavapipe CPU device): {0}"
    )]
    NoAdapter(String),
    #[error("the adapter refused a device: {0}")]
    RequestDevice(String),
    #[error("the table does not fit the device: {what} is {value}, the limit is {limit}")]
    TooLarge {
        what: &'static str,
        value: u64,
        limit: u64,
    },
    #[error("this evaluator has no `{0}` pipeline (it was built from other shader modules)")]
    NoEntryPoint(&'static str),
    #[error("reading results back failed: {0}")]
    Readback(String),
}

/// Parse and validate [`SHADER_SOURCE`] with naga (no device needed).
pub fn validate_shader() -> Result<naga::Module, GpuError> {
    let module = naga::front::wgsl::parse_str(SHADER_SOURCE)
        .map_err(|e| GpuError::Parse(e.emit_to_string(SHADER_SOURCE)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| GpuError::Validate(e.emit_to_string(SHADER_SOURCE)))?;
    Ok(module)
}

/// An adapter with its device and queue.
pub struct Gpu {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// Open the first Vulkan adapter (a CPU device such as lavapipe is accepted), with the
    /// adapter's own limits (tables need more texture layers than wgpu's defaults allow).
    pub fn new() -> Result<Gpu, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("fiberlut"),
            required_limits: adapter.limits(),
            // SPIR-V compiled from the generated GLSL/HLSL by glslang runs unchanged through
            // wgpu's passthrough modules (gpu/tests/shaders.rs), where the adapter offers it.
            required_features: adapter.features() & wgpu::Features::PASSTHROUGH_SHADERS,
            ..Default::default()
        }))
        .map_err(|e| GpuError::RequestDevice(e.to_string()))?;
        Ok(Gpu {
            adapter,
            device,
            queue,
        })
    }

    /// The adapter's name and driver, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), Cpu".
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({}, {:?})", i.name, i.driver_info, i.device_type)
    }
}

/// The bind group layout of the shader's group 0 (docs/engines.md, "Bindings").
pub fn material_bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let texture = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE | wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            // Read with textureLoad only: 32-bit float textures need no filtering feature.
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2Array,
            multisampled: false,
        },
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("fiberlut material"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: NonZeroU64::new(4 * UNIFORM_WORDS as u64),
                },
                count: None,
            },
            texture(1),
            texture(2),
            texture(3),
            texture(4),
            texture(5),
        ],
    })
}

/// A material's GPU resources: the group-0 bind group of `fiberlut.wgsl`.
pub struct GpuMaterial {
    /// Texture formats of `table`/`sigma` follow the file's precision (16-bit float for f16
    /// tables, which holds their values exactly; else 32-bit); `albedo`, `cdf` and `xcdf`
    /// are always 32-bit.
    pub table_format: wgpu::TextureFormat,
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub uniform: wgpu::Buffer,
    pub table: wgpu::Texture,
    pub sigma: wgpu::Texture,
    pub albedo: wgpu::Texture,
    pub cdf: wgpu::Texture,
    pub xcdf: wgpu::Texture,
    pub bind_group: wgpu::BindGroup,
}

fn check(what: &'static str, value: u32, limit: u32) -> Result<(), GpuError> {
    if value > limit {
        return Err(GpuError::TooLarge {
            what,
            value: value as u64,
            limit: limit as u64,
        });
    }
    Ok(())
}

/// The bytes of `values` as `format` (16- or 32-bit floats; f16 conversion of an f16
/// table's widened values is exact).
fn texel_bytes(values: impl Iterator<Item = f32>, half: bool) -> Vec<u8> {
    let mut out = Vec::new();
    for v in values {
        if half {
            out.extend_from_slice(&half::f16::from_f32(v).to_le_bytes());
        } else {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

impl GpuMaterial {
    /// Upload `material` ([`Material::gpu_tables`]) for the bind group `layout`
    /// ([`material_bind_group_layout`]). Fails with [`GpuError::TooLarge`] when a texture
    /// exceeds the device's limits (the dense form's layers grow with θi × parameter nodes).
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        material: &Material,
    ) -> Result<GpuMaterial, GpuError> {
        Self::upload_tables(device, queue, layout, &material.gpu_tables())
    }

    /// [`GpuMaterial::upload`] from already extracted tables.
    pub fn upload_tables(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        t: &GpuTables,
    ) -> Result<GpuMaterial, GpuError> {
        let lim = device.limits();
        check(
            "texture width (phi nodes)",
            t.width,
            lim.max_texture_dimension_2d,
        )?;
        check("texture height", t.height, lim.max_texture_dimension_2d)?;
        check("texture layers", t.layers, lim.max_texture_array_layers)?;
        check(
            "albedo width (theta_i nodes)",
            t.albedo_width,
            lim.max_texture_dimension_2d,
        )?;
        check(
            "albedo layers",
            t.albedo_layers,
            lim.max_texture_array_layers,
        )?;
        check(
            "xcdf width (theta_o nodes)",
            t.xcdf_width,
            lim.max_texture_dimension_2d,
        )?;
        let half = t.precision == Dtype::F16;
        let (table_format, sigma_format) = if half {
            (
                wgpu::TextureFormat::Rgba16Float,
                wgpu::TextureFormat::R16Float,
            )
        } else {
            (
                wgpu::TextureFormat::Rgba32Float,
                wgpu::TextureFormat::R32Float,
            )
        };
        let texel = if half { 2 } else { 4 };
        let make = |label, format, (w, h, l): (u32, u32, u32), bytes: &[u8], bpp: u32| {
            let size = wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: l,
            };
            let tex = device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &tex,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                bytes,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(w * bpp),
                    rows_per_image: Some(h),
                },
                size,
            );
            tex
        };
        let table = make(
            "fiberlut table",
            table_format,
            (t.width, t.height, t.layers),
            &texel_bytes(t.table.iter().flatten().copied(), half),
            4 * texel,
        );
        let sigma_dims = if t.sigma.len() == 1 {
            (1, 1, 1)
        } else {
            (t.width, t.height, t.layers)
        };
        let sigma = make(
            "fiberlut sigma",
            sigma_format,
            sigma_dims,
            &texel_bytes(t.sigma.iter().copied(), half),
            texel,
        );
        let albedo = make(
            "fiberlut albedo",
            wgpu::TextureFormat::Rgba32Float,
            (t.albedo_width, 1, t.albedo_layers),
            &texel_bytes(t.albedo.iter().flatten().copied(), false),
            16,
        );
        let cdf = make(
            "fiberlut cdf",
            wgpu::TextureFormat::R32Float,
            (t.width, t.height, t.layers),
            &texel_bytes(t.cdf.iter().copied(), false),
            4,
        );
        let xcdf_dims = if t.xcdf.len() == 1 {
            (1, 1, 1)
        } else {
            (t.xcdf_width, 1, t.layers)
        };
        let xcdf = make(
            "fiberlut xcdf",
            wgpu::TextureFormat::R32Float,
            xcdf_dims,
            &texel_bytes(t.xcdf.iter().copied(), false),
            4,
        );
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fiberlut material"),
            contents: bytemuck::cast_slice(&t.uniform),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let view = |tex: &wgpu::Texture| {
            tex.create_view(&wgpu::TextureViewDescriptor {
                // A one-layer texture would default to a 2D view.
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            })
        };
        let views = [&table, &sigma, &albedo, &cdf, &xcdf].map(view);
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }];
        // Bindings 1 to 5: table, sigma, albedo, cdf, xcdf.
        entries.extend(
            (1u32..)
                .zip(&views)
                .map(|(binding, v)| wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(v),
                }),
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fiberlut material"),
            layout,
            entries: &entries,
        });
        Ok(GpuMaterial {
            table_format,
            width: t.width,
            height: t.height,
            layers: t.layers,
            uniform,
            table,
            sigma,
            albedo,
            cdf,
            xcdf,
            bind_group,
        })
    }
}

/// One query point of the harness (the shader's `FlutPoint`). The sampling entry point reads
/// its three uniform numbers from `theta_o`, `phi` and `reserved` ([`GpuPoint::sample`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GpuPoint {
    pub theta_i: f32,
    pub theta_o: f32,
    pub phi: f32,
    pub reserved: f32,
    /// Parameter-axis values (pass an axis' lower end for a missing one).
    pub params: [f32; 4],
}

impl GpuPoint {
    /// A point for [`Evaluator::sample`]: θi, the uniform numbers u and the parameters.
    pub fn sample(theta_i: f32, u: [f32; 3], params: [f32; 4]) -> GpuPoint {
        GpuPoint {
            theta_i,
            theta_o: u[0],
            phi: u[1],
            reserved: u[2],
            params,
        }
    }
}

/// The shader's sample for one point (`FlutSample`), laid out like `fiberlut::Sample`:
/// `None` where the CPU's `Material::sample` returns `None`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpuSample {
    pub theta_o: f32,
    pub phi: f32,
    /// The sampled lobe, `None` for the isotropic residual of dropped LOD lobes.
    pub lobe: Option<fiberlut::Lobe>,
    pub pdf: f32,
    pub value: Rgb,
    pub weight: Rgb,
}

/// Which harness entry point a [`PointBatch`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entry {
    /// [`ENTRY_EVAL_ALL`]: every lobe, the residual, the total and the pdf.
    EvalAll,
    /// [`ENTRY_EVAL_TOTAL`]: the total and the pdf.
    EvalTotal,
    /// [`ENTRY_SAMPLE_ALL`]: one sample per point.
    Sample,
    /// [`ENTRY_SAMPLE_WORLD_ALL`]: one world-space sample per point.
    SampleWorld,
}

impl Entry {
    /// Result vec4s per point.
    fn vec4s(self) -> usize {
        match self {
            Entry::EvalAll => 6,
            Entry::EvalTotal => 1,
            Entry::Sample | Entry::SampleWorld => 3,
        }
    }
}

/// The shader's result for one point, laid out like `fiberlut::Eval` plus the pdf.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GpuEval {
    pub lobes: [Rgb; 4],
    pub isotropic: Rgb,
    pub total: Rgb,
    pub pdf: f32,
}

/// Compute pipelines of the shader's harness entry points.
pub struct Evaluator {
    pub material_layout: wgpu::BindGroupLayout,
    harness_layout: wgpu::BindGroupLayout,
    all: wgpu::ComputePipeline,
    total: wgpu::ComputePipeline,
    sample: wgpu::ComputePipeline,
    /// Only from [`Evaluator::new`]'s WGSL module (the GLSL files hold the other three).
    sample_world: Option<wgpu::ComputePipeline>,
    /// Groups 0 (material) and 1 (harness).
    pipeline_layout: wgpu::PipelineLayout,
}

/// The compute pipeline of one entry point (module, entry point name) on `layout`.
fn compute_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    (module, entry): (&wgpu::ShaderModule, &str),
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: Some(layout),
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// The harness uniform (`FlutHarness`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Harness {
    lobe_mask: u32,
    blur: f32,
    count: u32,
    reserved: u32,
}

/// Input points uploaded once and reused by timed dispatches.
pub struct PointBatch {
    count: u32,
    // Kept with the bind group that reads them.
    _harness: wgpu::Buffer,
    _input: wgpu::Buffer,
    results: wgpu::Buffer,
    readback: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    entry: Entry,
}

impl Evaluator {
    /// The harness pipelines of [`SHADER_SOURCE`].
    pub fn new(device: &wgpu::Device) -> Evaluator {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("fiberlut.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER_SOURCE.into()),
        });
        let mut ev = Self::from_modules(
            device,
            (&module, ENTRY_EVAL_ALL),
            (&module, ENTRY_EVAL_TOTAL),
            (&module, ENTRY_SAMPLE_ALL),
        );
        ev.sample_world = Some(compute_pipeline(
            device,
            &ev.pipeline_layout,
            (&module, ENTRY_SAMPLE_WORLD_ALL),
        ));
        ev
    }

    /// The harness pipelines from other modules holding the three entry points (module, entry
    /// point name), e.g. SPIR-V compiled from the generated GLSL, whose entry point is `main`.
    pub fn from_modules(
        device: &wgpu::Device,
        all: (&wgpu::ShaderModule, &str),
        total: (&wgpu::ShaderModule, &str),
        sample: (&wgpu::ShaderModule, &str),
    ) -> Evaluator {
        let material_layout = material_bind_group_layout(device);
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let harness_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("fiberlut harness"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: NonZeroU64::new(16),
                    },
                    count: None,
                },
                storage(1, true),
                storage(2, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("fiberlut"),
            bind_group_layouts: &[Some(&material_layout), Some(&harness_layout)],
            immediate_size: 0,
        });
        let pipeline = |m| compute_pipeline(device, &pipeline_layout, m);
        Evaluator {
            all: pipeline(all),
            total: pipeline(total),
            sample: pipeline(sample),
            sample_world: None,
            pipeline_layout,
            material_layout,
            harness_layout,
        }
    }

    /// Upload `points` for repeated dispatches of one entry point at `lod`.
    pub fn batch(
        &self,
        gpu: &Gpu,
        points: &[GpuPoint],
        lod: Lod,
        entry: Entry,
    ) -> Result<PointBatch, GpuError> {
        let dev = &gpu.device;
        let lim = dev.limits();
        let groups = points.len().div_ceil(WORKGROUP as usize);
        check(
            "workgroups per dispatch",
            u32::try_from(groups).unwrap_or(u32::MAX),
            lim.max_compute_workgroups_per_dimension,
        )?;
        let per_point = 16 * entry.vec4s();
        let out_bytes = (points.len().max(1) * per_point) as u64;
        let in_bytes = std::mem::size_of_val(points) as u64;
        for (what, v) in [
            ("result buffer bytes", out_bytes),
            ("point buffer bytes", in_bytes),
        ] {
            let limit = lim.max_storage_buffer_binding_size.min(lim.max_buffer_size);
            if v > limit {
                return Err(GpuError::TooLarge {
                    what,
                    value: v,
                    limit,
                });
            }
        }
        let harness = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fiberlut harness"),
            contents: bytemuck::bytes_of(&Harness {
                lobe_mask: lod.lobes.0 as u32 & LobeMask::ALL.0 as u32,
                blur: lod.blur,
                count: points.len() as u32,
                reserved: 0,
            }),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let dummy = [GpuPoint::default()];
        let input = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fiberlut points"),
            contents: bytemuck::cast_slice(if points.is_empty() { &dummy } else { points }),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let results = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fiberlut results"),
            size: out_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fiberlut readback"),
            size: out_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fiberlut harness"),
            layout: &self.harness_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: harness.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: results.as_entire_binding(),
                },
            ],
        });
        Ok(PointBatch {
            count: points.len() as u32,
            _harness: harness,
            _input: input,
            results,
            readback,
            bind_group,
            entry,
        })
    }

    /// Dispatch the batch once and wait for the device to finish (no readback).
    pub fn dispatch(
        &self,
        gpu: &Gpu,
        mat: &GpuMaterial,
        batch: &PointBatch,
        copy_back: bool,
    ) -> Result<(), GpuError> {
        self.dispatch_group(gpu, &mat.bind_group, batch, copy_back)
    }

    /// [`Evaluator::dispatch`] with any group-0 bind group of [`material_bind_group_layout`]'s
    /// shape (e.g. one an engine built from the DDS or KTX2 files).
    pub fn dispatch_group(
        &self,
        gpu: &Gpu,
        material: &wgpu::BindGroup,
        batch: &PointBatch,
        copy_back: bool,
    ) -> Result<(), GpuError> {
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_pipeline(match batch.entry {
                Entry::EvalAll => &self.all,
                Entry::EvalTotal => &self.total,
                Entry::Sample => &self.sample,
                Entry::SampleWorld => match &self.sample_world {
                    Some(p) => p,
                    None => return Err(GpuError::NoEntryPoint(ENTRY_SAMPLE_WORLD_ALL)),
                },
            });
            pass.set_bind_group(0, material, &[]);
            pass.set_bind_group(1, &batch.bind_group, &[]);
            pass.dispatch_workgroups(batch.count.div_ceil(WORKGROUP), 1, 1);
        }
        if copy_back {
            enc.copy_buffer_to_buffer(&batch.results, 0, &batch.readback, 0, batch.results.size());
        }
        gpu.queue.submit([enc.finish()]);
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        Ok(())
    }

    /// Read the results of the last dispatch (made with `copy_back`) as f32 values.
    pub fn read(&self, gpu: &Gpu, batch: &PointBatch) -> Result<Vec<f32>, GpuError> {
        let slice = batch.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let view = slice
            .get_mapped_range()
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let out = bytemuck::cast_slice::<u8, f32>(&view).to_vec();
        drop(view);
        batch.readback.unmap();
        Ok(out)
    }

    /// Evaluate every point at `lod` on the GPU: S per lobe, residual, total and pdf.
    pub fn eval(
        &self,
        gpu: &Gpu,
        mat: &GpuMaterial,
        points: &[GpuPoint],
        lod: Lod,
    ) -> Result<Vec<GpuEval>, GpuError> {
        let batch = self.batch(gpu, points, lod, Entry::EvalAll)?;
        self.dispatch(gpu, mat, &batch, true)?;
        let v = self.read(gpu, &batch)?;
        let rgb = |o: usize| Rgb([v[o], v[o + 1], v[o + 2]]);
        Ok((0..points.len())
            .map(|i| {
                let o = 24 * i;
                GpuEval {
                    lobes: [rgb(o), rgb(o + 4), rgb(o + 8), rgb(o + 12)],
                    isotropic: rgb(o + 16),
                    total: rgb(o + 20),
                    pdf: v[o + 23],
                }
            })
            .collect())
    }

    /// Sample one direction per point at `lod` on the GPU (points made by
    /// [`GpuPoint::sample`]).
    pub fn sample(
        &self,
        gpu: &Gpu,
        mat: &GpuMaterial,
        points: &[GpuPoint],
        lod: Lod,
    ) -> Result<Vec<Option<GpuSample>>, GpuError> {
        self.sample_group(gpu, &mat.bind_group, points, lod)
    }

    /// [`Evaluator::sample`] with any group-0 bind group (see [`Evaluator::dispatch_group`]).
    pub fn sample_group(
        &self,
        gpu: &Gpu,
        material: &wgpu::BindGroup,
        points: &[GpuPoint],
        lod: Lod,
    ) -> Result<Vec<Option<GpuSample>>, GpuError> {
        let batch = self.batch(gpu, points, lod, Entry::Sample)?;
        self.dispatch_group(gpu, material, &batch, true)?;
        let v = self.read(gpu, &batch)?;
        Ok((0..points.len())
            .map(|i| {
                let o = 12 * i;
                if v[o + 7] == 0.0 {
                    return None;
                }
                let lobe = match v[o + 3] as u32 {
                    l @ 0..=3 => Some(fiberlut::Lobe::ALL[l as usize]),
                    _ => None,
                };
                Some(GpuSample {
                    theta_o: v[o],
                    phi: v[o + 1],
                    lobe,
                    pdf: v[o + 2],
                    value: Rgb([v[o + 4], v[o + 5], v[o + 6]]),
                    weight: Rgb([v[o + 8], v[o + 9], v[o + 10]]),
                })
            })
            .collect())
    }
}
