//! Trees and other objects from files: OBJ (tobj) and glTF/glb (gltf), with names mapped to
//! Sylva materials, and per-instance rotation and scaling.

use crate::placement::Placed;
use crate::{Error, Result};
use glam::{Affine3A, Mat4, Quat, Vec3};
use std::collections::BTreeMap;
use std::path::Path;
use sylva_scene::{Aabb, Mesh};

/// Which names of the file are looked up in the material map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NameSource {
    /// OBJ: the `usemtl` material (needs its `.mtl` library); glTF: the material's name.
    Material,
    /// OBJ: the `o`/`g` object or group name; glTF: the mesh's name.
    Group,
}

/// File name → Sylva material index.
pub type MaterialMap = BTreeMap<String, u32>;

fn lookup(map: &MaterialMap, name: Option<&str>, what: &str, path: &Path) -> Result<u32> {
    let Some(name) = name else {
        return Err(Error::Invalid(format!(
            "{}: {what} has no name to map to a material",
            path.display()
        )));
    };
    map.get(name).copied().ok_or_else(|| {
        Error::Invalid(format!(
            "{}: no Sylva material for `{name}` ({what}); map it (known: {})",
            path.display(),
            map.keys().cloned().collect::<Vec<_>>().join(", ")
        ))
    })
}

/// Loads an OBJ file as one mesh, each face's material from `map` by `by` names.
///
/// # Errors
/// A missing or malformed file, a name missing from `map` (the message names it), or faces
/// with no material when `by` is [`NameSource::Material`].
pub fn load_obj(path: &Path, map: &MaterialMap, by: NameSource) -> Result<Mesh> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, mats) = tobj::load_obj(path, &opts)
        .map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
    let mats = mats.unwrap_or_default();
    let mut mesh = Mesh {
        name: stem(path),
        ..Mesh::default()
    };
    for m in &models {
        let material = match by {
            NameSource::Group => lookup(map, Some(&m.name), &format!("group `{}`", m.name), path)?,
            NameSource::Material => {
                let name = m
                    .mesh
                    .material_id
                    .and_then(|i| mats.get(i))
                    .map(|x| x.name.as_str());
                lookup(
                    map,
                    name,
                    &format!("the material of group `{}`", m.name),
                    path,
                )?
            }
        };
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        for t in m.mesh.indices.chunks_exact(3) {
            mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
            mesh.materials.push(material);
        }
    }
    Ok(mesh)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Loads a glTF (`.gltf` or `.glb`) scene (the default scene, else the first) as one mesh in
/// the scene frame, node transforms applied; glTF's +y up is kept as is unless `y_up_to_z_up`
/// turns it into Sylva's +z up (x, y, z) ← (x, −z, y).
///
/// # Errors
/// A missing or malformed file, a non-triangle primitive, or a name missing from `map`.
pub fn load_gltf(
    path: &Path,
    map: &MaterialMap,
    by: NameSource,
    y_up_to_z_up: bool,
) -> Result<Mesh> {
    let (doc, buffers, _) =
        gltf::import(path).map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| Error::Invalid(format!("{}: the file has no scene", path.display())))?;
    let root = if y_up_to_z_up {
        Mat4::from_cols_array_2d(&[
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ])
    } else {
        Mat4::IDENTITY
    };
    let mut mesh = Mesh {
        name: stem(path),
        ..Mesh::default()
    };
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, root)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(m) = node.mesh() {
            for prim in m.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    return Err(Error::Invalid(format!(
                        "{}: mesh `{}` has a {:?} primitive; only triangles are supported",
                        path.display(),
                        m.name().unwrap_or("?"),
                        prim.mode()
                    )));
                }
                let material = match by {
                    NameSource::Material => lookup(
                        map,
                        prim.material().name(),
                        &format!("a material of mesh `{}`", m.name().unwrap_or("?")),
                        path,
                    )?,
                    NameSource::Group => lookup(map, m.name(), "a mesh", path)?,
                };
                let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
                let Some(pos) = reader.read_positions() else {
                    continue;
                };
                let base = mesh.positions.len() as u32;
                mesh.positions
                    .extend(pos.map(|p| world.transform_point3(Vec3::from_array(p))));
                let n = mesh.positions.len() as u32 - base;
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..n).collect(),
                };
                if let Some(&bad) = idx.iter().find(|&&i| i >= n) {
                    return Err(Error::Invalid(format!(
                        "{}: index {bad} out of range ({n} vertices)",
                        path.display()
                    )));
                }
                for t in idx.chunks_exact(3) {
                    mesh.triangles.push([base + t[0], base + t[1], base + t[2]]);
                    mesh.materials.push(material);
                }
            }
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    Ok(mesh)
}

/// The transform of one instance of a model whose bounds (in its own frame, origin at its
/// base) are `bounds`: scaled by `placed.scale` times, if given, `placed.height` over the
/// model's height (max z − min z) or else `placed.crown_diameter` over its larger horizontal
/// extent; rotated about z by `placed.rotation_deg` (clockwise seen from above, like
/// azimuths); moved to (x, y, z) with z = `placed.z` or `ground_z`.
///
/// # Errors
/// A target size for a model that is flat or has no extent in that direction, or a
/// non-positive result.
pub fn instance_transform(bounds: &Aabb, placed: &Placed, ground_z: f64) -> Result<Affine3A> {
    let size = bounds.max - bounds.min;
    let mut s = placed.scale;
    if let Some(h) = placed.height {
        if size.z <= 0.0 {
            return Err(Error::Invalid(
                "a model with no height cannot be scaled to a height".into(),
            ));
        }
        s *= h / size.z as f64;
    } else if let Some(d) = placed.crown_diameter {
        let w = size.x.max(size.y);
        if w <= 0.0 {
            return Err(Error::Invalid(
                "a model with no width cannot be scaled to a crown diameter".into(),
            ));
        }
        s *= d / w as f64;
    }
    if !(s.is_finite() && s > 0.0) {
        return Err(Error::Invalid(format!(
            "instance scale {s} is not positive"
        )));
    }
    let z = placed.z.unwrap_or(ground_z);
    Ok(Affine3A::from_scale_rotation_translation(
        Vec3::splat(s as f32),
        Quat::from_rotation_z(-(placed.rotation_deg as f32).to_radians()),
        Vec3::new(placed.xy[0] as f32, placed.xy[1] as f32, z as f32),
    ))
}

#[cfg(test)]
mod tests;
