//! The scene file: binary glTF 2.0 (`.glb`) with `EXT_mesh_gpu_instancing`.
//!
//! A Sylva scene file opens in ordinary glTF viewers (Blender, three.js) and reads back into
//! exactly the [`Scene`] that was written. Its layout:
//!
//! - **Meshes.** One glTF mesh per Sylva mesh that has triangles. All its primitives share one
//!   `POSITION` accessor holding the Sylva vertices in order; there is one primitive per material
//!   the mesh uses (in order of first use), holding that material's triangles in their original
//!   order, so viewers show the materials. When the mesh's materials are not already in contiguous
//!   runs, the Sylva extras name an accessor (`triangle_order`) giving the primitive of each
//!   original triangle, from which the exact triangle order is rebuilt.
//! - **Materials.** glTF material `i` is Sylva material `i`, named after it; `baseColorFactor` is
//!   the reflectance in bands named `red`, `green` and `blue` when all three exist, else the mean
//!   reflectance over the bands, as grey; `doubleSided` is true for thin (transmitting) materials.
//! - **Instances.** One node per Sylva mesh that has instances (in order of first use), carrying
//!   `EXT_mesh_gpu_instancing` with `TRANSLATION`, `ROTATION` and `SCALE` accessors for all its
//!   instances. The extension is listed in `extensionsUsed` but not in `extensionsRequired`, so a
//!   viewer without it still opens the file (showing one copy of each mesh). When the instances are
//!   not grouped by mesh in the scene's order, the extras name an accessor (`instance_order`) with
//!   the node of each instance. (Instances of a mesh without triangles, which has no glTF mesh
//!   and so cannot use the extension, keep the same attributes in the node's
//!   `extras.sylva_instancing`.)
//! - **Exact transforms.** A TRS triple is decomposed from each affine transform in `f64`, so what
//!   viewers show is right to about 1e-7, but recomposing it in `f32` seldom gives back the same
//!   bits. Wherever it would not, the node also carries the custom instancing attribute
//!   `_SYLVA_LINEAR` (a `MAT3` float accessor: the exact 3 × 3 linear part, column-major; the
//!   translation is stored exactly in `TRANSLATION`). That costs 36 bytes per instance on top of
//!   TRS's 40, and makes the round trip bit-exact, so a scene's [`Scene::content_hash`] and its
//!   renders are the same whether it came from the generator or from the file. A transform with
//!   shear (columns of its linear part not orthogonal to within 1e-4 relative) cannot be shown by
//!   any viewer, since glTF has no sheared node or instance transform, and is refused by
//!   [`to_bytes`] with [`Error::Invalid`]; mirrors (negative determinant) are stored as a negative
//!   x scale.
//! - **Sylva's own data** sits in `asset.extras.sylva` as JSON: the format `version`
//!   ([`FORMAT_VERSION`]), the tile and boundary, `ground_mesh`, the materials (per-band ρ and τ,
//!   temperatures) and, per Sylva mesh, its name and the indices of its positions accessor, glTF
//!   mesh and node. Floating-point values are written so that they read back bit for bit. A
//!   scene generated from an experiment also records its [`Provenance`] there (`provenance`:
//!   the experiment's name, file hash and object names), which readers of older files lack.
//!
//! Ghost instances are not stored: [`Scene::traced_instances`] derives them from the tile.
//!
//! For viewers without the extension, [`to_bytes_flattened`] writes the same meshes with one
//! plain node per instance instead (an export for viewing, which [`read`] refuses).
//!
//! Reading is done with `serde_json` and a small accessor reader of this module rather than the
//! `gltf` crate, which does not know `EXT_mesh_gpu_instancing`. Every malformed input (truncated
//! file, wrong magic, bad JSON, an accessor outside its buffer, a newer format version, missing
//! Sylva extras) is an [`Error::Format`], and so is a scene that fails [`Scene::validate`] or
//! whose TRS disagrees with its `_SYLVA_LINEAR`. Reading never panics, and since no byte of the
//! BIN chunk is read twice, memory stays within a small multiple of the file's size. A node
//! without `_SYLVA_LINEAR` is read from its TRS alone (with glTF's defaults for missing
//! attributes), so hand-made files need not write it; nodes no Sylva mesh names are ignored.

use crate::{Error, Instance, Material, Mesh, Optics, Result, Scene, Temperature, Tile};
use glam::{Affine3A, DMat3, DQuat, DVec3, Mat3A, Quat, Vec3, Vec3A};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The version of the Sylva extras written by this build; files with a newer version are
/// refused.
pub const FORMAT_VERSION: u32 = 1;

/// The glTF extension that carries the instances.
pub const INSTANCING_EXTENSION: &str = "EXT_mesh_gpu_instancing";

/// The custom instancing attribute holding the exact 3 × 3 linear part of each transform.
pub const LINEAR_ATTRIBUTE: &str = "_SYLVA_LINEAR";

/// Largest relative |cᵢ·cⱼ| / (|cᵢ||cⱼ|) between columns of a transform's linear part accepted
/// as rotation × scale; beyond it the transform is sheared.
pub const SHEAR_TOLERANCE: f64 = 1e-4;

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const FLOAT: u32 = 5126;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const TRIANGLES: u32 = 4;

/// Writes `scene` to `path` as a `.glb`, atomically and with the umask's mode
/// ([`sylva_atomic::write_atomic`]).
///
/// # Errors
/// [`Error::Invalid`] if the scene fails [`Scene::validate`], has a non-finite temperature or a
/// sheared transform; [`Error::Io`] if the file cannot be written.
pub fn write(scene: &Scene, path: &Path) -> Result<()> {
    write_with_provenance(scene, None, path)
}

