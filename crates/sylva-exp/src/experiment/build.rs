//! Building the scene of an experiment, and the report of what each object achieved (leaf
//! counts, leaf area, mean leaf inclination, LAI) for `sylva generate` to print.

use super::objects::region_area;
use super::{
    derive_seed, wrap_xy, Experiment, Geometry, ModelFormat, Object, Placement, TreeList, Variants,
    MAX_SEAM_STEP_M,
};
use crate::error::{Diagnostic, Error, Result};
use crate::schema::{AssignDef, ListFormat};
use crate::suggest;
use glam::{Affine3A, Vec3};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use sylva_gen::corn::{self, leaf_stats};
use sylva_gen::leaf_cloud::{self, DISC_SEGMENTS};
use sylva_gen::model::{self, instance_transform};
use sylva_gen::placement::{self, Placed};
use sylva_gen::seed::derive;
use sylva_gen::{terrain, tree};
use sylva_scene::{Aabb, Boundary, Instance, Mesh, Scene, Tile};

/// What building the scene achieved, object by object (see [`SceneReport::lines`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneReport {
    /// One entry per object, in file order.
    pub objects: Vec<ObjectReport>,
    /// Notes about the scene as a whole (the terrain, for example).
    pub notes: Vec<String>,
}

/// What one object of the scene achieved. Per-plant figures are means over the object's
/// variants, before any per-instance scaling.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjectReport {
    /// The object's name.
    pub name: String,
    /// Its geometry key: `leaf_cloud`, `model`, `tree`, `corn` or `lsystem`.
    pub kind: &'static str,
    /// Number of instances (periodic ghost copies not counted).
    pub instances: usize,
    /// Number of unique meshes (variants).
    pub meshes: usize,
    /// Triangles of all its unique meshes together.
    pub triangles: usize,
    /// Leaves (or leaf blades) per plant; `None` for models.
    pub leaves: Option<f64>,
    /// One-sided leaf area per plant (m²); `None` for models.
    pub leaf_area_m2: Option<f64>,
    /// Area-weighted mean leaf inclination (degrees from horizontal); `None` for models.
    pub mean_inclination_deg: Option<f64>,
    /// The object's own LAI: leaf area over the crown's largest horizontal cross-section for
    /// trees and leaf clouds, over the ground per plant (row width × plant spacing) for corn
    /// with a `target_lai`.
    pub lai: Option<f64>,
    /// What [`ObjectReport::lai`] is relative to: `crown` or `row cell`.
    pub lai_basis: Option<&'static str>,
    /// The LAI asked for, if one was.
    pub target_lai: Option<f64>,
    /// The leaf area of all instances (scaled) over the tile's area.
    pub tile_lai: Option<f64>,
    /// Other facts (rows skipped by species, corn over its rows region, model sizes, ...).
    pub notes: Vec<String>,
}

impl SceneReport {
    /// The report as lines of text for a terminal, one or more per object.
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        for o in &self.objects {
            let mut l = format!(
                "object {} ({}): {} instance{} of {} mesh{} ({} triangles)",
                o.name,
                o.kind,
                o.instances,
                if o.instances == 1 { "" } else { "s" },
                o.meshes,
                if o.meshes == 1 { "" } else { "es" },
                o.triangles
            );
            if let (Some(n), Some(a), Some(t)) = (o.leaves, o.leaf_area_m2, o.mean_inclination_deg)
            {
                l.push_str(&format!(
                    "; per plant {} leaves, leaf area {a:.4} m², mean leaf inclination {t:.2}°",
                    trim_number(n)
                ));
            }
            out.push(l);
            if let (Some(lai), Some(basis)) = (o.lai, o.lai_basis) {
                let mut l = format!("  LAI {lai:.4} per {basis}");
                if let Some(t) = o.target_lai {
                    l.push_str(&format!(" (target {t}, {:+.2} %)", 100.0 * (lai / t - 1.0)));
                }
                out.push(l);
            }
            if let Some(t) = o.tile_lai {
                out.push(format!("  leaf area over the tile: LAI {t:.4}"));
            }
            out.extend(o.notes.iter().map(|n| format!("  {n}")));
        }
        out.extend(self.notes.iter().cloned());
        out
    }
}

fn trim_number(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round())
    } else {
        format!("{v:.1}")
    }
}

/// One row of a tree list: its 1-based line in the file (0 when unknown) and the placement.
type Row = (usize, Placed);

/// The tree lists the objects read, each once: (path, format, corner) → rows.
struct Lists {
    keys: Vec<(PathBuf, ListFormat, [f64; 2])>,
    rows: Vec<Vec<Row>>,
}

impl Lists {
    fn index(&self, l: &TreeList) -> Option<usize> {
        self.keys
            .iter()
            .position(|k| k.0 == l.path && k.1 == l.format && k.2 == l.corner)
    }
}

