//! glTF 2.0 binary (`.glb`) export of a baked scene: one primitive per part (POSITION,
//! NORMAL, TEXCOORD_0 when the scene has it, TEXCOORD_1 = the lightmap UVs), a material per
//! part with `baseColorFactor` = the part's albedo (linear), and for receivers the lightmap as
//! an embedded PNG through the `MOZ_lightmap` material extension `{index, texCoord: 1,
//! intensity}` (Mozilla Hubs; three.js and Blender read the geometry, UVs and image). The HDR
//! layers stay in the EXRs beside the file; `asset.extras.velum` names them. Written by hand
//! (JSON chunk + BIN chunk, 4-byte aligned, glTF 2.0 §4.4), atomically.

use std::path::Path;

use serde_json::{Value, json};

use super::lightmap_mesh::LightmapMesh;
use crate::io::atomic::write_bytes_atomically;
use crate::scene::Role;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

/// What goes into the file besides the mesh.
pub struct GlbOptions<'a> {
    /// The lightmap as a PNG file's bytes (LDR, sRGB-encoded preview).
    pub lightmap_png: &'a [u8],
    /// `MOZ_lightmap.intensity`.
    pub intensity: f32,
    /// Scene name (node and mesh name).
    pub name: &'a str,
    /// Stored as `asset.extras.velum` (metadata, the EXR layers' file names, preview scale).
    pub extras: Value,
}

struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
}

impl Bin {
    fn push(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.data.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }
}

fn f32_bytes(v: impl IntoIterator<Item = f32>) -> Vec<u8> {
    v.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// The `.glb` file's bytes.
pub fn glb_bytes(lm: &LightmapMesh, options: &GlbOptions) -> Vec<u8> {
    let mesh = &lm.mesh;
    let mut bin = Bin {
        data: Vec::new(),
        views: Vec::new(),
    };
    let mut accessors: Vec<Value> = Vec::new();
    let mut materials: Vec<Value> = Vec::new();
    let mut primitives: Vec<Value> = Vec::new();
    let mut by_part: Vec<Vec<[u32; 3]>> = vec![Vec::new(); mesh.parts.len()];
    for t in &mesh.triangles {
        by_part[mesh.vertex_part[t[0] as usize] as usize].push(*t);
    }
    for (p, tris) in by_part.iter().enumerate() {
        if tris.is_empty() {
            continue;
        }
        let part = &mesh.parts[p];
        // Local vertex list of this part, in first-use order.
        let mut local = vec![u32::MAX; mesh.positions.len()];
        let mut verts: Vec<u32> = Vec::new();
        let indices: Vec<u32> = tris
            .iter()
            .flatten()
            .map(|&v| {
                if local[v as usize] == u32::MAX {
                    local[v as usize] = verts.len() as u32;
                    verts.push(v);
                }
                local[v as usize]
            })
            .collect();
        let pos: Vec<_> = verts.iter().map(|&v| mesh.positions[v as usize]).collect();
        let (lo, hi) = pos.iter().fold(
            (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN)),
            |(a, b), p| (a.min(*p), b.max(*p)),
        );
        let mut attribute = |bytes: Vec<u8>, kind: &str, extra: Value| {
            let view = bin.push(&bytes, Some(ARRAY_BUFFER));
            let mut a = json!({"bufferView": view, "componentType": FLOAT, "count": verts.len(), "type": kind});
            if let Value::Object(m) = extra {
                for (k, v) in m {
                    a[k] = v;
                }
            }
            accessors.push(a);
            accessors.len() - 1
        };
        let position = attribute(
            f32_bytes(pos.iter().flat_map(|p| p.to_array())),
            "VEC3",
            json!({"min": lo.to_array(), "max": hi.to_array()}),
        );
        let normal = attribute(
            f32_bytes(verts.iter().flat_map(|&v| {
                mesh.normals[v as usize]
                    .normalize_or(glam::Vec3::Y)
                    .to_array()
            })),
            "VEC3",
            json!({}),
        );
        let mut attributes = json!({"POSITION": position, "NORMAL": normal});
        if let Some(uv0) = &mesh.uvs {
            attributes["TEXCOORD_0"] = json!(attribute(
                f32_bytes(verts.iter().flat_map(|&v| uv0[v as usize])),
                "VEC2",
                json!({})
            ));
        }
        attributes["TEXCOORD_1"] = json!(attribute(
            f32_bytes(verts.iter().flat_map(|&v| lm.uv1[v as usize])),
            "VEC2",
            json!({"min": [0.0, 0.0], "max": [1.0, 1.0]})
        ));
        let view = bin.push(
            &indices
                .iter()
                .flat_map(|i| i.to_le_bytes())
                .collect::<Vec<u8>>(),
            Some(ELEMENT_ARRAY_BUFFER),
        );
        accessors.push(json!({"bufferView": view, "componentType": UNSIGNED_INT, "count": indices.len(), "type": "SCALAR"}));
        let [r, g, b] = part.albedo.map(|c| c.clamp(0.0, 1.0));
        let mut material = json!({
            "name": part.name,
            "pbrMetallicRoughness": {"baseColorFactor": [r, g, b, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
        });
        if part.role == Role::Receiver {
            material["extensions"] = json!({"MOZ_lightmap": {"index": 0, "texCoord": 1, "intensity": options.intensity}});
        }
        materials.push(material);
        primitives.push(json!({
            "attributes": attributes,
            "indices": accessors.len() - 1,
            "material": materials.len() - 1,
            "mode": 4,
        }));
    }
    let image_view = bin.push(options.lightmap_png, None);
    while !bin.data.len().is_multiple_of(4) {
        bin.data.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": concat!("Velum ", env!("CARGO_PKG_VERSION")), "extras": {"velum": options.extras}},
        "extensionsUsed": ["MOZ_lightmap"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": options.name}],
        "meshes": [{"name": options.name, "primitives": primitives}],
        "materials": materials,
        "textures": [{"source": 0, "sampler": 0, "name": "lightmap"}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 33071, "wrapT": 33071}],
        "images": [{"bufferView": image_view, "mimeType": "image/png", "name": "lightmap"}],
        "accessors": accessors,
        "bufferViews": bin.views,
        "buffers": [{"byteLength": bin.data.len()}],
    });
    let mut text = serde_json::to_vec(&doc).expect("a JSON value serialises");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.data.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin.data);
    out
}

/// Writes the `.glb` atomically.
pub fn write_glb(path: &Path, lm: &LightmapMesh, options: &GlbOptions) -> std::io::Result<()> {
    let bytes = glb_bytes(lm, options);
    if bytes.len() > u32::MAX as usize {
        return Err(std::io::Error::other(format!(
            "{}: the scene is {} bytes, over the 4 GiB a .glb can hold",
            path.display(),
            bytes.len()
        )));
    }
    write_bytes_atomically(path, &bytes)
}