/// [`write()`], recording where the scene came from (`asset.extras.sylva.provenance`).
///
/// # Errors
/// As [`write()`].
pub fn write_with_provenance(
    scene: &Scene,
    provenance: Option<&Provenance>,
    path: &Path,
) -> Result<()> {
    let bytes = to_bytes_with_provenance(scene, provenance)?;
    sylva_atomic::write_atomic(path, &bytes).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Encodes `scene` as the bytes of a `.glb` file (see the module documentation for the layout).
/// The same scene always gives the same bytes.
///
/// # Errors
/// [`Error::Invalid`] if the scene fails [`Scene::validate`], has a non-finite temperature, a
/// sheared transform or is too large for a GLB container (4 GiB).
pub fn to_bytes(scene: &Scene) -> Result<Vec<u8>> {
    to_bytes_with_provenance(scene, None)
}

/// [`to_bytes`], recording where the scene came from.
///
/// # Errors
/// As [`to_bytes`].
pub fn to_bytes_with_provenance(scene: &Scene, provenance: Option<&Provenance>) -> Result<Vec<u8>> {
    scene.validate()?;
    for m in &scene.materials {
        if let Some(t) = m.temperature {
            if !t.sunlit_k.is_finite() || !t.shaded_k.is_finite() {
                return Err(Error::Invalid(format!(
                    "material `{}`: temperatures must be finite",
                    m.name
                )));
            }
        }
    }
    let (json, bin) = encode(scene, provenance, Layout::Instanced)?;
    assemble(&json, &bin)
}

/// Encodes `scene` as a flattened `.glb` for viewers without `EXT_mesh_gpu_instancing`
/// (trimesh, for one): the same meshes and materials, and one plain glTF node per instance with
/// the instance's transform (translation, rotation, scale) referencing its shared mesh, so any
/// glTF 2.0 reader sees every object in place with no extension and no copied triangles. The
/// file carries no Sylva extras (only `asset.extras.sylva_flattened`), so [`read`] refuses it:
/// it is an export for viewing, and the instanced file stays the scene file. Instances of a
/// mesh without triangles are left out (there is nothing to show).
///
/// # Errors
/// As [`to_bytes`].
pub fn to_bytes_flattened(scene: &Scene) -> Result<Vec<u8>> {
    scene.validate()?;
    let (json, bin) = encode(scene, None, Layout::Flattened)?;
    assemble(&json, &bin)
}

/// Writes [`to_bytes_flattened`] to `path`, atomically like [`write()`].
///
/// # Errors
/// As [`to_bytes_flattened`]; [`Error::Io`] if the file cannot be written.
pub fn write_flattened(scene: &Scene, path: &Path) -> Result<()> {
    let bytes = to_bytes_flattened(scene)?;
    sylva_atomic::write_atomic(path, &bytes).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The key of `asset.extras` that marks a flattened export.
const FLATTENED_EXTRAS: &str = "sylva_flattened";

/// How instances are written.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// One node per mesh with `EXT_mesh_gpu_instancing` (the scene file).
    Instanced,
    /// One plain node per instance (a viewer export).
    Flattened,
}

/// Reads a `.glb` written by [`write()`].
///
/// # Errors
/// [`Error::Io`] if the file cannot be read; [`Error::Format`], naming the file and the problem,
/// if it is not a valid Sylva scene file.
pub fn read(path: &Path) -> Result<Scene> {
    read_with_provenance(path).map(|(scene, _)| scene)
}

/// [`read()`], with where the scene came from when the file records it (`None` for files of
/// older versions and hand-made ones).
///
/// # Errors
/// As [`read()`].
pub fn read_with_provenance(path: &Path) -> Result<(Scene, Option<Provenance>)> {
    let bytes =
        crate::input::read_capped(path, crate::input::MAX_SCENE_BYTES).map_err(|source| {
            Error::Io {
                path: path.to_path_buf(),
                source,
            }
        })?;
    decode(&bytes).map_err(|reason| Error::Format {
        path: path.to_path_buf(),
        reason,
    })
}

/// Decodes the bytes of a `.glb` file written by [`to_bytes`]; errors name the path `<memory>`.
///
/// # Errors
/// [`Error::Format`] describing the problem if the bytes are not a valid Sylva scene file.
pub fn from_bytes(bytes: &[u8]) -> Result<Scene> {
    from_bytes_with_provenance(bytes).map(|(scene, _)| scene)
}

/// [`from_bytes`], with the recorded [`Provenance`] if any.
///
/// # Errors
/// As [`from_bytes`].
pub fn from_bytes_with_provenance(bytes: &[u8]) -> Result<(Scene, Option<Provenance>)> {
    decode(bytes).map_err(|reason| Error::Format {
        path: PathBuf::from("<memory>"),
        reason,
    })
}

/// Where a scene file came from: the experiment that generated it, as `sylva generate` records
/// it, so that rendering it with another experiment can be noticed.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// The experiment's name.
    pub experiment: String,
    /// BLAKE3 (hex) of the experiment file's bytes.
    pub experiment_hash: String,
    /// The experiment's object names, in file order.
    pub objects: Vec<String>,
}