/// A built unique mesh and its leaf figures.
struct Built {
    mesh: Mesh,
    leaves: Option<f64>,
    /// (one-sided leaf area m², mean inclination °) of the leaf material.
    leaf: Option<(f64, f64)>,
    /// The object's own LAI and its basis.
    lai: Option<(f64, &'static str)>,
}

/// Bounds of `mesh` grown to hold its origin, so that a target height is the top's height
/// above the origin (the object's base), also for a crown that floats above it.
fn bounds_with_origin(mesh: &Mesh) -> Aabb {
    let mut b = mesh.bounds();
    if b.is_empty() {
        return b;
    }
    b.grow(Vec3::new(b.min.x, b.min.y, 0.0));
    b
}

/// A uniform number in [0, 1) from the `i`-th value of stream `seed`.
fn unit(seed: u64, i: u64) -> f64 {
    (derive(seed, i) >> 11) as f64 / (1u64 << 53) as f64
}

/// The 1-based lines of a tree list's data rows, in the order its reader returns them.
fn row_lines(text: &str, format: ListFormat) -> Vec<usize> {
    let content = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    match format {
        ListFormat::Csv => content.skip(1).map(|(n, _)| n).collect(),
        ListFormat::Less => content.map(|(n, _)| n).collect(),
        ListFormat::Dart => content
            .enumerate()
            .filter(|(k, (_, l))| {
                !(*k == 0 && l.split_whitespace().any(|f| f.parse::<f64>().is_err()))
            })
            .map(|(_, (n, _))| n)
            .collect(),
    }
}

impl Experiment {
    /// Builds the scene: the materials, the ground, and for every object its mesh (or its
    /// `variants` meshes) instanced at each placement, scaled by the placement's `scale` and
    /// to its `height` or `crown_diameter` ([`sylva_gen::model::instance_transform`]), turned
    /// about z by its rotation (clockwise from north), at its z or on the ground.
    ///
    /// Each object's leaves, variants and random positions come from streams derived from the
    /// experiment seed and the object's name ([`derive_seed`]), so adding an object does not
    /// change the others.
    ///
    /// # Errors
    /// [`Error::Generate`] when a generator fails (the diagnostic points at the object's key),
    /// [`Error::Scene`] when the result is invalid.
    pub fn build_scene(&self) -> Result<Scene> {
        self.build_scene_with_report().map(|(scene, _)| scene)
    }

