//! The texture files read back by independent readers (the `ddsfile` and `ktx2` crates) and
//! compared texel by texel with the `.flut` array; determinism; our readers' named errors.

use fiberlut::builder::{AxisSpec, LobeNode, LutBuilder, MaterialSpec, NodePoint};
use fiberlut::format::Provenance;
use fiberlut::{AlignedBytes, Lobe, Lut, Material, Representation};
use fiberlut::{LobeMask, Rgb};
use fiberlut_bake::io::texture::*;
use half::f16;

fn shipped(name: &str) -> AlignedBytes {
    let path = format!("{}/../luts/default/{name}.flut", env!("CARGO_MANIFEST_DIR"));
    AlignedBytes::copy_from(&std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}")))
}

const SHIPPED: [&str; 6] = [
    "dark_brown",
    "blonde",
    "red",
    "light_fur",
    "brown_textured",
    "mc_medium_brown",
];

/// Grey tables (the shipped ones are RGB): a dense one with a parameter axis (R16F table) and
/// a mirrored lobe-form one.
fn synthetic() -> AlignedBytes {
    let mut b = LutBuilder::new(Provenance::default());
    let mut d = MaterialSpec::new("grey_dense", "analytic-test");
    d.theta_i.nodes = 6;
    d.theta_o_nodes = 8;
    d.phi_nodes = 9;
    d.param_axes = vec![AxisSpec::param("roughness", 0.1, 0.4, 3)];
    b.add_dense_material(&d, |p: &NodePoint| {
        let s = (-(p.theta_o + p.theta_i).powi(2) / (0.05 + p.params[0])).exp()
            * (1.0 + 0.5 * p.phi.cos());
        [
            Rgb::splat(s),
            Rgb::splat(0.5 * s),
            Rgb::splat(0.2 * s),
            Rgb::splat(0.01),
        ]
    })
    .unwrap();
    let mut l = MaterialSpec::new("grey_lobe", "analytic-test");
    l.theta_i.nodes = 7;
    l.theta_i.lo = 0.0;
    l.theta_i_mirror = true;
    l.phi_nodes = 11;
    l.lobes = LobeMask::only(Lobe::R).with(Lobe::Trt);
    b.add_lobe_material(&l, |p: &NodePoint| {
        let node = |n: f64, shift: f64| LobeNode {
            n: Rgb::splat(n * (1.2 + p.phi.cos())),
            theta_cone: (-p.theta_i + shift).clamp(-1.5, 1.5),
            v: 0.01,
        };
        [
            node(0.1, -0.05),
            LobeNode::default(),
            node(0.2, 0.1),
            LobeNode::default(),
        ]
    })
    .unwrap();
    b.to_aligned().unwrap()
}

/// Every material under test: (label, its lut bytes).
fn all_tables() -> Vec<(String, AlignedBytes)> {
    let mut v: Vec<(String, AlignedBytes)> = SHIPPED
        .iter()
        .map(|n| (n.to_string(), shipped(n)))
        .collect();
    v.push(("synthetic".into(), synthetic()));
    v
}

/// The `.flut` array's f16 bits of each texture's texels, by the layout of docs/engines.md:
/// texel r of `table`/`sigma` is record r; returns (table, sigma) as per-texel channel bits.
fn expected_bits(m: &Material) -> (Vec<Vec<u16>>, Vec<u16>) {
    let nc = m.meta().color_channels as usize;
    let lobe = m.representation() == Representation::Lobe;
    let rl = if lobe { nc + 2 } else { nc };
    let bits = |v: f32| f16::from_f32(v).to_bits();
    let stored: Vec<f32> = m.stored_values().collect();
    let mut table = Vec::new();
    let mut sigma = Vec::new();
    for rec in stored.chunks_exact(rl) {
        let c = |k: usize| bits(rec[if nc == 3 { k } else { 0 }]);
        if lobe {
            table.push(vec![c(0), c(1), c(2), bits(rec[nc])]);
            sigma.push(bits(rec[nc + 1]));
        } else if nc == 1 {
            table.push(vec![c(0)]);
        } else {
            table.push(vec![c(0), c(1), c(2), 0]);
        }
    }
    if sigma.is_empty() {
        sigma.push(0);
    }
    (table, sigma)
}

