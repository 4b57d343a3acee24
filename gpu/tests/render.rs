//! A hair card drawn by a wgpu render pipeline, shaded in the fragment stage by fiberlut.wgsl's
//! library part with the tables loaded from the baker's DDS and KTX2 files as an engine's
//! importer would (docs/engines.md, "A hair card"), against the CPU runtime's image of the
//! same card.
//!
//! The card: a camera-facing strip of 24 segments under an orthographic camera, each vertex
//! with its fiber tangent; one directional light. The CPU image interpolates the vertex
//! tangents with the same barycentric weights as the rasterizer (affine: no perspective) at
//! each pixel centre and evaluates `Material::eval_world`. Over the lit pixels (CPU radiance
//! above 1e-3 of the image's peak, away from triangle edges), the mean relative difference of
//! the radiance summed over R, G, B must stay below 1%.
//!
//! `sampling_from_texture_files_matches_cpu`: the same files bound to the compute harness's
//! `flut_sample_all` sample as the CPU does (the tolerances of gpu/tests/gpu.rs).

mod common;

use std::path::Path;

use common::{assert_sampling, compare_samples, gpu_or_skip, sample_points, shipped, SHIPPED};
use fiberlut::format::AxisRole;
use fiberlut::{Lod, Lut, Material, Query};
use fiberlut_bake::io::texture::{sidecar_name, write_table_textures, Container};
use fiberlut_wgpu::{library_source, material_bind_group_layout, Evaluator, Gpu};
use wgpu::util::DeviceExt;

const CARD_SHADER: &str = include_str!("../shaders/hair_card.wgsl");
const SIZE: u32 = 160;
const SEGMENTS: usize = 24;
const HALF_WIDTH: f32 = 0.16;
const TO_LIGHT: [f32; 3] = [0.35, 0.55, 0.76];
const TO_CAMERA: [f32; 3] = [0.0, 0.0, 1.0];
const IRRADIANCE: [f32; 3] = [1.0, 0.9, 0.8];
/// Mean relative difference allowed over lit pixels.
const MEAN_TOL: f64 = 0.01;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    tangent: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct CardView {
    to_light: [f32; 4],
    to_camera: [f32; 4],
    irradiance: [f32; 4],
    params: [f32; 4],
    lobe_mask: u32,
    blur: f32,
    reserved: [u32; 2],
}

fn normalize(v: [f32; 3]) -> [f32; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / n)
}

/// The strip: centre line and tangent per segment end, vertices left/right of the centre.
fn card() -> Vec<Vertex> {
    let mut v = Vec::new();
    for k in 0..=SEGMENTS {
        let s = k as f32 / SEGMENTS as f32;
        let c = [0.3 * (3.0 * s).sin() - 0.1, -0.9 + 1.8 * s];
        // A tangent that turns in the image plane and tilts out of it along the card.
        let t = [0.9 * (3.0 * s).cos(), 1.8, 1.6 * (s - 0.5)];
        let side = normalize([-t[1], t[0], 0.0]);
        for sign in [-1.0f32, 1.0] {
            v.push(Vertex {
                position: [
                    c[0] + sign * HALF_WIDTH * side[0],
                    c[1] + sign * HALF_WIDTH * side[1],
                    0.5,
                ],
                tangent: t,
            });
        }
    }
    v
}

/// A texture file read by an independent reader: (format, width, height, layers, texels).
type Loaded = (wgpu::TextureFormat, u32, u32, u32, Vec<u8>);

fn load_dds(bytes: &[u8]) -> Loaded {
    use ddsfile::{Dds, DxgiFormat};
    let dds = Dds::read(&mut &bytes[..]).unwrap();
    let format = match dds.get_dxgi_format().unwrap() {
        DxgiFormat::R16G16B16A16_Float => wgpu::TextureFormat::Rgba16Float,
        DxgiFormat::R16_Float => wgpu::TextureFormat::R16Float,
        DxgiFormat::R32G32B32A32_Float => wgpu::TextureFormat::Rgba32Float,
        DxgiFormat::R32_Float => wgpu::TextureFormat::R32Float,
        f => panic!("unexpected DXGI format {f:?}"),
    };
    (
        format,
        dds.get_width(),
        dds.get_height(),
        dds.get_num_array_layers(),
        dds.data.clone(),
    )
}