    /// [`Experiment::build_scene`], and what each object achieved: leaf counts, leaf area,
    /// mean leaf inclination, its LAI against the target, its share of the tile's LAI
    /// ([`SceneReport::lines`] formats it for `sylva generate`).
    ///
    /// # Errors
    /// As [`Experiment::build_scene`].
    pub fn build_scene_with_report(&self) -> Result<(Scene, SceneReport)> {
        let mut report = SceneReport::default();
        // The DEM is read first: its lowest point sets the origin's height.
        let dem = match (self.ground, &self.dem) {
            (Some(_), Some(path)) => Some(self.read_dem(path, &mut report)?),
            _ => None,
        };
        let origin = local_origin(&self.tile, dem.as_ref().and_then(|d| d.min_height()));
        let mut scene = Scene::new(local_tile(&self.tile));
        scene.origin = origin;
        for m in &self.materials {
            scene.add_material(m.clone());
        }
        let terrain = match (self.ground, dem) {
            (Some(g), Some(dem)) => Some(self.add_terrain(&mut scene, g, dem, &mut report)?),
            (Some(g), None) => {
                // The flat ground is the plane z = 0 of the world.
                scene.add_flat_ground((0.0 - origin[2]) as f32, g);
                None
            }
            _ => None,
        };
        let lists = self.read_tree_lists(origin, &scene.tile)?;
        let claimed = self.check_species(&lists)?;
        let tile_area = self.tile.area();
        let limits = self.limits();
        let (mut instances, mut triangles) = (0u64, scene_triangles(&scene));
        for obj in &self.objects {
            let mut placed = self.placements(obj, &lists, &scene)?;
            instances += placed.len() as u64;
            if let Some(m) = limits.exceeded("max_instances", "instances of the scene", instances) {
                return Err(self.gen_err(obj, "placement", sylva_gen::Error::Invalid(m)));
            }
            let mut notes = Vec::new();
            if let Placement::File(l) = &obj.placement {
                if let Some(names) = &l.species {
                    let n = placed.len();
                    placed.retain(|(_, p)| p.species.as_ref().is_some_and(|s| names.contains(s)));
                    let skipped_here = claimed
                        .get(&lists.index(l).expect("every list was read"))
                        .copied()
                        .unwrap_or(0);
                    notes.push(format!(
                        "{} of {n} rows of {} (species {})",
                        placed.len(),
                        l.path.display(),
                        names.join(", ")
                    ));
                    if skipped_here > 0 && obj_is_first_reader(self, obj, l) {
                        notes.push(format!(
                            "{skipped_here} rows of {} skipped: their species is claimed by \
                             no object (species_required: false)",
                            l.path.display()
                        ));
                    }
                }
            }
            if let Some(t) = &terrain {
                let mut only: Vec<Placed> = placed.iter().map(|(_, p)| p.clone()).collect();
                terrain::snap_to_ground(&mut only, t, 0.0)
                    .map_err(|e| self.gen_err(obj, "placement", e))?;
                for ((_, p), q) in placed.iter_mut().zip(only) {
                    *p = q;
                }
            }
            let left = limits.max_triangles.saturating_sub(triangles);
            let built = self.build_geometry(obj, left)?;
            triangles += built
                .iter()
                .map(|b| b.mesh.triangles.len() as u64)
                .sum::<u64>();
            let what = "triangles of the scene's meshes";
            if let Some(m) = limits.exceeded("max_triangles", what, triangles) {
                let kind = kind_and_variants(&obj.geometry).0;
                return Err(self.gen_err(obj, kind, sylva_gen::Error::Invalid(m)));
            }
            let (kind, variants) = kind_and_variants(&obj.geometry);
            let bounds: Vec<Aabb> = built.iter().map(|b| bounds_with_origin(&b.mesh)).collect();
            let mut o = ObjectReport {
                name: obj.name.clone(),
                kind,
                instances: placed.len(),
                meshes: built.len(),
                triangles: built.iter().map(|b| b.mesh.triangles.len()).sum(),
                notes,
                ..ObjectReport::default()
            };
            let k = built.len() as f64;
            if built.iter().all(|b| b.leaf.is_some()) {
                o.leaf_area_m2 =
                    Some(built.iter().map(|b| b.leaf.expect("all").0).sum::<f64>() / k);
                o.mean_inclination_deg =
                    Some(built.iter().map(|b| b.leaf.expect("all").1).sum::<f64>() / k);
            }
            if built.iter().all(|b| b.leaves.is_some()) {
                o.leaves = Some(built.iter().map(|b| b.leaves.expect("all")).sum::<f64>() / k);
            }
            if let Some((_, basis)) = built[0].lai {
                o.lai = Some(built.iter().filter_map(|b| b.lai).map(|l| l.0).sum::<f64>() / k);
                o.lai_basis = Some(basis);
            }
            o.target_lai = match &obj.geometry {
                Geometry::Tree { params, .. } => Some(params.crown_lai),
                Geometry::LeafCloud(c) => match c.amount {
                    leaf_cloud::Amount::Lai(l) => Some(l),
                    leaf_cloud::Amount::Count(_) => None,
                },
                Geometry::Corn { target_lai, .. } => target_lai.map(|t| t.0),
                _ => None,
            };
            if let Geometry::Model(_) = &obj.geometry {
                let b = built[0].mesh.bounds();
                let size = b.max - b.min;
                o.notes.push(format!(
                    "model size {:.3} × {:.3} × {:.3} m (x × y × z) before scaling",
                    size.x, size.y, size.z
                ));
            }
            let mut mesh_ids = Vec::with_capacity(built.len());
            let single = built.len() == 1;
            let leaf_areas: Vec<Option<f64>> = built.iter().map(|b| b.leaf.map(|l| l.0)).collect();
            for (v, b) in built.into_iter().enumerate() {
                let mut mesh = b.mesh;
                mesh.name = if single {
                    obj.name.clone()
                } else {
                    format!("{}.v{v}", obj.name)
                };
                mesh_ids.push(scene.add_mesh(mesh));
            }
            let assign_seed = derive_seed(self.seed, "variant", &obj.name);
            let mut total_leaf_area = 0.0;
            scene.instances.reserve(placed.len());
            for (i, (line, p)) in placed.iter().enumerate() {
                let v = match variants.assign {
                    _ if variants.count == 1 => 0,
                    AssignDef::RoundRobin => i % variants.count,
                    AssignDef::Random => {
                        (derive(assign_seed, i as u64) % variants.count as u64) as usize
                    }
                };
                let bad = |what: String| {
                    let at = if *line > 0 {
                        format!("row at line {line}")
                    } else {
                        format!("placement {}", i + 1)
                    };
                    self.gen_err(
                        obj,
                        "placement",
                        sylva_gen::Error::Invalid(format!("{at} of `{}`: {what}", obj.name)),
                    )
                };
                let good = p.scale.is_finite()
                    && p.scale > 0.0
                    && p.rotation_deg.is_finite()
                    && p.xy.iter().all(|v| v.is_finite())
                    && p.z.is_none_or(|z| z.is_finite());
                if !good {
                    return Err(bad(format!(
                        "position, rotation and scale must be finite and the scale positive \
                         (got {p:?})"
                    )));
                }
                let at = [p.xy[0], p.xy[1], p.z.unwrap_or(0.0)];
                sylva_scene::local::check_local("the object", at)
                    .map_err(|m| bad(format!("{m} (world = local + origin {:?})", scene.origin)))?;
                let transform =
                    instance_transform(&bounds[v], p, 0.0).map_err(|e| bad(e.to_string()))?;
                if let Some(a) = leaf_areas[v] {
                    total_leaf_area += a * transform.matrix3.x_axis.length_squared() as f64;
                }
                scene.instances.push(Instance {
                    mesh: mesh_ids[v],
                    transform,
                });
            }
            if leaf_areas.iter().all(Option::is_some) {
                o.tile_lai = Some(total_leaf_area / tile_area);
            }
            if let (Placement::Rows(r), Some(_)) = (&obj.placement, o.leaf_area_m2) {
                let area = region_area(&r.region);
                o.notes.push(format!(
                    "{} plants in the rows region of {area:.2} m²: {:.4} plants/m², leaf area \
                     over the region LAI {:.4}",
                    placed.len(),
                    placed.len() as f64 / area,
                    total_leaf_area / area
                ));
            }
            report.objects.push(o);
        }
        scene.validate()?;
        if origin != [0.0; 3] {
            report.notes.push(format!(
                "local origin ({}, {}, {}): the scene's geometry is relative to it (world = \
                 local + origin)",
                origin[0], origin[1], origin[2]
            ));
        }
        Ok((scene, report))
    }