/// The runtime's cumulative tables (`cdf` or `xcdf`) as the files' little-endian f32 bytes.
fn cdf_bytes(gpu: &fiberlut::lut::gpu_layout::GpuTables, name: &str) -> Vec<u8> {
    let v = if name == "cdf" { &gpu.cdf } else { &gpu.xcdf };
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn u16s(data: &[u8]) -> Vec<u16> {
    data.chunks_exact(2)
        .map(|b| u16::from_le_bytes([b[0], b[1]]))
        .collect()
}

/// Check one decoded payload (as read by an independent reader) against the expected bits.
fn check_payload(label: &str, data: &[u8], want: &[Vec<u16>]) {
    let got = u16s(data);
    let per = want[0].len();
    assert_eq!(got.len(), want.len() * per, "{label}: texel count");
    for (r, w) in want.iter().enumerate() {
        assert_eq!(&got[r * per..(r + 1) * per], &w[..], "{label}: texel {r}");
    }
}

#[test]
fn dds_files_read_by_ddsfile_hold_the_flut_values() {
    use ddsfile::{AlphaMode, D3D10ResourceDimension, Dds, DxgiFormat};
    let mut n_texels = 0;
    for (label, bytes) in all_tables() {
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        for m in lut.materials() {
            let (files, sidecar) = encode_material(m, m.name(), Container::Dds).unwrap();
            let (want_table, want_sigma) = expected_bits(m);
            let gpu = m.gpu_tables();
            for ((file, data), e) in files.iter().zip(&sidecar.textures) {
                let what = format!("{label}/{} {file}", m.name());
                let dds = Dds::read(&mut &data[..]).unwrap_or_else(|err| panic!("{what}: {err}"));
                let h10 = dds.header10.as_ref().expect("DX10 header");
                assert_eq!(h10.resource_dimension, D3D10ResourceDimension::Texture2D);
                assert_eq!(h10.alpha_mode, AlphaMode::Custom, "{what}");
                assert_eq!(dds.get_num_array_layers(), e.layers, "{what}");
                assert_eq!(dds.get_num_mipmap_levels(), 1, "{what}");
                assert_eq!((dds.get_width(), dds.get_height()), (e.width, e.height));
                let fmt = dds.get_dxgi_format().unwrap();
                match e.name.as_str() {
                    "table" => {
                        let want_fmt = if want_table[0].len() == 1 {
                            DxgiFormat::R16_Float
                        } else {
                            DxgiFormat::R16G16B16A16_Float
                        };
                        assert_eq!(fmt, want_fmt, "{what}");
                        check_payload(&what, &dds.data, &want_table);
                        n_texels += want_table.len();
                    }
                    "sigma" => {
                        assert_eq!(fmt, DxgiFormat::R16_Float, "{what}");
                        let w: Vec<Vec<u16>> = want_sigma.iter().map(|&s| vec![s]).collect();
                        check_payload(&what, &dds.data, &w);
                    }
                    "albedo" => {
                        assert_eq!(fmt, DxgiFormat::R32G32B32A32_Float, "{what}");
                        let want: Vec<u8> = gpu
                            .albedo
                            .iter()
                            .flatten()
                            .flat_map(|v| v.to_le_bytes())
                            .collect();
                        assert_eq!(dds.data, want, "{what}");
                    }
                    name => {
                        assert_eq!(fmt, DxgiFormat::R32_Float, "{what}");
                        assert_eq!(dds.data, cdf_bytes(&gpu, name), "{what}");
                    }
                }
            }
        }
    }
    println!("DDS: {n_texels} table texels equal the .flut array's f16 bits");
}

#[test]
fn ktx2_files_read_by_ktx2_crate_hold_the_flut_values() {
    use ktx2::dfd::Basic;
    use ktx2::{Format, Reader};
    let mut n_texels = 0;
    for (label, bytes) in all_tables() {
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        for m in lut.materials() {
            let (files, sidecar) = encode_material(m, m.name(), Container::Ktx2).unwrap();
            let (want_table, want_sigma) = expected_bits(m);
            let gpu = m.gpu_tables();
            for ((file, data), e) in files.iter().zip(&sidecar.textures) {
                let what = format!("{label}/{} {file}", m.name());
                let r = Reader::new(&data[..]).unwrap_or_else(|err| panic!("{what}: {err}"));
                let h = r.header();
                let fmt = h.format.unwrap();
                // The descriptor the ktx2 crate derives from the VkFormat on its own.
                let (want_dfd, type_size) = Basic::from_format(fmt).unwrap();
                assert_eq!(r.basic_dfd(), Some(&want_dfd), "{what}: DFD");
                assert_eq!(h.type_size, type_size, "{what}");
                // The value is NUL-terminated UTF-8 (KTX 2.0 §4.1), the crate keeps the NUL.
                assert_eq!(r.writer(), Some("fiberlut-bake\0"));
                assert_eq!(h.supercompression_scheme, None);
                assert_eq!(
                    (h.pixel_width, h.pixel_height, h.pixel_depth),
                    (e.width, e.height, 0)
                );
                assert_eq!(
                    (h.layer_count, h.face_count, h.level_count),
                    (e.layers, 1, 1)
                );
                let levels: Vec<_> = r.levels().collect();
                assert_eq!(levels.len(), 1);
                let data = levels[0].data;
                match e.name.as_str() {
                    "table" => {
                        let want_fmt = if want_table[0].len() == 1 {
                            Format::R16_SFLOAT
                        } else {
                            Format::R16G16B16A16_SFLOAT
                        };
                        assert_eq!(fmt, want_fmt, "{what}");
                        check_payload(&what, data, &want_table);
                        n_texels += want_table.len();
                    }
                    "sigma" => {
                        assert_eq!(fmt, Format::R16_SFLOAT, "{what}");
                        let w: Vec<Vec<u16>> = want_sigma.iter().map(|&s| vec![s]).collect();
                        check_payload(&what, data, &w);
                    }
                    "albedo" => assert_eq!(fmt, Format::R32G32B32A32_SFLOAT, "{what}"),
                    name => {
                        assert_eq!(fmt, Format::R32_SFLOAT, "{what}");
                        assert_eq!(data, &cdf_bytes(&gpu, name)[..], "{what}");
                    }
                }
            }
        }
    }
    println!("KTX2: {n_texels} table texels equal the .flut array's f16 bits");
}

#[test]
fn our_readers_round_trip_and_bytes_are_deterministic() {
    let dir = std::env::temp_dir().join(format!("fiberlut-textures-{}", std::process::id()));
    let (a, b) = (dir.join("a"), dir.join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    let flut = shipped("brown_textured");
    for c in [Container::Dds, Container::Ktx2] {
        let names = write_table_textures(&a, "bt", flut.as_bytes(), c).unwrap();
        let again = write_table_textures(&b, "bt", flut.as_bytes(), c).unwrap();
        assert_eq!(names, again);
        for n in &names {
            assert_eq!(
                std::fs::read(a.join(n)).unwrap(),
                std::fs::read(b.join(n)).unwrap(),
                "{n}"
            );
        }
        let (sidecar, textures) = read_textures(&a.join(sidecar_name("bt", c))).unwrap();
        let lut = Lut::from_bytes(flut.as_bytes()).unwrap();
        let want = material_textures(&lut.materials()[0]).unwrap();
        assert_eq!(textures.len(), TEXTURE_NAMES.len());
        assert_eq!(textures.iter().collect::<Vec<_>>(), want.in_order());
        assert_eq!(sidecar.uniform_words, want.uniform.to_vec());
        assert_eq!(sidecar.lobes, ["r", "tt", "trt", "res"]);
        assert_eq!(sidecar.axes[0].name, "beta");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Overwrite the little-endian u32 at `offset`.
fn set_u32(b: &mut [u8], offset: usize, v: u32) {
    b[offset..offset + 4].copy_from_slice(&v.to_le_bytes());
}

#[test]
fn truncated_or_altered_files_are_rejected_with_named_errors() {
    let flut = shipped("dark_brown");
    let lut = Lut::from_bytes(flut.as_bytes()).unwrap();
    let tex = material_textures(&lut.materials()[0]).unwrap();
    for c in [Container::Dds, Container::Ktx2] {
        let good = c.encode(&tex.table);
        assert_eq!(c.decode(&good).unwrap(), tex.table);
        // Truncated anywhere: in the magic, the header, the texels.
        for cut in [0, 3, 40, 150, good.len() / 2, good.len() - 1] {
            let e = c.decode(&good[..cut]).unwrap_err();
            assert!(
                matches!(
                    e,
                    TextureError::Truncated { .. } | TextureError::BadMagic { .. }
                ),
                "{c:?} cut at {cut}: {e}"
            );
        }
        let mut extra = good.clone();
        extra.push(0);
        assert!(matches!(
            c.decode(&extra).unwrap_err(),
            TextureError::TrailingBytes { extra: 1, .. }
        ));
        let mut magic = good.clone();
        magic[1] ^= 0x20;
        assert!(matches!(
            c.decode(&magic).unwrap_err(),
            TextureError::BadMagic { .. }
        ));
        // Field offsets: (format code, width, layers) in each container.
        let (fmt_at, width_at, layers_at) = match c {
            Container::Dds => (4 + 124, 4 + 12, 4 + 124 + 12),
            Container::Ktx2 => (12, 20, 32),
        };
        let mut fmt = good.clone();
        set_u32(&mut fmt, fmt_at, 71); // a format fiberlut does not write
        assert!(
            matches!(
                c.decode(&fmt).unwrap_err(),
                TextureError::UnsupportedFormat { code: 71, .. }
            ),
            "{c:?}"
        );
        // A hostile size is refused before any allocation.
        let mut huge = good.clone();
        set_u32(&mut huge, layers_at, u32::MAX);
        assert!(
            matches!(
                c.decode(&huge).unwrap_err(),
                TextureError::TooLarge {
                    what: "layer count",
                    ..
                }
            ),
            "{c:?}"
        );
        let mut wide = good.clone();
        set_u32(&mut wide, width_at, tex.table.width + 1);
        assert!(c.decode(&wide).is_err(), "{c:?}: altered width accepted");
    }
    // KTX2: an altered data format descriptor (colour model → YUV) is named.
    let mut dfd = fiberlut_bake::io::ktx2::encode(&tex.table);
    dfd[104 + 12] = 2;
    assert!(matches!(
        fiberlut_bake::io::ktx2::decode(&dfd).unwrap_err(),
        TextureError::DfdMismatch { vk_format: 97 }
    ));
    // One altered texel: only the sidecar's hash can tell, and it does.
    let dir = std::env::temp_dir().join(format!("fiberlut-textures-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for c in [Container::Dds, Container::Ktx2] {
        write_table_textures(&dir, "db", flut.as_bytes(), c).unwrap();
        let p = dir.join(format!("db.table.{}", c.extension()));
        let mut b = std::fs::read(&p).unwrap();
        let last = b.len() - 1;
        b[last] ^= 1;
        std::fs::write(&p, &b).unwrap();
        let e = read_textures(&dir.join(sidecar_name("db", c))).unwrap_err();
        assert!(matches!(e, TextureError::HashMismatch { .. }), "{e}");
        // A sidecar pointing outside its folder is refused.
        let sp = dir.join(sidecar_name("db", c));
        let text = std::fs::read_to_string(&sp).unwrap();
        std::fs::write(&sp, text.replace("\"db.table.", "\"../db.table.")).unwrap();
        let e = read_textures(&sp).unwrap_err();
        assert!(matches!(e, TextureError::Sidecar(_)), "{e}");
        // A sidecar of the earlier texture set (no cdf, xcdf) is refused by its version.
        write_table_textures(&dir, "db", flut.as_bytes(), c).unwrap();
        let text = std::fs::read_to_string(&sp).unwrap();
        let old = text.replace("\"fiberlut_textures\": 2", "\"fiberlut_textures\": 1");
        assert_ne!(old, text);
        std::fs::write(&sp, old).unwrap();
        let e = read_textures(&sp).unwrap_err();
        assert!(e.to_string().contains("version 1 is not 2"), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