fn load_ktx2(bytes: &[u8]) -> Loaded {
    use ktx2::{Format, Reader};
    let r = Reader::new(bytes).unwrap();
    let h = r.header();
    let format = match h.format.unwrap() {
        Format::R16G16B16A16_SFLOAT => wgpu::TextureFormat::Rgba16Float,
        Format::R16_SFLOAT => wgpu::TextureFormat::R16Float,
        Format::R32G32B32A32_SFLOAT => wgpu::TextureFormat::Rgba32Float,
        Format::R32_SFLOAT => wgpu::TextureFormat::R32Float,
        f => panic!("unexpected VkFormat {f:?}"),
    };
    let data = r.levels().next().unwrap().data.to_vec();
    (
        format,
        h.pixel_width,
        h.pixel_height,
        h.layer_count.max(1),
        data,
    )
}

/// The material's bind group from the texture files and the sidecar in `dir`, as an engine
/// builds it: each file's texture as a 2D array in its declared format, the uniform block
/// from the sidecar's words.
fn material_from_files(
    gpu: &Gpu,
    layout: &wgpu::BindGroupLayout,
    dir: &Path,
    stem: &str,
    c: Container,
) -> (wgpu::BindGroup, Vec<wgpu::Texture>) {
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join(sidecar_name(stem, c))).unwrap()).unwrap();
    let words: Vec<u32> = side["uniform_words"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_u64().unwrap() as u32)
        .collect();
    assert_eq!(words.len(), 64);
    let uniform = gpu
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("material uniform"),
            contents: bytemuck::cast_slice(&words),
            usage: wgpu::BufferUsages::UNIFORM,
        });
    let mut textures = Vec::new();
    let mut by_binding = Vec::new();
    for t in side["textures"].as_array().unwrap() {
        let bytes = std::fs::read(dir.join(t["file"].as_str().unwrap())).unwrap();
        let (format, w, h, layers, data) = match c {
            Container::Dds => load_dds(&bytes),
            Container::Ktx2 => load_ktx2(&bytes),
        };
        let size = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: layers,
        };
        let tex = gpu.device.create_texture_with_data(
            &gpu.queue,
            &wgpu::TextureDescriptor {
                label: Some("material texture"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &data,
        );
        by_binding.push((t["binding"].as_u64().unwrap() as u32, textures.len()));
        textures.push(tex);
    }
    let views: Vec<(u32, wgpu::TextureView)> = by_binding
        .iter()
        .map(|&(b, i)| {
            (
                b,
                textures[i].create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2Array),
                    ..Default::default()
                }),
            )
        })
        .collect();
    let mut entries = vec![wgpu::BindGroupEntry {
        binding: 0,
        resource: uniform.as_entire_binding(),
    }];
    for (b, v) in &views {
        entries.push(wgpu::BindGroupEntry {
            binding: *b,
            resource: wgpu::BindingResource::TextureView(v),
        });
    }
    let bg = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("material from files"),
        layout,
        entries: &entries,
    });
    (bg, textures)
}

/// The pipeline drawing the card with `card_vs`/`card_fs`.
struct CardPipeline {
    material_layout: wgpu::BindGroupLayout,
    view_layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
}