    /// An [`Error::Generate`] for object `obj`, pointing at its key `obj.key.what`.
    fn gen_err(&self, obj: &Object, what: &str, e: sylva_gen::Error) -> Error {
        let path = format!("{}.{what}", obj.key);
        Error::Generate {
            object: obj.name.clone(),
            diagnostic: Diagnostic::at_key(&self.file, &self.spans, &path, e.to_string()),
        }
    }

    /// Reads every tree list the objects use, once each, with the line of each row; checks
    /// that each overlaps the extent and makes its positions local (relative to `origin`,
    /// wrapped into the local tile `tile` under a periodic boundary).
    fn read_tree_lists(&self, origin: [f64; 3], tile: &Tile) -> Result<Lists> {
        let mut lists = Lists {
            keys: Vec::new(),
            rows: Vec::new(),
        };
        for obj in &self.objects {
            let Placement::File(l) = &obj.placement else {
                continue;
            };
            if lists.index(l).is_some() {
                continue;
            }
            let e = |e| self.gen_err(obj, "placement.file", e);
            // Rows count against the instance budget as they are read.
            let max = self.limits().max_instances;
            let mut placed = match l.format {
                ListFormat::Csv => placement::from_csv_limited(&l.path, max),
                ListFormat::Less => placement::from_less_instances_limited(&l.path, l.corner, max),
                ListFormat::Dart => placement::from_dart_objects_limited(&l.path, l.corner, max),
            }
            .map_err(e)?;
            if let Some(b) = xy_bounds(placed.iter().map(|p| p.xy)) {
                let [x, y] = [self.tile.x, self.tile.y];
                if b[0][0] > x[1] || b[0][1] < x[0] || b[1][0] > y[1] || b[1][1] < y[0] {
                    return Err(e(sylva_gen::Error::Invalid(format!(
                        "{}: the tree list's positions span {} × {}, which does not overlap \
                         the extent {} × {}: are the list and `scene.extent` in the same \
                         coordinates?",
                        l.path.display(),
                        span(b[0]),
                        span(b[1]),
                        span(x),
                        span(y)
                    ))));
                }
            }
            for p in &mut placed {
                localize(p, origin, tile);
            }
            let cap = sylva_scene::input::MAX_TREE_LIST_BYTES;
            let lines = sylva_scene::input::read_text_capped(&l.path, cap)
                .map(|t| row_lines(&t, l.format))
                .unwrap_or_default();
            let lines = if lines.len() == placed.len() {
                lines
            } else {
                vec![0; placed.len()]
            };
            lists.keys.push((l.path.clone(), l.format, l.corner));
            lists.rows.push(lines.into_iter().zip(placed).collect());
        }
        Ok(lists)
    }

