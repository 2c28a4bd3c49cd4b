//! glTF 2.0 (`.gltf` + buffers, or `.glb`) through the `gltf` crate: every mesh primitive of
//! every node of the default scene, node transforms applied (normals by the inverse-transpose),
//! base-colour factor as albedo. A part's role comes, in order, from the load options' name
//! map, the node's extras (`{"velum_role": "occluder"}`), the node or mesh name
//! ([`super::role_from_name`]), else receiver.

use std::collections::HashMap;
use std::path::Path;

use glam::{Mat3, Mat4, Vec3};

use super::{Mesh, Part, Role, SceneError, role_from_name};

/// Options shared by the file loaders.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Role by part name (node, mesh or OBJ object), overriding the file.
    pub roles: HashMap<String, Role>,
    /// Role of parts that name none (receiver when `None`).
    pub default_role: Option<Role>,
    /// Albedo for parts whose material gives none.
    pub default_albedo: Option<[f32; 3]>,
    /// Transform applied to the whole file (scene files: placement).
    pub transform: Option<Mat4>,
}

impl LoadOptions {
    /// The role for a part called `names` (first match wins), with `extra` from the file.
    pub fn role_for(&self, names: &[&str], extra: Option<Role>) -> Role {
        for n in names {
            if let Some(r) = self.roles.get(*n) {
                return *r;
            }
        }
        extra
            .or_else(|| names.iter().find_map(|n| role_from_name(n)))
            .or(self.default_role)
            .unwrap_or_default()
    }
}

fn role_from_extras(extras: &gltf::json::Extras) -> Option<Role> {
    let raw = extras.as_ref()?;
    let v: serde_json::Value = serde_json::from_str(raw.get()).ok()?;
    let r = v.get("velum_role").or_else(|| v.get("role"))?.as_str()?;
    match r.to_ascii_lowercase().as_str() {
        "occluder" => Some(Role::Occluder),
        "receiver" => Some(Role::Receiver),
        _ => None,
    }
}

/// The first external buffer or image (relative or `file:` URI) of a `.gltf` that cannot be
/// opened: its kind, its path and why; `None` when the file itself does not parse or every
/// resource opens.
fn unreadable_resource(path: &Path) -> Option<(&'static str, std::path::PathBuf, std::io::Error)> {
    let doc = gltf::Gltf::open(path).ok()?;
    let base = path.parent().unwrap_or(Path::new(""));
    let buffers = doc.buffers().filter_map(|b| match b.source() {
        gltf::buffer::Source::Uri(uri) => Some(("buffer", uri)),
        gltf::buffer::Source::Bin => None,
    });
    let images = doc.images().filter_map(|i| match i.source() {
        gltf::image::Source::Uri { uri, .. } => Some(("image", uri)),
        gltf::image::Source::View { .. } => None,
    });
    buffers.chain(images).find_map(|(kind, uri)| {
        if uri.starts_with("data:") {
            return None;
        }
        let local = uri.strip_prefix("file://").unwrap_or(uri);
        let resource = base.join(percent_decoded(local));
        std::fs::File::open(&resource)
            .err()
            .map(|why| (kind, resource, why))
    })
}

/// `%20` and the like decoded, as the crate does for relative URIs.
fn percent_decoded(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[k] == b'%'
            && k + 2 < bytes.len()
            && let (Some(h), Some(l)) = (hex(bytes[k + 1]), hex(bytes[k + 2]))
        {
            out.push((h * 16 + l) as u8);
            k += 3;
        } else {
            out.push(bytes[k]);
            k += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Loads a glTF 2.0 file.
pub fn load(path: &Path, options: &LoadOptions) -> Result<Mesh, SceneError> {
    let file = path.display().to_string();
    let (doc, buffers, _images) = gltf::import(path).map_err(|e| SceneError::Read {
        file: file.clone(),
        message: match (&e, unreadable_resource(path)) {
            // The crate's I/O error names neither file: say which buffer or image it was.
            (gltf::Error::Io(_), Some((kind, resource, why))) => {
                format!("cannot read {kind} {}: {why}", resource.display())
            }
            (gltf::Error::Io(io), None) => format!("cannot read: {io}"),
            _ => e.to_string(),
        },
    })?;
    let mut mesh = Mesh::default();
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    let roots: Vec<gltf::Node> = match scene {
        Some(s) => s.nodes().collect(),
        None => doc.nodes().collect(),
    };
    let base = options.transform.unwrap_or(Mat4::IDENTITY);
    let mut stack: Vec<(gltf::Node, Mat4, Option<Role>)> =
        roots.into_iter().map(|n| (n, base, None)).collect();
    while let Some((node, parent, inherited)) = stack.pop() {
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        let node_name = node.name().unwrap_or("").to_string();
        let node_role = role_from_extras(node.extras())
            .or_else(|| role_from_name(&node_name))
            .or(inherited);
        if let Some(m) = node.mesh() {
            let mesh_name = m.name().unwrap_or("").to_string();
            let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
            for (k, prim) in m.primitives().enumerate() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    continue;
                }
                let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
                let Some(pos) = reader.read_positions() else {
                    continue;
                };
                let positions: Vec<Vec3> =
                    pos.map(|p| world.transform_point3(Vec3::from(p))).collect();
                let normals = reader.read_normals().map(|n| {
                    n.map(|v| (normal_matrix * Vec3::from(v)).normalize_or_zero())
                        .collect()
                });
                let uvs = reader.read_tex_coords(0).map(|t| t.into_f32().collect());
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..positions.len() as u32).collect(),
                };
                let mut triangles: Vec<[u32; 3]> =
                    idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
                if world.determinant() < 0.0 {
                    for t in &mut triangles {
                        t.swap(1, 2);
                    }
                }
                let name = if node_name.is_empty() {
                    format!("{mesh_name}#{k}")
                } else {
                    format!("{node_name}#{k}")
                };
                let role = options.role_for(&[&node_name, &mesh_name, &name], node_role);
                let f = prim.material().pbr_metallic_roughness().base_color_factor();
                let albedo = if prim.material().index().is_some() {
                    [f[0], f[1], f[2]]
                } else {
                    options.default_albedo.unwrap_or([0.5; 3])
                };
                mesh.push_part(
                    &file,
                    Part { name, role, albedo },
                    positions,
                    normals,
                    uvs,
                    triangles,
                )?;
            }
        }
        for c in node.children() {
            stack.push((c, world, node_role));
        }
    }
    mesh.finish(&file)?;
    Ok(mesh)
}