fn card_pipeline(gpu: &Gpu) -> CardPipeline {
    let dev = &gpu.device;
    let source = format!("{}\n{CARD_SHADER}", library_source());
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("hair_card.wgsl"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let material_layout = material_bind_group_layout(dev);
    let view_layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("card view"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("card"),
        bind_group_layouts: &[Some(&material_layout), Some(&view_layout)],
        immediate_size: 0,
    });
    let pipeline = dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("card"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("card_vs"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("card_fs"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: wgpu::TextureFormat::Rgba32Float,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    CardPipeline {
        material_layout,
        view_layout,
        pipeline,
    }
}

/// Draw the card; returns SIZE × SIZE RGBA f32 pixels, row 0 at the top.
fn render(gpu: &Gpu, p: &CardPipeline, material: &wgpu::BindGroup, params: [f32; 3]) -> Vec<f32> {
    let dev = &gpu.device;
    let verts = card();
    let vb = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("card vertices"),
        contents: bytemuck::cast_slice(&verts),
        usage: wgpu::BufferUsages::VERTEX,
    });
    let l = normalize(TO_LIGHT);
    let view = CardView {
        to_light: [l[0], l[1], l[2], 0.0],
        to_camera: [TO_CAMERA[0], TO_CAMERA[1], TO_CAMERA[2], 0.0],
        irradiance: [IRRADIANCE[0], IRRADIANCE[1], IRRADIANCE[2], 0.0],
        params: [params[0], params[1], params[2], 0.0],
        lobe_mask: 0xf,
        blur: 0.0,
        reserved: [0; 2],
    };
    let ub = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("card view"),
        contents: bytemuck::bytes_of(&view),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let view_bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("card view"),
        layout: &p.view_layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: ub.as_entire_binding(),
        }],
    });
    let target = dev.create_texture(&wgpu::TextureDescriptor {
        label: Some("card image"),
        size: wgpu::Extent3d {
            width: SIZE,
            height: SIZE,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let tv = target.create_view(&Default::default());
    let row = SIZE * 16; // 2560 bytes, a multiple of 256
    let readback = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("card readback"),
        size: (row * SIZE) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = dev.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("card"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &tv,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        pass.set_pipeline(&p.pipeline);
        pass.set_bind_group(0, material, &[]);
        pass.set_bind_group(1, &view_bg, &[]);
        pass.set_vertex_buffer(0, vb.slice(..));
        pass.draw(0..verts.len() as u32, 0..1);
    }
    enc.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(SIZE),
            },
        },
        target.size(),
    );
    gpu.queue.submit([enc.finish()]);
    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.unwrap());
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .unwrap();
    let out = bytemuck::cast_slice::<u8, f32>(&slice.get_mapped_range().unwrap()).to_vec();
    readback.unmap();
    out
}