    /// Checks the species filters: every filter names a species of its file, and (with
    /// `species_required`) every row of a list that is only read through filters is claimed.
    /// Returns, per list index, the number of unclaimed rows skipped.
    fn check_species(&self, lists: &Lists) -> Result<std::collections::BTreeMap<usize, usize>> {
        let mut skipped = std::collections::BTreeMap::new();
        for (li, rows) in lists.rows.iter().enumerate() {
            let readers: Vec<(&Object, &TreeList)> = self
                .objects
                .iter()
                .filter_map(|o| match &o.placement {
                    Placement::File(l) if lists.index(l) == Some(li) => Some((o, l)),
                    _ => None,
                })
                .collect();
            let in_file: BTreeSet<&str> = rows
                .iter()
                .filter_map(|(_, p)| p.species.as_deref())
                .collect();
            let in_file_list: Vec<&str> = in_file.iter().copied().collect();
            let mut claims: BTreeSet<&str> = BTreeSet::new();
            for (o, l) in &readers {
                for s in l.species.iter().flatten() {
                    if !in_file.contains(s.as_str()) {
                        let mut msg = format!("no row of {} has species `{s}`", l.path.display());
                        match suggest::closest(s, in_file_list.iter().copied()) {
                            Some(c) => msg.push_str(&format!("; did you mean `{c}`?")),
                            None => msg.push_str(&format!(
                                " (its species: {})",
                                if in_file_list.is_empty() {
                                    "none".to_string()
                                } else {
                                    in_file_list.join(", ")
                                }
                            )),
                        }
                        return Err(self.gen_err(
                            o,
                            "placement.species",
                            sylva_gen::Error::Invalid(msg),
                        ));
                    }
                    claims.insert(s);
                }
            }
            if readers.iter().any(|(_, l)| l.species.is_none()) {
                continue;
            }
            let unclaimed: Vec<&Row> = rows
                .iter()
                .filter(|(_, p)| !p.species.as_deref().is_some_and(|s| claims.contains(s)))
                .collect();
            if unclaimed.is_empty() {
                continue;
            }
            if !self.species_required {
                skipped.insert(li, unclaimed.len());
                continue;
            }
            let (line, p) = unclaimed[0];
            let (o, l) = readers[0];
            let claimed: Vec<&str> = claims.iter().copied().collect();
            let what = match &p.species {
                Some(s) => format!("species `{s}` is claimed by no object"),
                None => "the row has no species".to_string(),
            };
            return Err(self.gen_err(
                o,
                "placement.file",
                sylva_gen::Error::Parse {
                    path: l.path.clone(),
                    line: *line,
                    message: format!(
                        "{what} ({} such rows; the objects reading this list take species \
                         {}): add an object for it, or set `scene.species_required: false` \
                         to skip such rows",
                        unclaimed.len(),
                        claimed.join(", ")
                    ),
                },
            ));
        }
        Ok(skipped)
    }

    /// The placements of `obj` in the local coordinates of `scene`, with their tree-list lines
    /// (0 where there is none).
    fn placements(&self, obj: &Object, lists: &Lists, scene: &Scene) -> Result<Vec<Row>> {
        let tile = &scene.tile;
        let periodic = tile.boundary == Boundary::Periodic;
        let placed: Vec<Placed> = match &obj.placement {
            Placement::At(v) => {
                let mut v = v.clone();
                for p in &mut v {
                    localize(p, scene.origin, tile);
                }
                v
            }
            Placement::Random {
                count,
                min_distance,
                random_rotation,
            } => {
                // Drawn in the local tile, so that a translated extent gives the same scene.
                let mut v = placement::random(
                    [tile.x, tile.y],
                    *count,
                    *min_distance,
                    periodic,
                    derive_seed(self.seed, "placement", &obj.name),
                )
                .map_err(|e| self.gen_err(obj, "placement.random", e))?;
                if *random_rotation {
                    let s = derive_seed(self.seed, "rotation", &obj.name);
                    for (i, p) in v.iter_mut().enumerate() {
                        p.rotation_deg = 360.0 * unit(s, i as u64);
                    }
                }
                v
            }
            Placement::Rows(r) => {
                let mut v = placement::rows(r, derive_seed(self.seed, "placement", &obj.name))
                    .map_err(|e| self.gen_err(obj, "placement.rows", e))?;
                for p in &mut v {
                    localize(p, scene.origin, tile);
                }
                v
            }
            Placement::File(l) => {
                let i = lists.index(l).expect("every list was read");
                return Ok(lists.rows[i].clone());
            }
        };
        Ok(placed.into_iter().map(|p| (0, p)).collect())
    }

