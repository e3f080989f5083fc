//! Validation of the generated geometries (`model`, `tree`, `corn`, `lsystem`), the `rows` and
//! tree-list placements, and `zenith_sweep` sensors.

use super::{
    sweep_labels, Geometry, ModelFormat, ModelGeometry, Placement, TreeList, Validator, Variants,
    MAX_VARIANTS,
};
use crate::schema::{
    AssignDef, CornDef, CrownFormDef, ListFormat, LsystemDef, ModelDef, ModelNames, ObjectDef,
    RegionDef, RowsDef, TreeDef, ZenithSweepDef,
};
use crate::suggest;
use std::path::Path;
use sylva_gen::corn::CornParams;
use sylva_gen::lsystem::{Grammar, TurtleOptions};
use sylva_gen::model::{MaterialMap, NameSource};
use sylva_gen::placement::{Region, Rows};
use sylva_gen::tree::{CrownForm, TreeParams};
use sylva_render::View;
use sylva_scene::Tile;

/// The most plants one `rows` placement may give.
pub const MAX_ROW_PLANTS: f64 = 1e8;

impl Validator<'_> {
    /// The geometry of object `o` at `key`: exactly one of the geometry keys, checked.
    /// `index_of` maps a (checked) material name to its scene index; `rows_cell` is
    /// `[row_width, plant_spacing]` when the object is placed in rows.
    pub(super) fn geometry(
        &mut self,
        key: &str,
        o: &ObjectDef,
        index_of: &dyn Fn(&str) -> u32,
        rows_cell: Option<[f64; 2]>,
    ) -> Option<Geometry> {
        let given = [
            o.leaf_cloud.is_some(),
            o.model.is_some(),
            o.tree.is_some(),
            o.corn.is_some(),
            o.lsystem.is_some(),
        ]
        .iter()
        .filter(|&&b| b)
        .count();
        if given != 1 {
            self.err(
                key,
                format!(
                    "an object needs exactly one geometry: `leaf_cloud`, `model`, `tree`, \
                     `corn` or `lsystem` ({given} given)"
                ),
            );
            return None;
        }
        if let Some(lc) = &o.leaf_cloud {
            let mat = index_of(&lc.material);
            self.leaf_cloud(&format!("{key}.leaf_cloud"), lc, mat)
        } else if let Some(m) = &o.model {
            self.model(&format!("{key}.model"), m, index_of)
        } else if let Some(t) = &o.tree {
            self.tree(&format!("{key}.tree"), t, index_of)
        } else if let Some(c) = &o.corn {
            self.corn(&format!("{key}.corn"), c, index_of, rows_cell)
        } else {
            let l = o.lsystem.as_ref().expect("one geometry is given");
            self.lsystem(&format!("{key}.lsystem"), l, index_of)
        }
    }

    fn variants(&mut self, key: &str, count: Option<u64>, assign: AssignDef) -> Option<Variants> {
        let n = count.unwrap_or(1);
        if n == 0 || n > MAX_VARIANTS {
            self.err(
                &format!("{key}.variants"),
                format!("must be 1 to {MAX_VARIANTS}, not {n}"),
            );
            return None;
        }
        Some(Variants {
            count: n as usize,
            assign,
        })
    }

    fn model(
        &mut self,
        key: &str,
        m: &ModelDef,
        index_of: &dyn Fn(&str) -> u32,
    ) -> Option<Geometry> {
        let (file, format) = match (&m.obj, &m.gltf) {
            (Some(f), None) => ((f, "obj"), ModelFormat::Obj),
            (None, Some(f)) => ((f, "gltf"), ModelFormat::Gltf),
            (a, b) => {
                self.err(
                    key,
                    format!(
                        "give exactly one of `obj` or `gltf` ({} given)",
                        a.is_some() as usize + b.is_some() as usize
                    ),
                );
                return None;
            }
        };
        let path = self.existing_file(&format!("{key}.{}", file.1), file.0);
        if m.materials.is_empty() {
            self.err(
                &format!("{key}.materials"),
                "map at least one name of the file to a material",
            );
            return None;
        }
        let materials: MaterialMap = m
            .materials
            .iter()
            .map(|(name, mat)| (name.clone(), index_of(mat)))
            .collect();
        Some(Geometry::Model(ModelGeometry {
            path: path?,
            format,
            materials,
            by: match m.by {
                ModelNames::Material => NameSource::Material,
                ModelNames::Group => NameSource::Group,
            },
            y_up: m.y_up.unwrap_or(format == ModelFormat::Gltf),
        }))
    }

    fn tree(&mut self, key: &str, t: &TreeDef, index_of: &dyn Fn(&str) -> u32) -> Option<Geometry> {
        let mut ok = self.size(&format!("{key}.height"), t.height);
        let base_ok = self.non_negative(&format!("{key}.crown_base"), t.crown_base);
        ok &= base_ok;
        if ok && t.crown_base >= t.height {
            self.err(
                &format!("{key}.crown_base"),
                format!(
                    "the crown base {} m must be below the tree's height {} m",
                    t.crown_base, t.height
                ),
            );
            ok = false;
        }
        ok &= self.size(&format!("{key}.crown_diameter"), t.crown_diameter);
        ok &= self.positive(&format!("{key}.lai"), t.lai);
        ok &= self.size_or_zero(&format!("{key}.trunk_diameter"), t.trunk_diameter);
        let has_trunk = t.trunk_diameter > 0.0 && t.crown_base > 0.0;
        if has_trunk && t.materials.trunk.is_none() {
            self.err(
                &format!("{key}.materials"),
                "missing field `trunk`: a tree with a trunk needs its material",
            );
            ok = false;
        }
        let (leaf, lad_ok) = self.leaf(&format!("{key}.leaf"), &t.leaf);
        ok &= lad_ok;
        let variants = self.variants(key, t.variants, t.assign);
        let ((leaf, lad), variants) = (leaf?, variants?);
        let leaf_material = index_of(&t.materials.leaf);
        let params = TreeParams {
            height_m: t.height,
            crown_base_m: t.crown_base,
            crown_diameter_m: t.crown_diameter,
            crown: match t.crown {
                CrownFormDef::Ellipsoid => CrownForm::Ellipsoid,
                CrownFormDef::Cone => CrownForm::Cone,
                CrownFormDef::Cylinder => CrownForm::Cylinder,
            },
            crown_lai: t.lai,
            leaf,
            lad,
            trunk_diameter_m: t.trunk_diameter,
            trunk_sides: 8,
            trunk_material: t.materials.trunk.as_deref().map_or(leaf_material, index_of),
            leaf_material,
        };
        if ok {
            // The leaf budget, and sizes the generator refuses, are reported here rather than
            // when the scene is built.
            if let Err(e) = params.leaf_cloud().and_then(|c| c.leaf_count()) {
                self.err(&format!("{key}.lai"), e.to_string());
                ok = false;
            }
        }
        ok.then_some(Geometry::Tree { params, variants })
    }

    fn corn(
        &mut self,
        key: &str,
        c: &CornDef,
        index_of: &dyn Fn(&str) -> u32,
        rows_cell: Option<[f64; 2]>,
    ) -> Option<Geometry> {
        let d = CornParams::oasis();
        let mut ok = self.size(&format!("{key}.height"), c.height);
        let leaves = c.leaves.unwrap_or(d.leaves);
        if !(1..=100).contains(&leaves) {
            self.err(
                &format!("{key}.leaves"),
                format!("must be 1 to 100, not {leaves}"),
            );
            ok = false;
        }
        let mut pos = |v: &mut Self, field: &str, x: Option<f64>, default: f64| -> f64 {
            let x = x.unwrap_or(default);
            ok &= v.size(&format!("{key}.{field}"), x);
            x
        };
        let leaf_length = pos(self, "leaf_length", c.leaf_length, d.leaf_length_m);
        let leaf_width = pos(self, "leaf_width", c.leaf_width, d.leaf_width_m);
        // Non-negative angles (degrees) under the angle rule.
        let mut nonneg_angle = |v: &mut Self, field: &str, x: Option<f64>, default: f64| -> f64 {
            let x = x.unwrap_or(default);
            let path = format!("{key}.{field}");
            ok &= v.non_negative(&path, x) && v.angle(&path, x);
            x
        };
        let curvature = nonneg_angle(self, "curvature", c.curvature, d.curvature_deg);
        let azimuth_jitter = nonneg_angle(self, "azimuth_jitter", c.azimuth_jitter, 10.0);
        let stem_diameter = c.stem_diameter.unwrap_or(d.stem_diameter_m);
        ok &= self.size_or_zero(&format!("{key}.stem_diameter"), stem_diameter);
        let size_jitter = c.size_jitter.unwrap_or(0.05);
        ok &= self.within(&format!("{key}.size_jitter"), size_jitter, 0.0, 1.0, true);
        let phyllotaxy = c.phyllotaxy.unwrap_or(d.phyllotaxy_deg);
        ok &= self.angle(&format!("{key}.phyllotaxy"), phyllotaxy);
        let incl_key = format!("{key}.mean_inclination");
        if self.finite(&incl_key, c.mean_inclination)
            && !(c.mean_inclination > 0.0 && c.mean_inclination < 90.0)
        {
            self.err(
                &incl_key,
                format!("must be in (0, 90), not {}", c.mean_inclination),
            );
            ok = false;
        }
        let mut target_lai = None;
        let target_area = match (&c.target_lai, c.leaf_area) {
            (Some(_), Some(_)) => {
                self.err(key, "give `target_lai` or `leaf_area`, not both");
                ok = false;
                None
            }
            (None, Some(a)) => {
                ok &= self.positive(&format!("{key}.leaf_area"), a);
                Some(a)
            }
            (Some(t), None) => {
                let tkey = format!("{key}.target_lai");
                ok &= self.positive(&tkey, t.value);
                let rw = t.row_width.or(rows_cell.map(|c| c[0]));
                let ps = t.plant_spacing.or(rows_cell.map(|c| c[1]));
                match (rw, ps) {
                    (Some(rw), Some(ps)) => {
                        ok &= self.size(&format!("{tkey}.row_width"), rw);
                        ok &= self.size(&format!("{tkey}.plant_spacing"), ps);
                        target_lai = Some((t.value, [rw, ps]));
                        Some(t.value * rw * ps)
                    }
                    _ => {
                        self.err(
                            &tkey,
                            "give `row_width` and `plant_spacing` (the area of ground per \
                             plant), or place the corn in `rows`",
                        );
                        ok = false;
                        None
                    }
                }
            }
            (None, None) => None,
        };
        let variants = self.variants(key, c.variants, c.assign)?;
        let params = CornParams {
            height_m: c.height,
            leaves,
            leaf_length_m: leaf_length,
            leaf_width_m: leaf_width,
            mean_inclination_deg: c.mean_inclination,
            curvature_deg: curvature,
            phyllotaxy_deg: phyllotaxy,
            stem_diameter_m: stem_diameter,
            azimuth_jitter_deg: azimuth_jitter,
            size_jitter,
            target_leaf_area_m2: target_area,
            stem_material: index_of(&c.materials.stem),
            leaf_material: index_of(&c.materials.leaf),
        };
        ok.then_some(Geometry::Corn {
            params,
            target_lai,
            variants,
        })
    }

    fn lsystem(
        &mut self,
        key: &str,
        l: &LsystemDef,
        index_of: &dyn Fn(&str) -> u32,
    ) -> Option<Geometry> {
        let mut ok = true;
        let d = TurtleOptions::default();
        let step = l.step.unwrap_or(d.step_m);
        ok &= self.positive(&format!("{key}.step"), step);
        let angle = l.angle.unwrap_or(d.angle_deg);
        ok &= self.finite(&format!("{key}.angle"), angle);
        let width = l.width.unwrap_or(d.width_m);
        ok &= self.non_negative(&format!("{key}.width"), width);
        let variants = self.variants(key, l.variants, l.assign);
        let gkey = format!("{key}.grammar");
        let path = self.existing_file(&gkey, &l.grammar)?;
        let grammar = match Grammar::from_file(&path) {
            Ok(g) => g,
            Err(e) => {
                self.err(&gkey, e.to_string());
                return None;
            }
        };
        let declared: Vec<String> = grammar.param_names().map(str::to_string).collect();
        let declared_refs: Vec<&str> = declared.iter().map(String::as_str).collect();
        let mut params = Vec::new();
        for (name, v) in l.params.iter() {
            let pkey = format!("{key}.params.{name}");
            if !declared.contains(name) {
                self.err(
                    &pkey,
                    suggest::unknown("grammar parameter", name, &declared_refs),
                );
                ok = false;
            } else if self.finite(&pkey, *v) {
                params.push((name.clone(), *v));
            } else {
                ok = false;
            }
        }
        let turtle = TurtleOptions {
            step_m: step,
            angle_deg: angle,
            width_m: width,
            stem_material: index_of(&l.materials.stem),
            leaf_material: index_of(&l.materials.leaf),
            ..d
        };
        let variants = variants?;
        ok.then_some(Geometry::Lsystem {
            path,
            grammar,
            params,
            turtle,
            variants,
        })
    }

    pub(super) fn file_placement(
        &mut self,
        key: &str,
        path: &Path,
        format: ListFormat,
        corner: Option<[f64; 2]>,
        species: Option<&[String]>,
        tile: &Tile,
    ) -> Option<Placement> {
        let mut ok = true;
        if let Some(c) = corner {
            let ckey = format!("{key}.corner");
            if format == ListFormat::Csv {
                self.err(
                    &ckey,
                    "`corner` is for `format: less` and `format: dart` lists (CSV positions \
                     are scene coordinates)",
                );
                ok = false;
            }
            ok &= self.finite(&format!("{ckey}[0]"), c[0]);
            ok &= self.finite(&format!("{ckey}[1]"), c[1]);
        }
        if let Some(names) = species {
            if names.is_empty() {
                self.err(&format!("{key}.species"), "name at least one species");
                ok = false;
            }
            if names.iter().any(|n| n.trim().is_empty()) {
                self.err(
                    &format!("{key}.species"),
                    "a species name must not be empty",
                );
                ok = false;
            }
        }
        let path = self.existing_file(&format!("{key}.file"), path)?;
        ok.then(|| {
            Placement::File(TreeList {
                path,
                format,
                corner: corner.unwrap_or([tile.x[0], tile.y[0]]),
                species: species.map(<[String]>::to_vec),
            })
        })
    }

    pub(super) fn rows_placement(
        &mut self,
        key: &str,
        r: &RowsDef,
        tile: &Tile,
    ) -> Option<Placement> {
        let mut ok = self.size(&format!("{key}.row_width"), r.row_width);
        ok &= self.size(&format!("{key}.plant_spacing"), r.plant_spacing);
        ok &= self.finite(&format!("{key}.azimuth"), r.azimuth)
            && self.in_range(
                &format!("{key}.azimuth"),
                r.azimuth,
                sylva_scene::range::ANGLE_DEG,
            );
        ok &= self.non_negative(&format!("{key}.jitter"), r.jitter)
            && (r.jitter == 0.0 || self.size(&format!("{key}.jitter"), r.jitter));
        if let Some(o) = r.origin {
            ok &= self.world_xy(&format!("{key}.origin[0]"), o[0]);
            ok &= self.world_xy(&format!("{key}.origin[1]"), o[1]);
        }
        let rkey = format!("{key}.region");
        let region = match &r.region {
            None => Region::Extent([tile.x, tile.y]),
            Some(RegionDef::Extent(e)) => {
                let ekey = format!("{rkey}.extent");
                ok &= self.range_pair(&format!("{ekey}[0]"), e[0], "x range");
                ok &= self.range_pair(&format!("{ekey}[1]"), e[1], "y range");
                Region::Extent(*e)
            }
            Some(RegionDef::Polygon(v)) => {
                let pkey = format!("{rkey}.polygon");
                if v.len() < 3 {
                    self.err(
                        &pkey,
                        format!("a polygon needs at least 3 vertices, not {}", v.len()),
                    );
                    ok = false;
                }
                for (i, p) in v.iter().enumerate() {
                    ok &= self.finite(&format!("{pkey}[{i}][0]"), p[0]);
                    ok &= self.finite(&format!("{pkey}[{i}][1]"), p[1]);
                }
                Region::Polygon(v.clone())
            }
        };
        if ok {
            let area = region_area(&region);
            let plants = area / (r.row_width * r.plant_spacing);
            if plants > MAX_ROW_PLANTS {
                self.err(
                    key,
                    format!(
                        "about {plants:.0} plants in {area} m²: more than the limit of \
                         {MAX_ROW_PLANTS:.0}"
                    ),
                );
                ok = false;
            }
        }
        ok.then_some(Placement::Rows(Rows {
            row_width_m: r.row_width,
            plant_spacing_m: r.plant_spacing,
            azimuth_deg: r.azimuth,
            origin: r.origin,
            region,
            jitter_m: r.jitter,
            random_rotation: r.random_rotation,
        }))
    }

    /// The views of a `zenith_sweep` and whether they are valid.
    pub(super) fn zenith_sweep(&mut self, key: &str, z: &ZenithSweepDef) -> (Vec<View>, bool) {
        let zkey = format!("{key}.zenith_sweep.zeniths");
        let [start, stop, step] = z.zeniths;
        let mut ok = true;
        for (i, v) in z.zeniths.iter().enumerate() {
            ok &= self.finite(&format!("{zkey}[{i}]"), *v);
        }
        ok &= self.finite(&format!("{key}.zenith_sweep.azimuth"), z.azimuth);
        if !ok {
            return (Vec::new(), false);
        }
        if !(start >= 0.0 && stop < 90.0) {
            self.err(&zkey, "every view zenith must lie in [0, 90)");
            ok = false;
        }
        if start > stop {
            self.err(&zkey, format!("start {start} is greater than stop {stop}"));
            ok = false;
        }
        if step.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            self.err(
                &format!("{zkey}[2]"),
                format!("step must be positive, not {step}"),
            );
            ok = false;
        }
        if !ok {
            return (Vec::new(), false);
        }
        let n = match super::sensors::sweep_count(start, stop, step) {
            Ok(n) => n,
            Err(m) => {
                self.err(&zkey, m);
                return (Vec::new(), false);
            }
        };
        let zs: Vec<f64> = (0..n).map(|k| start + k as f64 * step).collect();
        let azimuth = z.azimuth.rem_euclid(360.0);
        let views = zs
            .iter()
            .zip(sweep_labels(&zs))
            .map(|(z, label)| View {
                label,
                zenith_deg: *z,
                azimuth_deg: azimuth,
                signed_zenith_deg: Some(*z),
            })
            .collect();
        (views, true)
    }
}

/// The area of a rows region (m²): the rectangle's, or the polygon's by the shoelace formula.
pub fn region_area(region: &Region) -> f64 {
    match region {
        Region::Extent([[x0, x1], [y0, y1]]) => (x1 - x0) * (y1 - y0),
        Region::Polygon(v) => {
            let n = v.len();
            let twice: f64 = (0..n)
                .map(|i| {
                    let (a, b) = (v[i], v[(i + 1) % n]);
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum();
            0.5 * twice.abs()
        }
    }
}
