//! Scene input as users give it: OBJ with roles by object name and MTL albedo, glTF with node
//! extras and transforms, a scene TOML, missing normals generated, degenerate input refused or
//! cleaned with the count, welding of split vertices.
#![allow(clippy::needless_range_loop)]

use std::io::Write;
use velum::scene::weld::weld;
use velum::scene::{Role, SceneError, load};

fn write(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::File::create(&p)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    p
}

#[test]
fn obj_parts_get_roles_from_names_and_normals_when_missing() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
    let obj = write(
        dir.path(),
        "s.obj",
        "mtllib m.mtl\no ground\nv -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 3 2\nf 1 4 3\n\
         o awning.occluder\nusemtl red\nv -1 2 -1\nv 1 2 -1\nv 1 2 1\nf 5 7 6\nf 5 5 6\n",
    );
    let m = load(&obj).unwrap();
    assert_eq!(m.parts.len(), 2);
    assert_eq!(m.parts[0].role, Role::Receiver);
    assert_eq!(m.parts[1].role, Role::Occluder);
    assert_eq!(m.parts[1].albedo, [0.8, 0.1, 0.1]);
    assert_eq!(m.triangles.len(), 3, "the degenerate face is dropped");
    // Generated normals face up for the CCW-from-above ground.
    assert!(m.normals[0].y > 0.99, "{}", m.normals[0]);
}

#[test]
fn gltf_nodes_carry_transforms_and_roles_from_extras() {
    let dir = tempfile::tempdir().unwrap();
    // One triangle in the xz plane facing +Y, indices u16, placed twice by two nodes.
    let mut buf = Vec::new();
    for v in [[0.0f32, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]] {
        for c in v {
            buf.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0] {
        buf.extend_from_slice(&i.to_le_bytes());
    }
    std::fs::write(dir.path().join("b.bin"), &buf).unwrap();
    let gltf = r#"{
      "asset": {"version": "2.0"},
      "buffers": [{"uri": "b.bin", "byteLength": 44}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
      "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,0,1]},
        {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}],
      "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0]}}],
      "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
      "nodes": [
        {"name": "floor", "mesh": 0},
        {"name": "roof", "mesh": 0, "translation": [0, 5, 0], "extras": {"velum_role": "occluder"}}],
      "scenes": [{"nodes": [0, 1]}],
      "scene": 0
    }"#;
    let path = write(dir.path(), "s.gltf", gltf);
    let m = load(&path).unwrap();
    assert_eq!(m.triangles.len(), 2);
    let roof = m
        .parts
        .iter()
        .position(|p| p.name.starts_with("roof"))
        .unwrap();
    assert_eq!(m.parts[roof].role, Role::Occluder);
    assert_eq!(m.parts[roof].albedo, [0.2, 0.4, 0.6]);
    let v = m
        .vertex_part
        .iter()
        .position(|&p| p as usize == roof)
        .unwrap();
    assert!((m.positions[v].y - 5.0).abs() < 1e-6);
    assert!(m.normals[v].y > 0.99);
    // A scene TOML over the same file, overriding the floor by name.
    let toml = write(
        dir.path(),
        "scene.toml",
        "[[part]]\nfile = \"s.gltf\"\n[roles]\n\"floor#0\" = \"occluder\"\n",
    );
    let m = load(&toml).unwrap();
    assert!(m.parts.iter().all(|p| p.role == Role::Occluder));
}

#[test]
fn bad_input_is_refused_with_the_file_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let nan = write(
        dir.path(),
        "nan.obj",
        "v 0 0 0\nv 1 0 nan\nv 0 0 1\nf 1 2 3\n",
    );
    let e = load(&nan).unwrap_err().to_string();
    assert!(e.contains("nan.obj"), "{e}");
    let empty = write(
        dir.path(),
        "empty.obj",
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
    );
    assert!(matches!(load(&empty), Err(SceneError::Empty { .. })));
    let unknown = write(dir.path(), "x.stl", "");
    assert!(matches!(load(&unknown), Err(SceneError::Format { .. })));
    let bad_toml = write(
        dir.path(),
        "b.toml",
        "[[part]]\nfile = \"a.obj\"\ngenerate = \"tiers\"\n",
    );
    assert!(
        load(&bad_toml)
            .unwrap_err()
            .to_string()
            .contains("exactly one")
    );
    assert!(load(&dir.path().join("missing.glb")).is_err());
}

#[test]
fn split_crease_vertices_weld() {
    let m = velum::scene::generate::corner(1.0, 2);
    let (_, count) = weld(&m.positions, 1e-5);
    // Two 3×3 grids sharing one row of 3 crease positions.
    assert_eq!(m.positions.len(), 18);
    assert_eq!(count, 15);
}