    /// The unique meshes of `obj`'s geometry with their leaf figures.
    /// Builds the meshes (one per variant) of `obj`; `budget` is what is left of the
    /// triangle budget, which the variants of trees and L-systems are held to as they are
    /// built: the first variant's triangles × the variant count are checked before the others
    /// are built, then the running total ([`variant_budget`]).
    fn build_geometry(&self, obj: &Object, budget: u64) -> Result<Vec<Built>> {
        let seed_of = |what: &str| derive_seed(self.seed, what, &obj.name);
        Ok(match &obj.geometry {
            Geometry::LeafCloud(c) => {
                let e = |e| self.gen_err(obj, "leaf_cloud", e);
                let mesh = leaf_cloud::build(c, seed_of("leaf_cloud")).map_err(e)?;
                let leaves = c.leaf_count().map_err(e)? as f64;
                let (area, incl) = leaf_stats(&mesh, c.material);
                vec![Built {
                    lai: Some((area / c.shape.max_cross_section(), "crown")),
                    mesh,
                    leaves: Some(leaves),
                    leaf: Some((area, incl)),
                }]
            }
            Geometry::LeafFile {
                path,
                offset,
                material,
            } => {
                let mesh = leaf_cloud::from_leaf_file(path, *offset, *material)
                    .map_err(|e| self.gen_err(obj, "leaf_cloud.file", e))?;
                let leaf = leaf_stats(&mesh, *material);
                vec![Built {
                    leaves: Some((mesh.triangles.len() / (DISC_SEGMENTS - 2)) as f64),
                    mesh,
                    leaf: Some(leaf),
                    lai: None,
                }]
            }
            Geometry::Model(m) => {
                let e = |e| self.gen_err(obj, "model", e);
                let mut mesh = match m.format {
                    ModelFormat::Obj => {
                        let mut mesh = model::load_obj(&m.path, &m.materials, m.by).map_err(e)?;
                        if m.y_up {
                            for p in &mut mesh.positions {
                                *p = Vec3::new(p.x, -p.z, p.y);
                            }
                        }
                        mesh
                    }
                    ModelFormat::Gltf => {
                        model::load_gltf(&m.path, &m.materials, m.by, m.y_up).map_err(e)?
                    }
                };
                if mesh.triangles.is_empty() {
                    return Err(e(sylva_gen::Error::Invalid(format!(
                        "{}: the model has no triangles",
                        m.path.display()
                    ))));
                }
                mesh.name = obj.name.clone();
                vec![Built {
                    mesh,
                    leaves: None,
                    leaf: None,
                    lai: None,
                }]
            }
            Geometry::Tree { params, variants } => {
                let e = |e| self.gen_err(obj, "tree", e);
                let cloud = params.leaf_cloud().map_err(e)?;
                let leaves = cloud.leaf_count().map_err(e)? as f64;
                let cross = cloud.shape.max_cross_section();
                let seed = seed_of("tree");
                let mut sum = 0u64;
                (0..variants.count as u64)
                    .map(|k| {
                        let mesh = tree::build(params, derive(seed, k)).map_err(e)?;
                        variant_budget(&mut sum, &mesh, k, variants.count, budget)
                            .map_err(|m| e(sylva_gen::Error::Invalid(m)))?;
                        let (area, incl) = leaf_stats(&mesh, params.leaf_material);
                        Ok(Built {
                            mesh,
                            leaves: Some(leaves),
                            leaf: Some((area, incl)),
                            lai: Some((area / cross, "crown")),
                        })
                    })
                    .collect::<Result<Vec<_>>>()?
            }
            Geometry::Corn {
                params,
                target_lai,
                variants,
            } => {
                let plants = corn::variants(params, variants.count, seed_of("corn"))
                    .map_err(|e| self.gen_err(obj, "corn", e))?;
                plants
                    .into_iter()
                    .map(|p| Built {
                        lai: target_lai.map(|(_, [rw, ps])| (p.lai(rw, ps), "row cell")),
                        leaves: Some(params.leaves as f64),
                        leaf: Some((p.leaf_area_m2, p.mean_inclination_deg)),
                        mesh: p.mesh,
                    })
                    .collect()
            }
            Geometry::Lsystem {
                grammar,
                params,
                turtle,
                variants,
                ..
            } => {
                let e = |e| self.gen_err(obj, "lsystem", e);
                let overrides: Vec<(&str, f64)> =
                    params.iter().map(|(n, v)| (n.as_str(), *v)).collect();
                let seed = seed_of("lsystem");
                let limits = self.limits();
                let mut sum = 0u64;
                (0..variants.count as u64)
                    .map(|k| {
                        let out = grammar
                            .build(&overrides, derive(seed, k), &limits.lsystem(), turtle)
                            .map_err(e)?;
                        variant_budget(&mut sum, &out.mesh, k, variants.count, budget)
                            .map_err(|m| e(sylva_gen::Error::Invalid(m)))?;
                        if out.mesh.triangles.is_empty() {
                            return Err(e(sylva_gen::Error::Invalid(
                                "the L-system draws nothing (no stem width and no leaves)".into(),
                            )));
                        }
                        let leaf = leaf_stats(&out.mesh, turtle.leaf_material);
                        Ok(Built {
                            leaves: Some(out.blades as f64),
                            leaf: Some(leaf),
                            lai: None,
                            mesh: out.mesh,
                        })
                    })
                    .collect::<Result<Vec<_>>>()?
            }
        })
    }

    /// A diagnostic at `scene.ground.dem` for the ground object.
    fn dem_err(&self, message: String) -> Error {
        Error::Generate {
            object: "ground".into(),
            diagnostic: Diagnostic::at_key(&self.file, &self.spans, "scene.ground.dem", message),
        }
    }

    /// Reads the DEM, checks its CRS against `crs:` and its extent against the tile.
    fn read_dem(&self, path: &Path, report: &mut SceneReport) -> Result<terrain::Dem> {
        let dem = terrain::Dem::read(path, self.limits().max_dem_cells)
            .map_err(|e| self.dem_err(e.to_string()))?;
        match (dem.epsg, &self.crs) {
            (Some(d), Some(crs)) => match crs.authority_epsg() {
                Some(c) if c != d => {
                    let (line, _) = self.spans.locate("crs");
                    return Err(self.dem_err(format!(
                        "{}: the DEM's CRS is EPSG:{d} (its GeoKeys), the experiment's `crs:` \
                         (line {line}) is EPSG:{c}: reproject the DEM (gdalwarp -t_srs EPSG:{c}) \
                         or correct `crs:`",
                        path.display()
                    )));
                }
                Some(_) => {}
                None => report.notes.push(format!(
                    "note: the DEM {} is in EPSG:{d}; the experiment's WKT `crs:` names no EPSG \
                     code to compare it with",
                    path.display()
                )),
            },
            (Some(d), None) => report.notes.push(format!(
                "note: the DEM {} is in EPSG:{d}; add `crs: EPSG:{d}` to the experiment so that \
                 its outputs record it",
                path.display()
            )),
            (None, _) => {}
        }
        if let Some(e) = dem.extent() {
            let [x, y] = [self.tile.x, self.tile.y];
            if e[0][0] > x[1] || e[0][1] < x[0] || e[1][0] > y[1] || e[1][1] < y[0] {
                return Err(self.dem_err(format!(
                    "{}: the DEM's cell centres span {} × {}, which does not overlap the \
                     extent {} × {}: are the DEM and `scene.extent` in the same coordinates?",
                    path.display(),
                    span(e[0]),
                    span(e[1]),
                    span(x),
                    span(y)
                )));
            }
        }
        Ok(dem)
    }