// ---------------------------------------------------------------------------------------------
// The glTF JSON subset Sylva writes and reads.

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct Root {
    asset: Asset,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    extensions_used: Vec<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    extensions_required: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scene: Option<u32>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    scenes: Vec<GltfScene>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    nodes: Vec<Node>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    meshes: Vec<GltfMesh>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    materials: Vec<GltfMaterial>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    accessors: Vec<Accessor>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    buffer_views: Vec<BufferView>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    buffers: Vec<Buffer>,
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct Asset {
    version: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    min_version: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    generator: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    extras: Option<serde_json::Value>,
}

#[derive(Serialize, Deserialize)]
struct GltfScene {
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    nodes: Vec<u32>,
}

#[derive(Serialize, Deserialize, Default)]
struct Node {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mesh: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    extensions: Option<NodeExtensions>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    extras: Option<NodeExtras>,
    // Written only by the flattened export (one node per instance); the instanced file's nodes
    // sit at the origin and a node transform in it is refused.
    #[serde(default, skip_serializing)]
    matrix: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    translation: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rotation: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scale: Option<serde_json::Value>,
}

#[derive(Serialize, Deserialize)]
struct NodeExtensions {
    #[serde(
        rename = "EXT_mesh_gpu_instancing",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    instancing: Option<Instancing>,
}

/// Instances of a mesh without triangles (which can have no glTF mesh, and so no instancing
/// extension) are kept in the node's extras in the same form.
#[derive(Serialize, Deserialize)]
struct NodeExtras {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sylva_instancing: Option<Instancing>,
}

#[derive(Serialize, Deserialize)]
struct Instancing {
    attributes: BTreeMap<String, u32>,
}

#[derive(Serialize, Deserialize)]
struct GltfMesh {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    primitives: Vec<Primitive>,
}

#[derive(Serialize, Deserialize)]
struct Primitive {
    attributes: BTreeMap<String, u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    indices: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    material: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mode: Option<u32>,
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct GltfMaterial {
    name: String,
    pbr_metallic_roughness: Pbr,
    double_sided: bool,
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct Pbr {
    base_color_factor: [f64; 4],
    metallic_factor: f64,
    roughness_factor: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct Accessor {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    buffer_view: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    byte_offset: Option<u64>,
    component_type: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normalized: Option<bool>,
    count: u64,
    #[serde(rename = "type")]
    kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    min: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sparse: Option<serde_json::Value>,
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct BufferView {
    buffer: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    byte_offset: Option<u64>,
    byte_length: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    byte_stride: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    target: Option<u32>,
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct Buffer {
    byte_length: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    uri: Option<String>,
}

/// `asset.extras.sylva`.
#[derive(Serialize, Deserialize)]
struct SylvaExtras {
    version: u32,
    tile: Tile,
    /// World coordinates of the local origin (absent in files written before it existed: 0).
    #[serde(default)]
    origin: [f64; 3],
    ground_mesh: Option<u32>,
    materials: Vec<MaterialJson>,
    meshes: Vec<MeshJson>,
    /// Accessor with the node of each instance, when instances are not grouped by node.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    instance_order: Option<u32>,
    /// The experiment the scene was generated from, when recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    provenance: Option<Provenance>,
}

#[derive(Serialize, Deserialize)]
struct MaterialJson {
    name: String,
    optics: BTreeMap<String, OpticsJson>,
    temperature: Option<Temperature>,
}

#[derive(Serialize, Deserialize)]
struct OpticsJson {
    reflectance: f64,
    transmittance: f64,
}

#[derive(Serialize, Deserialize)]
struct MeshJson {
    name: String,
    /// Accessor of the vertex positions (`None` for a mesh without vertices).
    positions: Option<u32>,
    /// glTF mesh (`None` for a mesh without triangles).
    mesh: Option<u32>,
    /// glTF node holding the instances (`None` for a mesh without instances).
    node: Option<u32>,
    /// Accessor with the primitive of each triangle, when triangles are not grouped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    triangle_order: Option<u32>,
}

// ---------------------------------------------------------------------------------------------
// Writing.

/// The BIN chunk under construction, with its buffer views and accessors.
#[derive(Default)]
struct BinBuilder {
    data: Vec<u8>,
    views: Vec<BufferView>,
    accessors: Vec<Accessor>,
}

impl BinBuilder {
    /// Appends `bytes` as a new buffer view and an accessor over all of it.
    fn accessor(
        &mut self,
        bytes: &[u8],
        component_type: u32,
        kind: &str,
        count: usize,
        target: Option<u32>,
    ) -> u32 {
        self.data.resize(self.data.len().next_multiple_of(4), 0);
        let offset = self.data.len() as u64;
        self.data.extend_from_slice(bytes);
        self.views.push(BufferView {
            buffer: 0,
            byte_offset: (offset > 0).then_some(offset),
            byte_length: bytes.len() as u64,
            byte_stride: None,
            target,
        });
        self.accessors.push(Accessor {
            buffer_view: Some((self.views.len() - 1) as u32),
            byte_offset: None,
            component_type,
            normalized: None,
            count: count as u64,
            kind: kind.into(),
            min: None,
            max: None,
            sparse: None,
        });
        (self.accessors.len() - 1) as u32
    }

    /// A SCALAR accessor of small unsigned integers in the narrowest component type that holds
    /// values below `limit`.
    fn uint_accessor(&mut self, values: &[u32], limit: usize, target: Option<u32>) -> u32 {
        if limit <= 1 << 8 {
            let b: Vec<u8> = values.iter().map(|&v| v as u8).collect();
            self.accessor(&b, UNSIGNED_BYTE, "SCALAR", values.len(), target)
        } else if limit < 1 << 16 {
            // 65535 is the primitive-restart value of 16-bit indices, hence the strict bound.
            let b: Vec<u8> = values
                .iter()
                .flat_map(|&v| (v as u16).to_le_bytes())
                .collect();
            self.accessor(&b, UNSIGNED_SHORT, "SCALAR", values.len(), target)
        } else {
            let b: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
            self.accessor(&b, UNSIGNED_INT, "SCALAR", values.len(), target)
        }
    }

    fn f32_accessor(&mut self, values: &[f32], kind: &str, target: Option<u32>) -> u32 {
        let n = components(kind).expect("a known accessor type");
        let b: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&b, FLOAT, kind, values.len() / n, target)
    }
}

/// Groups `keys` by value in order of first appearance: the distinct keys, the group of each
/// element, and whether each group's elements already form one contiguous run (so that
/// concatenating the groups restores the order).
fn group_by_first_use(keys: &[u32]) -> (Vec<u32>, Vec<u32>, bool) {
    let mut distinct: Vec<u32> = Vec::new();
    let mut index: BTreeMap<u32, u32> = BTreeMap::new();
    let mut group_of = Vec::with_capacity(keys.len());
    let mut runs = 0usize;
    for (i, &k) in keys.iter().enumerate() {
        let g = *index.entry(k).or_insert_with(|| {
            distinct.push(k);
            (distinct.len() - 1) as u32
        });
        if i == 0 || keys[i - 1] != k {
            runs += 1;
        }
        group_of.push(g);
    }
    let contiguous = runs == distinct.len();
    (distinct, group_of, contiguous)
}

/// Writes `x` into JSON so that reading it back as `f64` and rounding to `f32` gives `x` again:
/// the shortest decimal of `x` when that is safe, else the exact widened value.
fn json_f32(x: f32) -> f64 {
    let short: f64 = x.to_string().parse().unwrap_or(x as f64);
    if short as f32 == x {
        short
    } else {
        x as f64
    }
}

/// The display colour of a material: reflectance in `red`/`green`/`blue` bands when all exist,
/// else the mean reflectance as grey, else mid grey.
fn base_color(m: &Material) -> [f64; 4] {
    let band = |b: &str| m.optics.get(b).map(|o| o.reflectance as f64);
    let rgb = match (band("red"), band("green"), band("blue")) {
        (Some(r), Some(g), Some(b)) => [r, g, b],
        _ if !m.optics.is_empty() => {
            let mean = m.optics.values().map(|o| o.reflectance as f64).sum::<f64>()
                / m.optics.len() as f64;
            [mean; 3]
        }
        _ => [0.5; 3],
    };
    let c = rgb.map(|v| json_f32(v.clamp(0.0, 1.0) as f32));
    [c[0], c[1], c[2], 1.0]
}

/// Rotation and scale of a linear part `m = R · diag(s)`, computed in `f64`; the quaternion is
/// unit with w ≥ 0. A negative determinant becomes a negative x scale (or flips a zero-scale
/// axis). Zero columns get a scale of 0 and any direction that completes a rotation.
///
/// Errors name the shear when the columns are not orthogonal to within [`SHEAR_TOLERANCE`].
fn decompose(m: &Mat3A) -> std::result::Result<(Quat, Vec3), String> {
    let cols = [m.x_axis, m.y_axis, m.z_axis].map(|c| Vec3::from(c).as_dvec3());
    let mut s = cols.map(DVec3::length);
    for i in 0..3 {
        for j in i + 1..3 {
            let d = cols[i].dot(cols[j]).abs();
            if d > SHEAR_TOLERANCE * s[i] * s[j] {
                return Err(format!(
                    "its linear part is sheared (columns {i} and {j} have cosine {:.3e}); glTF \
                     can only hold rotation × scale",
                    d / (s[i] * s[j])
                ));
            }
        }
    }
    let mut u: [Option<DVec3>; 3] = [0, 1, 2].map(|i| (s[i] > 0.0).then(|| cols[i] / s[i]));
    match u.iter().filter(|c| c.is_none()).count() {
        0 => {}
        1 => {
            let k = u.iter().position(Option::is_none).expect("one zero column");
            let (a, b) = (
                u[(k + 1) % 3].expect("nonzero"),
                u[(k + 2) % 3].expect("nonzero"),
            );
            u[k] = Some(a.cross(b).normalize());
        }
        2 => {
            let k = u
                .iter()
                .position(Option::is_some)
                .expect("one nonzero column");
            let (p, q) = u[k].expect("nonzero").any_orthonormal_pair();
            u[(k + 1) % 3] = Some(p);
            u[(k + 2) % 3] = Some(q);
        }
        _ => u = [Some(DVec3::X), Some(DVec3::Y), Some(DVec3::Z)],
    }
    let mut u = u.map(|c| c.expect("completed above"));
    if u[0].dot(u[1].cross(u[2])) < 0.0 {
        // Flip an axis of zero scale if there is one (the matrix is unchanged), else mirror x.
        let k = s.iter().position(|&v| v == 0.0).unwrap_or(0);
        u[k] = -u[k];
        s[k] = -s[k];
    }
    let mut q = DQuat::from_mat3(&DMat3::from_cols(u[0], u[1], u[2])).normalize();
    if q.w < 0.0 {
        q = -q;
    }
    Ok((q.as_quat(), DVec3::from(s).as_vec3()))
}

/// `t · R(q) · diag(s)` in plain `f32` arithmetic (spelled out so that writer and reader agree
/// bit for bit whatever library version does the arithmetic elsewhere).
fn compose(t: Vec3, q: Quat, s: Vec3) -> Affine3A {
    let (x, y, z, w) = (q.x, q.y, q.z, q.w);
    let (x2, y2, z2) = (x + x, y + y, z + z);
    let (xx, xy, xz) = (x * x2, x * y2, x * z2);
    let (yy, yz, zz) = (y * y2, y * z2, z * z2);
    let (wx, wy, wz) = (w * x2, w * y2, w * z2);
    let c0 = Vec3::new(1.0 - (yy + zz), xy + wz, xz - wy) * s.x;
    let c1 = Vec3::new(xy - wz, 1.0 - (xx + zz), yz + wx) * s.y;
    let c2 = Vec3::new(xz + wy, yz - wx, 1.0 - (xx + yy)) * s.z;
    Affine3A {
        matrix3: Mat3A::from_cols(c0.into(), c1.into(), c2.into()),
        translation: t.into(),
    }
}

fn bits(a: &Affine3A) -> [u32; 12] {
    a.to_cols_array().map(f32::to_bits)
}

fn encode(
    scene: &Scene,
    provenance: Option<&Provenance>,
    layout: Layout,
) -> Result<(Vec<u8>, Vec<u8>)> {
    let mut bin = BinBuilder::default();
    let mut gltf_meshes = Vec::new();
    let mut mesh_json = Vec::with_capacity(scene.meshes.len());
    for mesh in &scene.meshes {
        let positions = (!mesh.positions.is_empty()).then(|| {
            let flat: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
            let target = (!mesh.triangles.is_empty()).then_some(ARRAY_BUFFER);
            let a = bin.f32_accessor(&flat, "VEC3", target);
            let b = mesh.bounds();
            let acc = &mut bin.accessors[a as usize];
            acc.min = Some(b.min.to_array().map(f64::from).to_vec());
            acc.max = Some(b.max.to_array().map(f64::from).to_vec());
            a
        });
        let mut json = MeshJson {
            name: mesh.name.clone(),
            positions,
            mesh: None,
            node: None,
            triangle_order: None,
        };
        if let (Some(pos), false) = (positions, mesh.triangles.is_empty()) {
            let (materials, group_of, contiguous) = group_by_first_use(&mesh.materials);
            let mut indices: Vec<Vec<u32>> = vec![Vec::new(); materials.len()];
            for (t, &g) in mesh.triangles.iter().zip(&group_of) {
                indices[g as usize].extend_from_slice(t);
            }
            let nv = mesh.positions.len();
            let primitives = materials
                .iter()
                .zip(&indices)
                .map(|(&m, idx)| Primitive {
                    attributes: BTreeMap::from([("POSITION".to_string(), pos)]),
                    indices: Some(bin.uint_accessor(idx, nv.max(257), Some(ELEMENT_ARRAY_BUFFER))),
                    material: Some(m),
                    mode: None,
                })
                .collect();
            if !contiguous {
                json.triangle_order = Some(bin.uint_accessor(&group_of, materials.len(), None));
            }
            json.mesh = Some(gltf_meshes.len() as u32);
            gltf_meshes.push(GltfMesh {
                name: (!mesh.name.is_empty()).then(|| mesh.name.clone()),
                primitives,
            });
        }
        mesh_json.push(json);
    }

    if layout == Layout::Flattened {
        return encode_flattened(scene, bin, gltf_meshes, &mesh_json);
    }
    let inst_mesh: Vec<u32> = scene.instances.iter().map(|i| i.mesh).collect();
    let (node_mesh, node_of, contiguous) = group_by_first_use(&inst_mesh);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); node_mesh.len()];
    for (i, &g) in node_of.iter().enumerate() {
        members[g as usize].push(i);
    }
    let mut nodes = Vec::with_capacity(node_mesh.len());
    for (&mi, idx) in node_mesh.iter().zip(&members) {
        let n = idx.len();
        let (mut t, mut r, mut s, mut lin) = (
            Vec::with_capacity(3 * n),
            Vec::with_capacity(4 * n),
            Vec::with_capacity(3 * n),
            Vec::with_capacity(9 * n),
        );
        let mut exact = true;
        for &ii in idx {
            let a = scene.instances[ii].transform;
            let (q, sc) = decompose(&a.matrix3)
                .map_err(|e| Error::Invalid(format!("instance {ii}: transform {a}: {e}")))?;
            let tr = Vec3::from(a.translation);
            exact &= bits(&compose(tr, q, sc)) == bits(&a);
            t.extend_from_slice(&tr.to_array());
            r.extend_from_slice(&q.to_array());
            s.extend_from_slice(&sc.to_array());
            lin.extend_from_slice(&a.matrix3.to_cols_array());
        }
        let mut attributes = BTreeMap::from([
            (
                "TRANSLATION".to_string(),
                bin.f32_accessor(&t, "VEC3", None),
            ),
            ("ROTATION".to_string(), bin.f32_accessor(&r, "VEC4", None)),
            ("SCALE".to_string(), bin.f32_accessor(&s, "VEC3", None)),
        ]);
        if !exact {
            attributes.insert(
                LINEAR_ATTRIBUTE.to_string(),
                bin.f32_accessor(&lin, "MAT3", None),
            );
        }
        let json = &mut mesh_json[mi as usize];
        json.node = Some(nodes.len() as u32);
        let inst = Some(Instancing { attributes });
        let name = scene.meshes[mi as usize].name.clone();
        nodes.push(match json.mesh {
            Some(gm) => Node {
                name: (!name.is_empty()).then_some(name),
                mesh: Some(gm),
                extensions: Some(NodeExtensions { instancing: inst }),
                ..Node::default()
            },
            None => Node {
                name: (!name.is_empty()).then_some(name),
                extras: Some(NodeExtras {
                    sylva_instancing: inst,
                }),
                ..Node::default()
            },
        });
    }
    let instance_order = (!contiguous).then(|| bin.uint_accessor(&node_of, node_mesh.len(), None));

    let extras = SylvaExtras {
        version: FORMAT_VERSION,
        tile: scene.tile,
        origin: scene.origin,
        ground_mesh: scene.ground_mesh,
        materials: scene
            .materials
            .iter()
            .map(|m| MaterialJson {
                name: m.name.clone(),
                optics: m
                    .optics
                    .iter()
                    .map(|(b, o)| {
                        let o = OpticsJson {
                            reflectance: json_f32(o.reflectance),
                            transmittance: json_f32(o.transmittance),
                        };
                        (b.clone(), o)
                    })
                    .collect(),
                temperature: m.temperature,
            })
            .collect(),
        meshes: mesh_json,
        instance_order,
        provenance: provenance.cloned(),
    };
    let extras = serde_json::to_value(&extras)
        .map_err(|e| Error::Invalid(format!("cannot encode the Sylva extras: {e}")))?;
    let any_extension = nodes.iter().any(|n| n.extensions.is_some());
    let root = Root {
        asset: Asset {
            version: "2.0".into(),
            min_version: None,
            generator: Some(format!("Sylva {}", env!("CARGO_PKG_VERSION"))),
            extras: Some(serde_json::json!({ "sylva": extras })),
        },
        extensions_used: if any_extension {
            vec![INSTANCING_EXTENSION.into()]
        } else {
            Vec::new()
        },
        extensions_required: Vec::new(),
        scene: Some(0),
        scenes: vec![GltfScene {
            nodes: (0..nodes.len() as u32).collect(),
        }],
        nodes,
        meshes: gltf_meshes,
        materials: gltf_materials(scene),
        buffers: gltf_buffers(&bin.data),
        accessors: bin.accessors,
        buffer_views: bin.views,
    };
    Ok((root_json(&root)?, bin.data))
}

/// The one buffer of the GLB's BIN chunk, or none when it is empty.
fn gltf_buffers(data: &[u8]) -> Vec<Buffer> {
    if data.is_empty() {
        Vec::new()
    } else {
        vec![Buffer {
            byte_length: data.len() as u64,
            uri: None,
        }]
    }
}

/// The glTF JSON of `root`.
fn root_json(root: &Root) -> Result<Vec<u8>> {
    serde_json::to_vec(root)
        .map_err(|e| Error::Invalid(format!("cannot encode the glTF JSON: {e}")))
}

/// The glTF materials of the scene's materials (see the module documentation).
fn gltf_materials(scene: &Scene) -> Vec<GltfMaterial> {
    scene
        .materials
        .iter()
        .map(|m| GltfMaterial {
            name: m.name.clone(),
            pbr_metallic_roughness: Pbr {
                base_color_factor: base_color(m),
                metallic_factor: 0.0,
                roughness_factor: 1.0,
            },
            double_sided: m.is_thin(),
        })
        .collect()
}

/// The rest of [`encode`] for [`Layout::Flattened`]: one node per instance of a mesh with
/// triangles, in the scene's order, named `MESH/K` (its K-th instance).
fn encode_flattened(
    scene: &Scene,
    bin: BinBuilder,
    meshes: Vec<GltfMesh>,
    mesh_json: &[MeshJson],
) -> Result<(Vec<u8>, Vec<u8>)> {
    let json_vec =
        |v: &[f32]| serde_json::Value::from(v.iter().map(|&x| json_f32(x)).collect::<Vec<_>>());
    let mut nodes = Vec::new();
    let mut count = vec![0usize; scene.meshes.len()];
    for (ii, inst) in scene.instances.iter().enumerate() {
        let Some(gm) = mesh_json[inst.mesh as usize].mesh else {
            continue;
        };
        let a = inst.transform;
        let (q, sc) = decompose(&a.matrix3)
            .map_err(|e| Error::Invalid(format!("instance {ii}: transform {a}: {e}")))?;
        let k = &mut count[inst.mesh as usize];
        nodes.push(Node {
            name: Some(format!("{}/{k}", scene.meshes[inst.mesh as usize].name)),
            mesh: Some(gm),
            translation: Some(json_vec(&Vec3::from(a.translation).to_array())),
            rotation: Some(json_vec(&q.to_array())),
            scale: Some(json_vec(&sc.to_array())),
            ..Node::default()
        });
        *k += 1;
    }
    let root = Root {
        asset: Asset {
            version: "2.0".into(),
            min_version: None,
            generator: Some(format!("Sylva {} (flattened)", env!("CARGO_PKG_VERSION"))),
            extras: Some(serde_json::json!({
                FLATTENED_EXTRAS: {"version": FORMAT_VERSION, "instances": nodes.len()}
            })),
        },
        extensions_used: Vec::new(),
        extensions_required: Vec::new(),
        scene: Some(0),
        scenes: vec![GltfScene {
            nodes: (0..nodes.len() as u32).collect(),
        }],
        nodes,
        meshes,
        materials: gltf_materials(scene),
        buffers: gltf_buffers(&bin.data),
        accessors: bin.accessors,
        buffer_views: bin.views,
    };
    Ok((root_json(&root)?, bin.data))
}

/// The GLB container: header, JSON chunk (padded with spaces), BIN chunk (padded with zeros,
/// omitted when empty).
fn assemble(json: &[u8], bin: &[u8]) -> Result<Vec<u8>> {
    let pad = |n: usize| (4 - n % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.len() + pad(bin.len());
    let total = 12 + 8 + json_len + if bin.is_empty() { 0 } else { 8 + bin_len };
    let total32 = u32::try_from(total).map_err(|_| {
        Error::Invalid(format!(
            "the scene needs {total} bytes, more than a GLB file can hold (4 GiB)"
        ))
    })?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&GLB_MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total32.to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json);
    out.resize(out.len() + pad(json.len()), b' ');
    if !bin.is_empty() {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(bin);
        out.resize(out.len() + pad(bin.len()), 0);
    }
    debug_assert_eq!(out.len(), total);
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Reading.

type Res<T> = std::result::Result<T, String>;

/// Splits a GLB container into its JSON and (optional) BIN chunk.
fn split_glb(bytes: &[u8]) -> Res<(&[u8], Option<&[u8]>)> {
    let u32_at = |o: usize| -> u32 {
        u32::from_le_bytes(
            bytes[o..o + 4]
                .try_into()
                .expect("4 bytes, checked by callers"),
        )
    };
    if bytes.len() < 12 {
        return Err(format!(
            "truncated: {} bytes, shorter than the 12-byte GLB header",
            bytes.len()
        ));
    }
    let magic = u32_at(0);
    if magic != GLB_MAGIC {
        return Err(format!(
            "wrong magic {:?} (expected \"glTF\"): not a binary glTF file",
            String::from_utf8_lossy(&bytes[0..4])
        ));
    }
    let version = u32_at(4);
    if version != 2 {
        return Err(format!("GLB container version {version}, expected 2"));
    }
    let declared = u32_at(8) as usize;
    if declared > bytes.len() {
        return Err(format!(
            "truncated: the header declares {declared} bytes but there are {}",
            bytes.len()
        ));
    }
    if declared < 20 {
        return Err(format!(
            "the header declares {declared} bytes, too few for a JSON chunk"
        ));
    }
    let bytes = &bytes[..declared];
    let mut chunks = Vec::new();
    let mut at = 12usize;
    while at < bytes.len() {
        if bytes.len() - at < 8 {
            return Err(format!("truncated chunk header at byte {at}"));
        }
        let len = u32_at(at) as usize;
        let kind = u32_at(at + 4);
        let start = at + 8;
        if len > bytes.len() - start {
            return Err(format!(
                "truncated: chunk at byte {at} declares {len} bytes but only {} remain",
                bytes.len() - start
            ));
        }
        chunks.push((kind, &bytes[start..start + len]));
        at = start + len;
    }
    let json = match chunks.first() {
        Some(&(CHUNK_JSON, data)) => data,
        Some(&(kind, _)) => return Err(format!("first chunk has type {kind:#010x}, not JSON")),
        None => return Err("no JSON chunk".into()),
    };
    let bin = match chunks.get(1) {
        Some(&(CHUNK_BIN, data)) => Some(data),
        _ => None,
    };
    Ok((json, bin))
}

/// Number of components of an accessor type.
fn components(kind: &str) -> Option<usize> {
    Some(match kind {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

/// Reads accessors out of the BIN chunk with every range checked.
struct Reader<'a> {
    root: &'a Root,
    bin: &'a [u8],
    /// Bytes read so far: Sylva files read every byte at most once, so a file whose accessors
    /// would read more than its BIN chunk holds (overlapping or reused accessors) is refused,
    /// which bounds memory by a small multiple of the file's size.
    read: std::cell::Cell<u64>,
}

impl Reader<'_> {
    /// The raw elements of accessor `index`, which must have `kind` and one of `types`: the
    /// component type, element count and a byte slice per element (each `element_size` long).
    fn elements(
        &self,
        index: u32,
        what: &str,
        kind: &str,
        types: &[u32],
    ) -> Res<(u32, Vec<&[u8]>)> {
        let ctx = || format!("accessor {index} ({what})");
        let acc = self
            .root
            .accessors
            .get(index as usize)
            .ok_or_else(|| format!("{}: no such accessor", ctx()))?;
        if acc.kind != kind {
            return Err(format!("{}: type {}, expected {kind}", ctx(), acc.kind));
        }
        if !types.contains(&acc.component_type) {
            return Err(format!(
                "{}: component type {} not allowed here (expected one of {types:?})",
                ctx(),
                acc.component_type
            ));
        }
        if acc.sparse.is_some() {
            return Err(format!("{}: sparse accessors are not supported", ctx()));
        }
        let comp_size = match acc.component_type {
            UNSIGNED_BYTE => 1,
            UNSIGNED_SHORT => 2,
            _ => 4,
        };
        let elem = components(kind).expect("known kind") * comp_size;
        let count =
            usize::try_from(acc.count).map_err(|_| format!("{}: count too large", ctx()))?;
        if count == 0 {
            return Ok((acc.component_type, Vec::new()));
        }
        let vi = acc
            .buffer_view
            .ok_or_else(|| format!("{}: no buffer view", ctx()))?;
        let view = self
            .root
            .buffer_views
            .get(vi as usize)
            .ok_or_else(|| format!("{}: buffer view {vi} does not exist", ctx()))?;
        if view.buffer != 0 || self.root.buffers.is_empty() {
            return Err(format!(
                "{}: buffer view {vi} refers to buffer {}, but only the GLB's BIN chunk \
                 (buffer 0) is supported",
                ctx(),
                view.buffer
            ));
        }
        let v_off = view.byte_offset.unwrap_or(0);
        let v_end = v_off
            .checked_add(view.byte_length)
            .filter(|&e| e <= self.bin.len() as u64)
            .ok_or_else(|| {
                format!(
                    "{}: buffer view {vi} (bytes {v_off}..+{}) lies outside the {}-byte BIN chunk",
                    ctx(),
                    view.byte_length,
                    self.bin.len()
                )
            })?;
        let data = &self.bin[v_off as usize..v_end as usize];
        let stride = view.byte_stride.unwrap_or(elem as u64);
        if stride < elem as u64 {
            return Err(format!(
                "{}: buffer view {vi} has byteStride {stride}, smaller than an element ({elem})",
                ctx()
            ));
        }
        let a_off = acc.byte_offset.unwrap_or(0);
        let needed = (count as u64 - 1)
            .checked_mul(stride)
            .and_then(|v| v.checked_add(a_off))
            .and_then(|v| v.checked_add(elem as u64));
        match needed {
            Some(n) if n <= data.len() as u64 => {}
            _ => {
                return Err(format!(
                    "{}: {count} elements from byte {a_off} do not fit in buffer view {vi} \
                     ({} bytes): accessor out of range",
                    ctx(),
                    data.len()
                ))
            }
        }
        let total = self.read.get() + (count * elem) as u64;
        if total > self.bin.len() as u64 {
            return Err(format!(
                "{}: accessors would read {total} bytes from a {}-byte BIN chunk (overlapping \
                 or reused accessors)",
                ctx(),
                self.bin.len()
            ));
        }
        self.read.set(total);
        let (a_off, stride) = (a_off as usize, stride as usize);
        Ok((
            acc.component_type,
            (0..count)
                .map(|i| &data[a_off + i * stride..a_off + i * stride + elem])
                .collect(),
        ))
    }

    /// Float accessor of `kind` as a flat list of components.
    fn floats(&self, index: u32, what: &str, kind: &str) -> Res<Vec<f32>> {
        let (_, els) = self.elements(index, what, kind, &[FLOAT])?;
        Ok(els
            .iter()
            .flat_map(|e| {
                e.chunks_exact(4)
                    .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
            })
            .collect())
    }

    /// Unsigned-integer SCALAR accessor.
    fn uints(&self, index: u32, what: &str) -> Res<Vec<u32>> {
        let (ty, els) = self.elements(
            index,
            what,
            "SCALAR",
            &[UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT],
        )?;
        Ok(els
            .iter()
            .map(|e| match ty {
                UNSIGNED_BYTE => e[0] as u32,
                UNSIGNED_SHORT => u16::from_le_bytes([e[0], e[1]]) as u32,
                _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
            })
            .collect())
    }

    fn vec3s(&self, index: u32, what: &str) -> Res<Vec<Vec3>> {
        Ok(self
            .floats(index, what, "VEC3")?
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .collect())
    }
}

/// Interleaves `groups` back into their original order, given the group of each element (or,
/// when `order` is `None`, their concatenation).
fn ungroup<T>(groups: Vec<Vec<T>>, order: Option<Vec<u32>>, what: &str) -> Res<Vec<T>> {
    let Some(order) = order else {
        return Ok(groups.into_iter().flatten().collect());
    };
    let total: usize = groups.iter().map(Vec::len).sum();
    if order.len() != total {
        return Err(format!(
            "{what}: order accessor has {} entries for {total} elements",
            order.len()
        ));
    }
    let mut iters: Vec<_> = groups.into_iter().map(Vec::into_iter).collect();
    order
        .iter()
        .map(|&g| {
            iters
                .get_mut(g as usize)
                .and_then(Iterator::next)
                .ok_or_else(|| {
                    format!("{what}: order entry {g} names a missing or exhausted group")
                })
        })
        .collect()
}

fn decode(bytes: &[u8]) -> Res<(Scene, Option<Provenance>)> {
    let (json, bin) = split_glb(bytes)?;
    let root: Root = serde_json::from_slice(json).map_err(|e| format!("JSON chunk: {e}"))?;
    if !root.asset.version.starts_with("2.") {
        return Err(format!(
            "glTF version {:?}, expected 2.x",
            root.asset.version
        ));
    }
    if let Some(ext) = root
        .extensions_required
        .iter()
        .find(|e| e.as_str() != INSTANCING_EXTENSION)
    {
        return Err(format!("requires the unsupported glTF extension {ext}"));
    }
    let extras = root.asset.extras.as_ref();
    if extras.and_then(|e| e.get(FLATTENED_EXTRAS)).is_some() {
        return Err(
            "a flattened export for viewers (`sylva generate --flatten`), which Sylva \
                    does not read back; render the scene file written without --flatten"
                .into(),
        );
    }
    let sylva = extras
        .and_then(|e| e.get("sylva"))
        .ok_or("missing Sylva extras (asset.extras.sylva): the file was not written by Sylva")?;
    match sylva.get("version").and_then(serde_json::Value::as_u64) {
        Some(v) if v > FORMAT_VERSION as u64 => {
            return Err(format!(
                "Sylva format version {v} is newer than this build reads ({FORMAT_VERSION})"
            ))
        }
        Some(_) => {}
        None => return Err("asset.extras.sylva.version is missing or not an integer".into()),
    }
    let extras = SylvaExtras::deserialize(sylva).map_err(|e| format!("asset.extras.sylva: {e}"))?;
    if !root.buffers.is_empty() {
        let b = &root.buffers[0];
        if root.buffers.len() > 1 || b.uri.is_some() {
            return Err("only one buffer, the GLB's BIN chunk, is supported".into());
        }
        let have = bin.map_or(0, <[u8]>::len) as u64;
        if b.byte_length > have {
            return Err(format!(
                "buffer 0 declares {} bytes but the BIN chunk has {have}",
                b.byte_length
            ));
        }
    }
    let reader = Reader {
        root: &root,
        bin: bin.unwrap_or(&[]),
        read: std::cell::Cell::new(0),
    };
    if root.materials.len() != extras.materials.len() {
        return Err(format!(
            "{} glTF materials but {} Sylva materials",
            root.materials.len(),
            extras.materials.len()
        ));
    }
    let materials = extras
        .materials
        .into_iter()
        .map(|m| Material {
            name: m.name,
            optics: m
                .optics
                .into_iter()
                .map(|(b, o)| {
                    let o = Optics {
                        reflectance: o.reflectance as f32,
                        transmittance: o.transmittance as f32,
                    };
                    (b, o)
                })
                .collect(),
            temperature: m.temperature,
        })
        .collect();

    let mut meshes = Vec::with_capacity(extras.meshes.len());
    // (node index, Sylva mesh) of every Sylva mesh with instances, to be sorted by node.
    let mut node_owner: BTreeMap<u32, u32> = BTreeMap::new();
    for (mi, mj) in extras.meshes.iter().enumerate() {
        let what = format!("mesh {mi} `{}`", mj.name);
        let positions = match mj.positions {
            Some(a) => reader.vec3s(a, &format!("positions of {what}"))?,
            None => Vec::new(),
        };
        let (mut triangles, mut tri_materials) = (Vec::new(), Vec::new());
        if let Some(gm) = mj.mesh {
            let gmesh = root
                .meshes
                .get(gm as usize)
                .ok_or_else(|| format!("{what}: glTF mesh {gm} does not exist"))?;
            let mut groups = Vec::with_capacity(gmesh.primitives.len());
            for (pi, p) in gmesh.primitives.iter().enumerate() {
                let pwhat = format!("{what}, primitive {pi}");
                if p.mode.unwrap_or(TRIANGLES) != TRIANGLES {
                    return Err(format!("{pwhat}: only triangle primitives are supported"));
                }
                if p.attributes.get("POSITION") != mj.positions.as_ref() {
                    return Err(format!(
                        "{pwhat}: POSITION is not the mesh's positions accessor {:?}",
                        mj.positions
                    ));
                }
                let material = p.material.ok_or_else(|| format!("{pwhat}: no material"))?;
                let ia = p.indices.ok_or_else(|| format!("{pwhat}: no indices"))?;
                let idx = reader.uints(ia, &format!("indices of {pwhat}"))?;
                if idx.len() % 3 != 0 {
                    return Err(format!(
                        "{pwhat}: {} indices, not a multiple of 3",
                        idx.len()
                    ));
                }
                groups.push(
                    idx.chunks_exact(3)
                        .map(|t| ([t[0], t[1], t[2]], material))
                        .collect::<Vec<_>>(),
                );
            }
            let order = match mj.triangle_order {
                Some(a) => Some(reader.uints(a, &format!("triangle order of {what}"))?),
                None => None,
            };
            for (t, m) in ungroup(groups, order, &format!("triangles of {what}"))? {
                triangles.push(t);
                tri_materials.push(m);
            }
        }
        if let Some(n) = mj.node {
            if node_owner.insert(n, mi as u32).is_some() {
                return Err(format!("{what}: node {n} is claimed by two meshes"));
            }
        }
        meshes.push(Mesh {
            name: mj.name.clone(),
            positions,
            triangles,
            materials: tri_materials,
        });
    }

    let mut groups: Vec<Vec<Instance>> = Vec::with_capacity(node_owner.len());
    let mut node_group: BTreeMap<u32, u32> = BTreeMap::new();
    for (&ni, &mi) in &node_owner {
        let what = format!("node {ni} (instances of mesh {mi})");
        let node = root
            .nodes
            .get(ni as usize)
            .ok_or_else(|| format!("{what}: no such node"))?;
        if node.matrix.is_some()
            || node.translation.is_some()
            || node.rotation.is_some()
            || node.scale.is_some()
        {
            return Err(format!(
                "{what}: has its own transform; Sylva nodes sit at the origin"
            ));
        }
        if node.mesh != extras.meshes[mi as usize].mesh {
            return Err(format!(
                "{what}: refers to glTF mesh {:?}, expected {:?}",
                node.mesh, extras.meshes[mi as usize].mesh
            ));
        }
        let inst = node
            .extensions
            .as_ref()
            .and_then(|e| e.instancing.as_ref())
            .or_else(|| {
                node.extras
                    .as_ref()
                    .and_then(|e| e.sylva_instancing.as_ref())
            })
            .ok_or_else(|| format!("{what}: no {INSTANCING_EXTENSION} attributes"))?;
        let transforms = read_instances(&reader, &inst.attributes, &what)?;
        node_group.insert(ni, groups.len() as u32);
        groups.push(
            transforms
                .into_iter()
                .map(|transform| Instance {
                    mesh: mi,
                    transform,
                })
                .collect(),
        );
    }
    let order = match extras.instance_order {
        Some(a) => Some(
            reader
                .uints(a, "instance order")?
                .into_iter()
                .map(|n| node_group.get(&n).copied().unwrap_or(u32::MAX))
                .collect(),
        ),
        None => None,
    };
    let instances = ungroup(groups, order, "instances")?;

    let scene = Scene {
        meshes,
        instances,
        materials,
        tile: extras.tile,
        ground_mesh: extras.ground_mesh,
        origin: extras.origin,
    };
    scene.validate().map_err(|e| e.to_string())?;
    Ok((scene, extras.provenance))
}

/// The transforms of one instancing node: the exact linear part where stored, else TRS.
fn read_instances(
    reader: &Reader,
    attrs: &BTreeMap<String, u32>,
    what: &str,
) -> Res<Vec<Affine3A>> {
    let get = |name: &str, kind: &str| -> Res<Option<Vec<f32>>> {
        match attrs.get(name) {
            Some(&a) => Ok(Some(reader.floats(
                a,
                &format!("{name} of {what}"),
                kind,
            )?)),
            None => Ok(None),
        }
    };
    let t = get("TRANSLATION", "VEC3")?;
    let r = get("ROTATION", "VEC4")?;
    let s = get("SCALE", "VEC3")?;
    let lin = get(LINEAR_ATTRIBUTE, "MAT3")?;
    let counts: Vec<usize> = [(&t, 3), (&r, 4), (&s, 3), (&lin, 9)]
        .iter()
        .filter_map(|(v, n)| v.as_ref().map(|v| v.len() / n))
        .collect();
    let n = *counts
        .first()
        .ok_or_else(|| format!("{what}: no instancing attributes"))?;
    if counts.iter().any(|&c| c != n) {
        return Err(format!(
            "{what}: instancing attributes have different counts {counts:?}"
        ));
    }
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let tr = t
            .as_ref()
            .map_or(Vec3::ZERO, |v| Vec3::from_slice(&v[3 * i..]));
        let q = r
            .as_ref()
            .map_or(Quat::IDENTITY, |v| Quat::from_slice(&v[4 * i..]));
        let sc = s
            .as_ref()
            .map_or(Vec3::ONE, |v| Vec3::from_slice(&v[3 * i..]));
        if !q.is_finite() || (q.length() - 1.0).abs() > 1e-3 {
            return Err(format!("{what}: instance {i} has a non-unit rotation {q}"));
        }
        let trs = compose(tr, q, sc);
        let a = match &lin {
            None => trs,
            Some(l) => {
                let m = Mat3A::from_cols_slice(&l[9 * i..9 * i + 9]);
                // The TRS that viewers show must agree with the exact transform Sylva uses.
                let scale = [m.x_axis, m.y_axis, m.z_axis]
                    .iter()
                    .map(|c| c.length())
                    .fold(0.0f32, f32::max);
                let diff = (m - trs.matrix3).to_cols_array();
                if !m.is_finite() || diff.iter().any(|d| d.abs() > 1e-3 * scale) {
                    return Err(format!(
                        "{what}: instance {i}: {LINEAR_ATTRIBUTE} {m} disagrees with its TRS \
                         (edited by another tool?)"
                    ));
                }
                Affine3A {
                    matrix3: m,
                    translation: Vec3A::from(tr),
                }
            }
        };
        out.push(a);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot_z(angle: f32, s: Vec3, t: Vec3) -> Affine3A {
        Affine3A::from_scale_rotation_translation(s, Quat::from_rotation_z(angle), t)
    }

    #[test]
    fn decompose_recovers_rotation_and_scale() {
        for (k, s) in [
            Vec3::ONE,
            Vec3::splat(2.5),
            Vec3::new(0.5, 2.0, 3.0),
            Vec3::new(-1.5, 2.0, 0.7),
        ]
        .into_iter()
        .enumerate()
        {
            let q = Quat::from_euler(glam::EulerRot::ZXY, 0.3 + k as f32, 0.2, -0.4);
            let a = Affine3A::from_scale_rotation_translation(s, q, Vec3::new(1.0, 2.0, 3.0));
            let (q2, s2) = decompose(&a.matrix3).unwrap();
            let b = compose(Vec3::from(a.translation), q2, s2);
            for (x, y) in a.to_cols_array().iter().zip(b.to_cols_array()) {
                assert!((x - y).abs() < 4e-6 * s.abs().max_element(), "{a} vs {b}");
            }
            assert!((q2.length() - 1.0).abs() < 1e-6 && q2.w >= 0.0);
        }
    }

    #[test]
    fn decompose_axis_aligned_is_exact() {
        for a in [
            Affine3A::IDENTITY,
            Affine3A::from_translation(Vec3::new(3.0, -1.0, 0.25)),
            Affine3A::from_scale(Vec3::new(2.0, 3.0, 0.5)),
        ] {
            let (q, s) = decompose(&a.matrix3).unwrap();
            assert_eq!(q, Quat::IDENTITY);
            assert_eq!(bits(&compose(Vec3::from(a.translation), q, s)), bits(&a));
        }
    }

    #[test]
    fn decompose_mirror_and_degenerate() {
        let m = Affine3A::from_scale(Vec3::new(1.0, -1.0, 1.0));
        let (q, s) = decompose(&m.matrix3).unwrap();
        assert!(s.x * s.y * s.z < 0.0);
        let b = compose(Vec3::ZERO, q, s);
        assert!(
            (b.matrix3 - m.matrix3).abs_diff_eq(Mat3A::ZERO, 1e-6),
            "{b}"
        );
        for sc in [
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::ZERO,
        ] {
            let a = rot_z(0.7, sc, Vec3::ZERO);
            let (q, s) = decompose(&a.matrix3).unwrap();
            let b = compose(Vec3::ZERO, q, s);
            assert!(b.matrix3.abs_diff_eq(a.matrix3, 1e-6), "{a} vs {b}");
        }
    }

    #[test]
    fn decompose_refuses_shear() {
        let shear = Affine3A::from_mat3(glam::Mat3::from_cols_array(&[
            1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0,
        ]));
        let e = decompose(&shear.matrix3).unwrap_err();
        assert!(e.contains("sheared"), "{e}");
        // Non-uniform scale applied after a rotation shears.
        let a = Affine3A::from_scale(Vec3::new(1.0, 3.0, 1.0)) * rot_z(0.5, Vec3::ONE, Vec3::ZERO);
        assert!(decompose(&a.matrix3).is_err());
    }

    #[test]
    fn json_f32_round_trips() {
        let mut x = 0x1234_5678u32;
        for _ in 0..200_000 {
            // xorshift32
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let v = f32::from_bits(x);
            if !v.is_finite() {
                continue;
            }
            let text = serde_json::to_string(&json_f32(v)).unwrap();
            let back: f64 = serde_json::from_str(&text).unwrap();
            assert_eq!((back as f32).to_bits(), v.to_bits(), "{v:e} via {text}");
        }
        assert_eq!(serde_json::to_string(&json_f32(0.1)).unwrap(), "0.1");
    }

    #[test]
    fn grouping() {
        let (d, g, c) = group_by_first_use(&[2, 2, 0, 0, 1]);
        assert_eq!((d, g, c), (vec![2, 0, 1], vec![0, 0, 1, 1, 2], true));
        let (d, g, c) = group_by_first_use(&[1, 0, 1]);
        assert_eq!((d, g.clone(), c), (vec![1, 0], vec![0, 1, 0], false));
        let back = ungroup(vec![vec!['a', 'c'], vec!['b']], Some(g), "t").unwrap();
        assert_eq!(back, vec!['a', 'b', 'c']);
        assert!(ungroup(vec![vec!['a']], Some(vec![0, 0]), "t").is_err());
        assert!(ungroup(vec![vec!['a']], Some(vec![1]), "t").is_err());
        assert!(group_by_first_use(&[]).2);
    }

    #[test]
    fn base_colours() {
        let mut m = Material {
            name: "m".into(),
            ..Material::default()
        };
        assert_eq!(base_color(&m), [0.5, 0.5, 0.5, 1.0]);
        let o = |r| Optics {
            reflectance: r,
            transmittance: 0.0,
        };
        m.optics.insert("red".into(), o(0.25));
        m.optics.insert("nir".into(), o(0.75));
        assert_eq!(base_color(&m), [0.5, 0.5, 0.5, 1.0]);
        m.optics.insert("green".into(), o(0.5));
        m.optics.insert("blue".into(), o(0.125));
        assert_eq!(base_color(&m), [0.25, 0.5, 0.125, 1.0]);
    }
}
