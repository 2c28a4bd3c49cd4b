//! The `.glb` a bake writes, read back with the `gltf` crate: every primitive has as many
//! TEXCOORD_1 as POSITION entries, the UVs lie in [0, 1] and land on the texels of the same
//! place in the world, the embedded lightmap decodes at the atlas's size, receivers' materials
//! carry `MOZ_lightmap {index, texCoord: 1, intensity}` and the albedo as baseColorFactor.

use glam::Vec3;
use velum::bake::irradiance::SkyLight;
use velum::bake::output::write_scene_glb;
use velum::bake::{AtlasOptions, BakeOptions, bake_mesh};
use velum::io::metadata::Metadata;
use velum::panorama::Panorama;
use velum::scene::generate::plane;
use velum::scene::theatre::shapes::{cuboid, part};
use velum::scene::{Mesh, Role};
use velum::sky::SunLight;

fn scene() -> Mesh {
    let mut mesh = plane(6.0, 3);
    let wall = part(&mut mesh, "wall", Role::Receiver, [0.6, 0.5, 0.4]);
    cuboid(
        &mut mesh,
        wall,
        Vec3::new(-0.5, 0.0, -2.0),
        Vec3::new(0.5, 2.0, 2.0),
        false,
    );
    let post = part(&mut mesh, "post", Role::Occluder, [0.2, 0.3, 0.4]);
    cuboid(
        &mut mesh,
        post,
        Vec3::new(2.0, 0.0, 2.0),
        Vec3::new(2.2, 3.0, 2.2),
        false,
    );
    mesh.finish("glb test").unwrap();
    mesh
}

fn json_chunk(bytes: &[u8]) -> serde_json::Value {
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes(bytes[4..8].try_into().unwrap()), 2);
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
        bytes.len()
    );
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(len % 4, 0);
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

#[test]
fn glb_carries_lightmap_uvs_image_and_moz_lightmap() {
    let mesh = scene();
    let light = SkyLight {
        panorama: Panorama::from_fn(32, |_| [1000.0; 3]).unwrap(),
        sun: SunLight::dark(Vec3::Y, 1.0),
    };
    let options = BakeOptions {
        sun_samples: 0,
        sky_samples: 16,
        bounces: 0,
        ..BakeOptions::default()
    };
    let density = 4.0;
    let baked = bake_mesh(
        &mesh,
        AtlasOptions {
            texels_per_m: density,
            ..AtlasOptions::default()
        },
        &light,
        &options,
    )
    .unwrap();
    let lm = &baked.mesh;
    assert_eq!(lm.uv1.len(), lm.mesh.positions.len());
    assert_eq!(lm.mesh.triangles.len(), mesh.triangles.len());
    // Each receiver triangle's UV centroid lands on a texel within ~1 texel of its world centroid.
    let (w, h) = (lm.width, lm.height);
    let mut checked = 0;
    for t in &lm.mesh.triangles {
        if lm.mesh.role(t[0] as usize) != Role::Receiver {
            continue;
        }
        let uv = t.iter().fold([0.0f32; 2], |a, &v| {
            [
                a[0] + lm.uv1[v as usize][0] / 3.0,
                a[1] + lm.uv1[v as usize][1] / 3.0,
            ]
        });
        let (x, y) = ((uv[0] * w as f32) as usize, (uv[1] * h as f32) as usize);
        let k = baked.scene.texels.texel_of_pixel[y * w + x];
        assert_ne!(k, u32::MAX, "UV centroid {uv:?} falls in the gutter");
        let centre: Vec3 = t
            .iter()
            .map(|&v| lm.mesh.positions[v as usize])
            .sum::<Vec3>()
            / 3.0;
        let d = (baked.scene.texels.texels[k as usize].position - centre).length();
        assert!(
            d <= 1.5 / density,
            "texel {d} m from the triangle's centroid"
        );
        checked += 1;
    }
    assert!(checked > 20, "{checked}");

    let dir = tempfile::tempdir().unwrap();
    let path = write_scene_glb(dir.path(), lm, &baked.maps, &Metadata::default(), "test").unwrap();
    let (doc, buffers, images) = gltf::import(&path).unwrap();
    assert!(doc.extensions_used().any(|e| e == "MOZ_lightmap"));
    assert_eq!(images.len(), 1);
    assert_eq!(
        (images[0].width as usize, images[0].height as usize),
        (w, h)
    );
    assert!(images[0].pixels.iter().any(|&p| p > 0));
    let mut primitives = 0;
    let mut vertices = 0;
    for m in doc.meshes() {
        for p in m.primitives() {
            primitives += 1;
            let reader = p.reader(|b| Some(&buffers[b.index()]));
            let n = reader.read_positions().unwrap().count();
            let uv1: Vec<[f32; 2]> = reader.read_tex_coords(1).unwrap().into_f32().collect();
            assert_eq!(uv1.len(), n, "TEXCOORD_1 count == POSITION count");
            assert!(
                uv1.iter()
                    .flatten()
                    .all(|c| (0.0..=1.0).contains(c) && c.is_finite())
            );
            assert_eq!(reader.read_normals().unwrap().count(), n);
            vertices += n;
        }
    }
    assert_eq!(primitives, 3, "one primitive per part");
    assert_eq!(vertices, lm.mesh.positions.len());
    // The extension and the albedo, from the JSON chunk itself.
    let json = json_chunk(&std::fs::read(&path).unwrap());
    for m in json["materials"].as_array().unwrap() {
        let name = m["name"].as_str().unwrap();
        let p = mesh.parts.iter().find(|p| p.name == name).unwrap();
        let f = &m["pbrMetallicRoughness"]["baseColorFactor"];
        for c in 0..3 {
            assert!((f[c].as_f64().unwrap() - f64::from(p.albedo[c])).abs() < 1e-6);
        }
        let ext = &m["extensions"]["MOZ_lightmap"];
        if p.role == Role::Receiver {
            assert_eq!(ext["texCoord"], 1);
            assert_eq!(ext["index"], 0);
            assert!(ext["intensity"].as_f64().unwrap() > 0.0);
        } else {
            assert!(ext.is_null(), "occluder '{name}' has no lightmap");
        }
    }
    // Written atomically: nothing but the file in the directory.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