    /// Triangulates the DEM, in the scene's local coordinates, into the ground mesh and checks
    /// it against the tile.
    fn add_terrain(
        &self,
        scene: &mut Scene,
        material: u32,
        mut dem: terrain::Dem,
        report: &mut SceneReport,
    ) -> Result<terrain::Terrain> {
        let path = self.dem.as_deref().expect("a DEM was read");
        let err = |message: String| self.dem_err(message);
        let extent = dem.extent();
        let o = scene.origin;
        for p in &mut dem.points {
            *p = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        }
        let t = terrain::Terrain::from_points(&dem.points, &path.display().to_string())
            .map_err(|e| err(e.to_string()))?
            .with_origin(o);
        let [x0, x1] = self.tile.x;
        let [y0, y1] = self.tile.y;
        let [lx, ly] = [scene.tile.x, scene.tile.y];
        for ((x, y), (u, v)) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)].into_iter().zip([
            (lx[0], ly[0]),
            (lx[1], ly[0]),
            (lx[1], ly[1]),
            (lx[0], ly[1]),
        ]) {
            t.height_at(u, v).map_err(|_| {
                let mut m = format!(
                    "the terrain does not cover the tile: its corner ({x}, {y}) is outside the \
                     DEM's data"
                );
                if let Some(e) = extent {
                    m.push_str(&format!(
                        ", whose cell centres span {} × {}",
                        span(e[0]),
                        span(e[1])
                    ));
                }
                if dem.asc {
                    m.push_str(
                        " (an ESRI grid's `xllcorner` is the outer corner of its lower-left cell, \
                         `xllcenter` that cell's centre: a header that says one and means the \
                         other shifts the DEM by half a cell)",
                    );
                }
                err(m)
            })?;
        }
        let mesh = t.mesh(material);
        let mut note = format!(
            "terrain: {} points, {} triangles from {}",
            t.num_points(),
            mesh.triangles.len(),
            path.display()
        );
        if self.tile.boundary == Boundary::Periodic {
            let b = mesh.bounds();
            let tol = 1e-6 * (1.0 + lx[1].abs().max(ly[1].abs()));
            if (b.min.x as f64) < lx[0] - tol
                || (b.max.x as f64) > lx[1] + tol
                || (b.min.y as f64) < ly[0] - tol
                || (b.max.y as f64) > ly[1] + tol
            {
                return Err(err(format!(
                    "the terrain reaches beyond the periodic tile ({}..{} × {}..{} against \
                     {x0}..{x1} × {y0}..{y1}): crop the DEM to the tile, or use `boundary: open`",
                    b.min.x as f64 + o[0],
                    b.max.x as f64 + o[0],
                    b.min.y as f64 + o[1],
                    b.max.y as f64 + o[1]
                )));
            }
            let step = t
                .edge_mismatch([lx, ly], 64)
                .map_err(|e| err(e.to_string()))?;
            if step > MAX_SEAM_STEP_M {
                return Err(err(format!(
                    "opposite edges of the terrain differ in height by up to {step:.3} m, which a \
                     periodic tile shows as a step at its seams (limit {MAX_SEAM_STEP_M} m): use \
                     `boundary: open`, or a DEM whose opposite edges match"
                )));
            }
            note.push_str(&format!("; opposite edges differ by up to {step:.3} m"));
        }
        report.notes.push(note);
        let id = scene.add_mesh(mesh);
        scene.instances.push(Instance {
            mesh: id,
            transform: Affine3A::IDENTITY,
        });
        scene.ground_mesh = Some(id);
        Ok(t)
    }
}

/// The triangle budget of an object's variants: adds variant `k`'s triangles to `sum` and
/// refuses, before the next variant is built, a first variant whose triangles × `count`
/// exceed `budget` (what is left of `max_triangles`), or a running total over it.
fn variant_budget(
    sum: &mut u64,
    mesh: &Mesh,
    k: u64,
    count: usize,
    budget: u64,
) -> std::result::Result<(), String> {
    let t = mesh.triangles.len() as u64;
    *sum = sum.saturating_add(t);
    let estimate = if k == 0 {
        t.saturating_mul(count as u64)
    } else {
        *sum
    };
    if estimate > budget {
        let what = if k == 0 {
            format!("{count} variants × {t} triangles of the first one")
        } else {
            format!("triangles of the first {} variants", k + 1)
        };
        return Err(format!(
            "{what} = {estimate} exceed the {budget} triangles left of the limit max_triangles \
             ({})",
            crate::limits::raise("max_triangles")
        ));
    }
    Ok(())
}

