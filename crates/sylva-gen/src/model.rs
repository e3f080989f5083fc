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
/// The file is read once ([`sylva_scene::input::MAX_OBJ_BYTES`] at most), and so is each
/// `mtllib` library it names.
///
/// # Errors
/// A missing or malformed file, a file without faces, a name missing from `map` (the message
/// names it), or faces with no material when `by` is [`NameSource::Material`] (the message
/// names the `mtllib` or `usemtl` line at fault).
pub fn load_obj(path: &Path, map: &MaterialMap, by: NameSource) -> Result<Mesh> {
    let bytes = sylva_scene::input::read_capped(path, sylva_scene::input::MAX_OBJ_BYTES).map_err(
        |source| Error::Io {
            path: path.to_path_buf(),
            source,
        },
    )?;
    let text = String::from_utf8_lossy(&bytes);
    let scan = check_obj(&text, path)?;
    let opts = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let base = path.parent().unwrap_or(Path::new("."));
    // Why each material library could not be loaded: (file as named, message).
    let mtl_errors = std::cell::RefCell::new(Vec::<(String, String)>::new());
    let loader = |name: &Path| {
        let full = base.join(name);
        let fail = |m: String| {
            mtl_errors
                .borrow_mut()
                .push((name.display().to_string(), m));
            Err(tobj::LoadError::OpenFileFailed)
        };
        match sylva_scene::input::read_capped(&full, sylva_scene::input::MAX_OBJ_BYTES) {
            Ok(b) => tobj::load_mtl_buf(&mut &b[..])
                .or_else(|e| fail(format!("{}: {e}", full.display()))),
            Err(e) => fail(format!("{}: {e}", full.display())),
        }
    };
    let (models, mats) = tobj::load_obj_buf(&mut &bytes[..], &opts, loader)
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
                if name.is_none() && !m.mesh.indices.is_empty() {
                    return Err(scan.no_material(path, &mats, &mtl_errors.borrow()));
                }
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

/// What the OBJ pre-scan saw of materials: the `mtllib` and `usemtl` lines (line, name) and
/// the first face's line.
struct ObjScan {
    mtllib: Vec<(usize, String)>,
    usemtl: Vec<(usize, String)>,
    first_face: usize,
}

impl ObjScan {
    /// The error for faces that tobj left without a material, naming the line at fault: the
    /// library that could not be read, the `usemtl` name it lacks, or the faces before any
    /// `usemtl`.
    fn no_material(
        &self,
        path: &Path,
        mats: &[tobj::Material],
        mtl_errors: &[(String, String)],
    ) -> Error {
        let at = |line: usize, message: String| Error::Parse {
            path: path.to_path_buf(),
            line,
            message,
        };
        if self.mtllib.is_empty() {
            return at(
                self.first_face,
                "faces without a material: the file names no material library (`mtllib`); \
                 add one, or map group names with `by: group`"
                    .into(),
            );
        }
        if let Some((name, why)) = mtl_errors.first() {
            let line = self
                .mtllib
                .iter()
                .find(|(_, n)| n.split_whitespace().any(|f| f == name))
                .map_or(self.mtllib[0].0, |(l, _)| *l);
            return at(
                line,
                format!("material library `{name}` cannot be read: {why}"),
            );
        }
        let known: Vec<&str> = mats.iter().map(|m| m.name.as_str()).collect();
        if let Some((line, name)) = self
            .usemtl
            .iter()
            .find(|(_, n)| !known.contains(&n.as_str()))
        {
            return at(
                *line,
                format!(
                    "`usemtl {name}`: the material library has no material `{name}` (it has: {})",
                    known.join(", ")
                ),
            );
        }
        at(
            self.first_face,
            "faces before the first `usemtl` line have no material".into(),
        )
    }
}

/// A line-aware pre-scan of OBJ text for what tobj reports without a line or drops silently:
/// non-finite vertex coordinates, faces of fewer than 3 vertices, and vertex indices out of
/// range (0, past the last vertex, or relative before the first).
fn check_obj(text: &str, path: &Path) -> Result<ObjScan> {
    let err = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let is_element = |l: &str, tag: &str| {
        l.strip_prefix(tag)
            .is_some_and(|r| r.starts_with(|c: char| c.is_whitespace()))
    };
    let total = text
        .lines()
        .filter(|l| is_element(l.trim_start(), "v"))
        .count();
    let mut seen = 0usize;
    let mut scan = ObjScan {
        mtllib: Vec::new(),
        usemtl: Vec::new(),
        first_face: 0,
    };
    let mut lines = 0;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        lines = line;
        let l = raw.split('#').next().unwrap_or("").trim();
        if is_element(l, "v") {
            seen += 1;
            for (axis, tok) in ["x", "y", "z"].iter().zip(l[1..].split_whitespace()) {
                if let Ok(v) = tok.parse::<f64>() {
                    if !v.is_finite() {
                        return Err(err(
                            line,
                            format!("vertex {seen}: {axis} = `{tok}` is not a finite number"),
                        ));
                    }
                    sylva_scene::range::MODEL_COORDINATE
                        .check(v)
                        .map_err(|m| err(line, format!("vertex {seen}: {axis} = `{tok}`: {m}")))?;
                }
            }
        } else if is_element(l, "mtllib") {
            scan.mtllib.push((line, l[6..].trim().to_string()));
        } else if is_element(l, "usemtl") {
            scan.usemtl.push((line, l[6..].trim().to_string()));
        } else if is_element(l, "f") {
            if scan.first_face == 0 {
                scan.first_face = line;
            }
            let refs: Vec<&str> = l[1..].split_whitespace().collect();
            if refs.len() < 3 {
                return Err(err(
                    line,
                    format!(
                        "a face needs at least 3 vertices, this one has {} (is the file \
                         truncated?)",
                        refs.len()
                    ),
                ));
            }
            for r in refs {
                let v = r.split('/').next().unwrap_or("");
                let Ok(k) = v.parse::<i64>() else {
                    return Err(err(
                        line,
                        format!("face vertex `{r}`: `{v}` is not a vertex index"),
                    ));
                };
                let ok = match k {
                    0 => false,
                    k if k > 0 => k as u64 <= total as u64,
                    k => k.unsigned_abs() <= seen as u64,
                };
                if !ok {
                    return Err(err(
                        line,
                        format!(
                            "face vertex index {k} is out of range ({}; the file has {total} \
                             vertices, indices start at 1, negative ones count back from the \
                             last vertex read)",
                            if k < 0 {
                                format!("{seen} vertices read before this line")
                            } else {
                                format!("valid: 1..={total}")
                            }
                        ),
                    ));
                }
            }
        }
    }
    if scan.first_face == 0 {
        return Err(err(
            lines.max(1),
            format!(
                "the file has no faces (`f` lines), so no triangles: {} (a model needs at \
                 least one face)",
                if lines == 0 {
                    "it is empty".to_string()
                } else {
                    format!("{total} vertices in {lines} lines")
                }
            ),
        ));
    }
    Ok(scan)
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
    let (doc, buffers) = import_gltf(path)?;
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
    let mut visits = 0usize;
    while let Some((node, parent)) = stack.pop() {
        visits += 1;
        if visits > MAX_GLTF_NODE_VISITS {
            return Err(Error::Invalid(format!(
                "{}: the node hierarchy has a cycle or more than {MAX_GLTF_NODE_VISITS} node \
                 instances",
                path.display()
            )));
        }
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
                let what = format!("mesh {} `{}`", m.index(), m.name().unwrap_or("?"));
                let bad =
                    |msg: String| Error::Invalid(format!("{}: {what}: {msg}", path.display()));
                let Some(pa) = prim.get(&gltf::Semantic::Positions) else {
                    return Err(bad("a primitive has no POSITION attribute".into()));
                };
                check_accessor(&pa, &buffers, "POSITION", true).map_err(bad)?;
                if let Some(ia) = prim.indices() {
                    check_accessor(&ia, &buffers, "indices", false).map_err(bad)?;
                }
                let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
                let Some(pos) = reader.read_positions() else {
                    return Err(bad("the POSITION accessor cannot be read".into()));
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
    // The representable world, after the node transforms (a translation of 1e30 is as far
    // out of it as a vertex there).
    let r = sylva_scene::range::MODEL_COORDINATE;
    if let Some((i, p)) = mesh
        .positions
        .iter()
        .enumerate()
        .find(|(_, p)| !p.to_array().iter().all(|&v| r.contains(f64::from(v))))
    {
        let v = p
            .to_array()
            .into_iter()
            .map(f64::from)
            .find(|&v| !r.contains(v))
            .unwrap_or(f64::NAN);
        return Err(Error::Invalid(format!(
            "{}: vertex {i} at {p} (after its nodes' transforms): {}",
            path.display(),
            r.check(v).err().unwrap_or_default()
        )));
    }
    Ok(mesh)
}

/// Checks an accessor before it is read: its type (POSITION: VEC3 of FLOAT; indices: SCALAR
/// of UNSIGNED_BYTE, _SHORT or _INT), and that its elements lie inside its buffer view and the
/// view inside its buffer's data, so that a file whose counts, offsets or lengths lie is an
/// error naming them instead of an empty or truncated mesh.
fn check_accessor(
    acc: &gltf::Accessor<'_>,
    buffers: &[gltf::buffer::Data],
    what: &str,
    position: bool,
) -> std::result::Result<(), String> {
    use gltf::accessor::{DataType, Dimensions};
    let name = format!("{what} accessor {}", acc.index());
    let (dims, ty) = (acc.dimensions(), acc.data_type());
    let ok = if position {
        dims == Dimensions::Vec3 && ty == DataType::F32
    } else {
        dims == Dimensions::Scalar && matches!(ty, DataType::U8 | DataType::U16 | DataType::U32)
    };
    if !ok {
        let want = if position {
            "VEC3 of FLOAT"
        } else {
            "SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"
        };
        return Err(format!("{name} is {dims:?} of {ty:?}, expected {want}"));
    }
    if acc.sparse().is_some() {
        return Err(format!("{name} is sparse, which Sylva does not read"));
    }
    let Some(view) = acc.view() else {
        return Err(format!("{name} has no buffer view"));
    };
    let size = acc.size();
    let stride = view.stride().unwrap_or(size);
    let count = acc.count();
    if count == 0 {
        return Err(format!("{name} has no elements (count 0)"));
    }
    let need = (count - 1)
        .checked_mul(stride)
        .and_then(|n| n.checked_add(size))
        .and_then(|n| n.checked_add(acc.offset()));
    if need.is_none_or(|n| n > view.length()) {
        return Err(format!(
            "{name}: {count} elements of {size} bytes (stride {stride}) from offset {} do not fit \
             buffer view {}, which is {} bytes long",
            acc.offset(),
            view.index(),
            view.length()
        ));
    }
    let b = view.buffer().index();
    let have = buffers.get(b).map_or(0, |d| d.0.len());
    if view
        .offset()
        .checked_add(view.length())
        .is_none_or(|end| end > have)
    {
        return Err(format!(
            "buffer view {} (bytes {} to {}) lies past the end of buffer {b}, which has {have} \
             bytes",
            view.index(),
            view.offset(),
            view.offset().saturating_add(view.length())
        ));
    }
    Ok(())
}

/// Most nodes a glTF scene may instance (a node reached twice counts twice); a cycle of
/// children reaches this instead of looping.
const MAX_GLTF_NODE_VISITS: usize = 1_000_000;

/// Reads a glTF document and its buffers (not its images), checking first what the `gltf`
/// crate would panic on or report without naming the file: every index into the accessors,
/// buffer views, buffers, meshes, materials, nodes and scenes, and every external buffer file.
fn import_gltf(path: &Path) -> Result<(gltf::Document, Vec<gltf::buffer::Data>)> {
    let bad = |m: String| Error::Invalid(format!("{}: {m}", path.display()));
    let bytes = sylva_scene::input::read_capped(path, sylva_scene::input::MAX_GLTF_BYTES).map_err(
        |source| Error::Io {
            path: path.to_path_buf(),
            source,
        },
    )?;
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice_without_validation(&bytes).map_err(|e| bad(e.to_string()))?;
    let root = document.into_json();
    check_gltf_indices(&root).map_err(bad)?;
    let base = path.parent().unwrap_or(Path::new("."));
    for (i, b) in root.buffers.iter().enumerate() {
        if let Some(uri) = b.uri.as_deref() {
            if uri.starts_with("data:") || uri.contains("://") {
                continue;
            }
            let file = base.join(uri);
            if !file.exists() {
                return Err(bad(format!(
                    "buffer {i} is the file `{uri}`, which does not exist (looked for {})",
                    file.display()
                )));
            }
            sylva_scene::input::check_file(&file, sylva_scene::input::MAX_GLTF_BYTES)
                .map_err(|e| bad(format!("buffer {i} (`{uri}`): {} {e}", file.display())))?;
        }
    }
    // The gltf crate's validation indexes arrays unchecked in places (gltf-json 1.4.1,
    // mesh.rs); the checks above cover what is known, this catches the rest.
    let document = std::panic::catch_unwind(move || gltf::Document::from_json(root))
        .map_err(|_| bad("malformed glTF (the gltf crate's validation failed)".into()))?
        .map_err(|e| bad(format!("invalid glTF: {e}")))?;
    let buffers = gltf::import_buffers(&document, Some(base), blob).map_err(|e| {
        let which = match &e {
            gltf::Error::BufferLength { buffer, .. } => {
                let uri = document
                    .buffers()
                    .nth(*buffer)
                    .and_then(|b| match b.source() {
                        gltf::buffer::Source::Uri(u) if !u.starts_with("data:") => {
                            Some(format!(" (`{u}`)"))
                        }
                        _ => None,
                    })
                    .unwrap_or_default();
                format!("buffer {buffer}{uri}: ")
            }
            _ => String::new(),
        };
        bad(format!("{which}{e}"))
    })?;
    Ok((document, buffers))
}

/// Every index of the glTF JSON is within its array.
fn check_gltf_indices(root: &gltf::json::Root) -> std::result::Result<(), String> {
    let check = |what: &str, i: usize, len: usize, array: &str| {
        if i < len {
            Ok(())
        } else {
            Err(format!(
                "{what} refers to {array} {i}, but the file has {len} {array}s"
            ))
        }
    };
    for (a, acc) in root.accessors.iter().enumerate() {
        if let Some(v) = acc.buffer_view {
            check(
                &format!("accessor {a}"),
                v.value(),
                root.buffer_views.len(),
                "buffer view",
            )?;
        }
    }
    for (v, view) in root.buffer_views.iter().enumerate() {
        check(
            &format!("buffer view {v}"),
            view.buffer.value(),
            root.buffers.len(),
            "buffer",
        )?;
    }
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let what = format!("mesh {m} primitive {p}");
            for (sem, acc) in &prim.attributes {
                let name = match sem {
                    gltf::json::validation::Checked::Valid(s) => s.to_string(),
                    gltf::json::validation::Checked::Invalid => "an unknown attribute".into(),
                };
                check(
                    &format!("{what} attribute {name}"),
                    acc.value(),
                    root.accessors.len(),
                    "accessor",
                )?;
            }
            if let Some(i) = prim.indices {
                check(
                    &format!("{what} indices"),
                    i.value(),
                    root.accessors.len(),
                    "accessor",
                )?;
            }
            if let Some(i) = prim.material {
                check(&what, i.value(), root.materials.len(), "material")?;
            }
            for t in prim.targets.iter().flatten() {
                for acc in [t.positions, t.normals, t.tangents].into_iter().flatten() {
                    check(
                        &format!("{what} morph target"),
                        acc.value(),
                        root.accessors.len(),
                        "accessor",
                    )?;
                }
            }
        }
    }
    for (n, node) in root.nodes.iter().enumerate() {
        if let Some(m) = node.mesh {
            check(&format!("node {n}"), m.value(), root.meshes.len(), "mesh")?;
        }
        for c in node.children.iter().flatten() {
            check(&format!("node {n}"), c.value(), root.nodes.len(), "node")?;
        }
    }
    for (s, scene) in root.scenes.iter().enumerate() {
        for n in &scene.nodes {
            check(&format!("scene {s}"), n.value(), root.nodes.len(), "node")?;
        }
    }
    if let Some(s) = root.scene {
        check("the default scene", s.value(), root.scenes.len(), "scene")?;
    }
    Ok(())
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