/// The CPU image: per pixel centre, the covering triangle's barycentric interpolation of the
/// vertex tangents, then `eval_world`. `None` outside the card or within 1e-3 (barycentric)
/// of a triangle edge, where the rasterizer's coverage rule decides.
fn cpu_image(m: &Material, params: &[f32]) -> Vec<Option<[f32; 3]>> {
    let verts = card();
    let l = normalize(TO_LIGHT);
    let q = Query {
        params,
        lod: Lod::FULL,
    };
    let mut img = vec![None; (SIZE * SIZE) as usize];
    for py in 0..SIZE {
        for px in 0..SIZE {
            let x = (px as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0;
            let y = 1.0 - (py as f32 + 0.5) / SIZE as f32 * 2.0;
            let mut hit = None;
            for k in 0..verts.len() - 2 {
                let [a, b, c] = [&verts[k], &verts[k + 1], &verts[k + 2]];
                let area = (b.position[0] - a.position[0]) * (c.position[1] - a.position[1])
                    - (c.position[0] - a.position[0]) * (b.position[1] - a.position[1]);
                if area.abs() < 1e-12 {
                    continue;
                }
                let edge = |p: &Vertex, q: &Vertex| {
                    ((q.position[0] - p.position[0]) * (y - p.position[1])
                        - (x - p.position[0]) * (q.position[1] - p.position[1]))
                        / area
                };
                let (wa, wb, wc) = (edge(b, c), edge(c, a), edge(a, b));
                if wa.min(wb).min(wc) > 1e-3 {
                    hit = Some([wa, wb, wc, k as f32]);
                    break;
                }
            }
            let Some([wa, wb, wc, k]) = hit else { continue };
            let k = k as usize;
            let t: [f32; 3] = std::array::from_fn(|i| {
                wa * verts[k].tangent[i]
                    + wb * verts[k + 1].tangent[i]
                    + wc * verts[k + 2].tangent[i]
            });
            let u = normalize(t);
            let e = m.eval_world(&q, u, l, TO_CAMERA).unwrap();
            let cross = [
                l[1] * u[2] - l[2] * u[1],
                l[2] * u[0] - l[0] * u[2],
                l[0] * u[1] - l[1] * u[0],
            ];
            let cos_i = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
            img[(py * SIZE + px) as usize] = Some(std::array::from_fn(|c| {
                e.total.0[c] * IRRADIANCE[c] * cos_i
            }));
        }
    }
    img
}

/// (lit pixels compared, mean relative difference, largest) of the RGB sums.
fn compare(gpu_img: &[f32], cpu: &[Option<[f32; 3]>]) -> (usize, f64, f64) {
    let peak = cpu
        .iter()
        .flatten()
        .map(|c| c.iter().sum::<f32>())
        .fold(0.0f32, f32::max);
    let (mut n, mut sum, mut max) = (0usize, 0.0f64, 0.0f64);
    for (i, c) in cpu.iter().enumerate() {
        let Some(c) = c else { continue };
        let cs: f32 = c.iter().sum();
        if cs <= 1e-3 * peak {
            continue;
        }
        let g = &gpu_img[4 * i..4 * i + 4];
        // Alpha 1: the rasterizer covered the pixel; a lit CPU pixel it missed counts fully.
        let rel = if g[3] == 1.0 {
            ((g[0] + g[1] + g[2]) as f64 - cs as f64).abs() / cs as f64
        } else {
            1.0
        };
        n += 1;
        sum += rel;
        max = max.max(rel);
    }
    (n, sum / n.max(1) as f64, max)
}

fn mid_params(m: &Material) -> Vec<f32> {
    m.meta()
        .axes
        .iter()
        .filter(|a| a.role == AxisRole::Param)
        .map(|a| (0.5 * (a.lo + a.hi)) as f32)
        .collect()
}

#[test]
fn hair_card_from_texture_files_matches_cpu() {
    let Some(gpu) = gpu_or_skip() else { return };
    let p = card_pipeline(&gpu);
    let dir = std::env::temp_dir().join(format!("fiberlut-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut results = Vec::new();
    let mut first: Option<Vec<f32>> = None;
    for name in SHIPPED {
        let flut = shipped(name);
        let lut = Lut::from_bytes(flut.as_bytes()).unwrap();
        let m = &lut.materials()[0];
        let params = mid_params(m);
        let mut pv = [0.0f32; 3];
        pv[..params.len()].copy_from_slice(&params);
        let cpu = cpu_image(m, &params);
        for c in [Container::Dds, Container::Ktx2] {
            write_table_textures(&dir, name, flut.as_bytes(), c).unwrap();
            let (bg, _textures) = material_from_files(&gpu, &p.material_layout, &dir, name, c);
            let img = render(&gpu, &p, &bg, pv);
            let (n, mean, max) = compare(&img, &cpu);
            println!(
                "{name} via {c:?}: {n} lit pixels, mean relative difference {mean:.3e}, largest {max:.3e}"
            );
            assert!(n > 1000, "{name}: only {n} lit pixels");
            results.push((format!("{name} {c:?}"), mean));
            if first.is_none() {
                first = Some(img);
            }
        }
    }
    // Not blind: the first table's image against the CPU image of another table fails.
    let blonde = shipped("blonde");
    let other = Lut::from_bytes(blonde.as_bytes()).unwrap();
    let (_, wrong, _) = compare(
        first.as_ref().unwrap(),
        &cpu_image(&other.materials()[0], &[]),
    );
    println!("dark_brown's GPU image against blonde's CPU image: mean {wrong:.3e}");
    assert!(wrong > 10.0 * MEAN_TOL, "{wrong:.3e}");
    std::fs::remove_dir_all(&dir).unwrap();
    for (label, mean) in results {
        assert!(
            mean < MEAN_TOL,
            "{label}: mean relative difference {mean:.3e}"
        );
    }
}

#[test]
fn sampling_from_texture_files_matches_cpu() {
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let dir = std::env::temp_dir().join(format!("fiberlut-sample-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut runs = Vec::new();
    for (t, name) in SHIPPED.iter().enumerate() {
        let flut = shipped(name);
        let lut = Lut::from_bytes(flut.as_bytes()).unwrap();
        let m = &lut.materials()[0];
        let mut pts = sample_points(m, 900 + t as u64);
        pts.truncate(10_000);
        for c in [Container::Dds, Container::Ktx2] {
            write_table_textures(&dir, name, flut.as_bytes(), c).unwrap();
            let (bg, _textures) = material_from_files(&gpu, &ev.material_layout, &dir, name, c);
            let got = ev.sample_group(&gpu, &bg, &pts, Lod::FULL).unwrap();
            let label = format!("{name} via {c:?}");
            runs.push((
                label.clone(),
                compare_samples(&label, m, Lod::FULL, &pts, &got),
            ));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert_sampling(&runs);
}