/// The world coordinates of the scene's local origin: the extent's south-west corner exactly as
/// written, at the floor of the DEM's lowest height (0 without a DEM). Translating the inputs
/// by a vector of whole metres translates the origin by exactly that vector, so the local
/// coordinates, and the images, do not change.
fn local_origin(tile: &Tile, ground_min: Option<f64>) -> [f64; 3] {
    [tile.x[0], tile.y[0], ground_min.map_or(0.0, f64::floor)]
}

/// The tile in local coordinates: [0, width] × [0, depth].
fn local_tile(tile: &Tile) -> Tile {
    Tile {
        x: [0.0, tile.width()],
        y: [0.0, tile.depth()],
        boundary: tile.boundary,
    }
}

/// Makes a world placement local (relative to `origin`), wrapped into the local `tile` under a
/// periodic boundary.
fn localize(p: &mut Placed, origin: [f64; 3], tile: &Tile) {
    p.xy = [p.xy[0] - origin[0], p.xy[1] - origin[1]];
    if tile.boundary == Boundary::Periodic {
        p.xy = wrap_xy(p.xy, tile);
    }
    p.z = p.z.map(|z| z - origin[2]);
}

/// The bounding box [[x_min, x_max], [y_min, y_max]] of `points`; `None` for none.
fn xy_bounds(points: impl Iterator<Item = [f64; 2]>) -> Option<[[f64; 2]; 2]> {
    points.fold(None, |b, [x, y]| {
        Some(match b {
            None => [[x, x], [y, y]],
            Some([[x0, x1], [y0, y1]]) => [[x0.min(x), x1.max(x)], [y0.min(y), y1.max(y)]],
        })
    })
}

/// `lo..hi` for messages.
fn span(r: [f64; 2]) -> String {
    format!("{}..{}", r[0], r[1])
}

/// Triangles of the meshes already in `scene` (the ground).
fn scene_triangles(scene: &Scene) -> u64 {
    scene.meshes.iter().map(|m| m.triangles.len() as u64).sum()
}

/// Whether `obj` is the first object that reads list `l` (so a note about the list is given
/// once).
fn obj_is_first_reader(exp: &Experiment, obj: &Object, l: &TreeList) -> bool {
    exp.objects
        .iter()
        .find(|o| matches!(&o.placement, Placement::File(m) if m.path == l.path && m.format == l.format && m.corner == l.corner))
        .is_some_and(|o| o.name == obj.name)
}

fn kind_and_variants(g: &Geometry) -> (&'static str, Variants) {
    let one = Variants {
        count: 1,
        assign: AssignDef::RoundRobin,
    };
    match g {
        Geometry::LeafCloud(_) | Geometry::LeafFile { .. } => ("leaf_cloud", one),
        Geometry::Model(_) => ("model", one),
        Geometry::Tree { variants, .. } => ("tree", *variants),
        Geometry::Corn { variants, .. } => ("corn", *variants),
        Geometry::Lsystem { variants, .. } => ("lsystem", *variants),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_lines_follow_each_reader() {
        let csv = "# comment\nx,y\n\n1,2\n# skipped\n3,4\n";
        assert_eq!(row_lines(csv, ListFormat::Csv), [4, 6]);
        let less = "a 1 2 0\n\nb 3 4 0 90\n";
        assert_eq!(row_lines(less, ListFormat::Less), [1, 3]);
        let dart = "index x y\n0 1 2\n1 3 4\n";
        assert_eq!(row_lines(dart, ListFormat::Dart), [2, 3]);
        assert_eq!(row_lines("0 1 2\n", ListFormat::Dart), [1]);
    }

    #[test]
    fn unit_values_are_uniform_and_reproducible() {
        let n = 100_000;
        let mean = (0..n).map(|i| unit(7, i)).sum::<f64>() / n as f64;
        // Standard error of the mean of U(0, 1): 1 / sqrt(12 n) ≈ 0.0009.
        assert!((mean - 0.5).abs() < 0.004, "{mean}");
        assert!((0..n).all(|i| (0.0..1.0).contains(&unit(7, i))));
        assert_eq!(unit(7, 3), unit(7, 3));
    }

    #[test]
    fn bounds_include_the_origin_in_z() {
        let mesh = Mesh {
            name: String::new(),
            positions: vec![Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, 1.0, 5.0)],
            triangles: vec![[0, 1, 0]],
            materials: vec![0],
        };
        let b = bounds_with_origin(&mesh);
        assert_eq!((b.min.z, b.max.z), (0.0, 5.0));
        assert_eq!((b.min.x, b.max.x), (-1.0, 1.0));
    }
}
