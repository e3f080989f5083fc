//! The performance-sweep forest: N instances of one leaf-cloud tree on a jittered grid.

use glam::{Affine3A, Quat, Vec3};
use std::collections::BTreeMap;
use sylva_gen::leaf_cloud::{self, Amount, CrownShape, Lad, LeafCloud, LeafShape};
use sylva_optics::rng::Rng;
use sylva_render::{Band, BandKind, RenderSpec, Sensor, SensorKind, Sun, View};
use sylva_scene::{Boundary, Instance, Material, Optics, Scene, Temperature, Tile};

/// Parameters of the benchmark forest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForestParams {
    /// Number of trees.
    pub trees: usize,
    /// Leaves per tree (two triangles each).
    pub leaves_per_tree: u64,
    /// Ground area per tree (m²); the tile grows with the tree count at this density.
    pub area_per_tree_m2: f64,
    /// Image size in pixels along each side.
    pub pixels: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Seed of positions, rotations and leaves.
    pub seed: u64,
    /// Adds a thermal band `tir` (8–14 µm, sky 260 K) to the pass, with leaf ρ 0.01, τ 0 at
    /// 303 K sunlit / 298 K shaded and soil ρ 0.05 at 315 K / 300 K (issue 5: the cost of a TIR
    /// band on top of red + NIR). Default false.
    pub thermal: bool,
}

impl ForestParams {
    /// The issue-3 sweep point: `trees` trees of 5,000 square leaves (10,000 triangles), 25 m² per
    /// tree (400 trees per hectare), a 1000 × 1000 nadir image, 16 spp.
    pub fn sweep(trees: usize) -> Self {
        ForestParams {
            trees,
            leaves_per_tree: 5_000,
            area_per_tree_m2: 25.0,
            pixels: 1000,
            spp: 16,
            seed: 7,
            thermal: false,
        }
    }
}

fn optics(pairs: &[(&str, f32, f32)]) -> BTreeMap<String, Optics> {
    pairs
        .iter()
        .map(|&(b, r, t)| {
            (
                b.to_string(),
                Optics {
                    reflectance: r,
                    transmittance: t,
                },
            )
        })
        .collect()
}

/// Builds the forest: a square periodic tile of side sqrt(trees × area per tree), trees on a
/// jittered square grid (so crowns 4 m wide never overlap at 25 m² per tree), random rotation
/// about z; one crown mesh (ellipsoid 4 m wide, 5 m tall, centred at 5.5 m) instanced N times.
///
/// # Errors
/// From the leaf-cloud generator.
pub fn forest_scene(p: &ForestParams) -> sylva_gen::Result<Scene> {
    let cols = (p.trees as f64).sqrt().ceil() as usize;
    let spacing = p.area_per_tree_m2.sqrt();
    let side = cols as f64 * spacing;
    let mut scene = Scene::new(Tile {
        x: [0.0, side],
        y: [0.0, side],
        boundary: Boundary::Periodic,
    });
    let (soil_tir, leaf_tir) = (("tir", 0.05, 0.0), ("tir", 0.01, 0.0));
    let (soil_t, leaf_t) = ((315.0, 300.0), (303.0, 298.0));
    let temperature =
        |(sunlit_k, shaded_k)| p.thermal.then_some(Temperature { sunlit_k, shaded_k });
    let soil_optics = [("red", 0.12, 0.0), ("nir", 0.25, 0.0), soil_tir];
    let soil = scene.add_material(Material {
        name: "soil".into(),
        optics: optics(&soil_optics[..if p.thermal { 3 } else { 2 }]),
        temperature: temperature(soil_t),
    });
    let leaf_optics = [("red", 0.06, 0.03), ("nir", 0.45, 0.45), leaf_tir];
    let leaf = scene.add_material(Material {
        name: "leaf".into(),
        optics: optics(&leaf_optics[..if p.thermal { 3 } else { 2 }]),
        temperature: temperature(leaf_t),
    });
    scene.add_flat_ground(0.0, soil);
    let crown = leaf_cloud::build(
        &LeafCloud {
            shape: CrownShape::Ellipsoid {
                radii: [2.0, 2.0, 2.5],
            },
            offset: [0.0, 0.0, 5.5],
            leaf: LeafShape::Square { size: 0.1 },
            lad: Lad::Spherical,
            amount: Amount::Count(p.leaves_per_tree),
            material: leaf,
        },
        p.seed,
    )?;
    let mesh = scene.add_mesh(crown);
    let mut rng = Rng::new(sylva_optics::rng::seed_key(p.seed), 0xBE7C, 0, 0);
    let jitter = (spacing - 4.0).max(0.0) * 0.5;
    for k in 0..p.trees {
        let (i, j) = ((k % cols) as f64, (k / cols) as f64);
        let x = (i + 0.5) * spacing + (rng.next_f32() as f64 * 2.0 - 1.0) * jitter;
        let y = (j + 0.5) * spacing + (rng.next_f32() as f64 * 2.0 - 1.0) * jitter;
        let rot = Quat::from_rotation_z(rng.next_f32() * std::f32::consts::TAU);
        scene.instances.push(Instance {
            mesh,
            transform: Affine3A::from_rotation_translation(rot, Vec3::new(x as f32, y as f32, 0.0)),
        });
    }
    Ok(scene)
}

/// The render spec of the sweep: red + NIR (+ TIR when `p.thermal`) in one pass, nadir view
/// over the whole tile.
pub fn forest_spec(p: &ForestParams, scene: &Scene) -> RenderSpec {
    let side = scene.tile.width();
    let mut bands = vec![
        Band {
            name: "red".into(),
            range_um: Some([0.59, 0.67]),
            srf: None,
            kind: BandKind::Reflective {
                direct_fraction: 0.876,
            },
        },
        Band {
            name: "nir".into(),
            range_um: Some([0.85, 1.0]),
            srf: None,
            kind: BandKind::Reflective {
                direct_fraction: 0.923,
            },
        },
    ];
    if p.thermal {
        bands.push(Band {
            name: "tir".into(),
            range_um: Some([8.0, 14.0]),
            srf: None,
            kind: BandKind::Thermal {
                sky_temperature_k: 260.0,
            },
        });
    }
    RenderSpec {
        bands,
        sun: Sun {
            zenith_deg: 34.4,
            azimuth_deg: 122.8,
        },
        sensors: vec![Sensor {
            name: "nadir".into(),
            kind: SensorKind::Orthographic {
                resolution_m: side / p.pixels as f64,
                footprint: None,
                z_ref: None,
            },
            views: vec![View::nadir()],
            spp: p.spp,
            stderr_target: None,
        }],
        min_depth: sylva_optics::estimator::DEFAULT_MIN_DEPTH,
        max_depth: sylva_optics::estimator::DEFAULT_MAX_DEPTH,
        seed: p.seed,
        surround: sylva_render::Surround::NoData,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(thermal: bool) -> ForestParams {
        ForestParams {
            leaves_per_tree: 50,
            pixels: 8,
            spp: 1,
            thermal,
            ..ForestParams::sweep(4)
        }
    }

    #[test]
    fn sweep_is_reflective_only() {
        let p = ForestParams::sweep(10);
        assert!(!p.thermal);
        let scene = forest_scene(&small(false)).expect("scene");
        let spec = forest_spec(&small(false), &scene);
        assert_eq!(
            spec.bands
                .iter()
                .map(|b| b.name.as_str())
                .collect::<Vec<_>>(),
            ["red", "nir"]
        );
        assert!(scene
            .materials
            .iter()
            .all(|m| m.temperature.is_none() && !m.optics.contains_key("tir")));
    }

    #[test]
    fn thermal_adds_exactly_one_tir_band_and_temperatures_on_both_materials() {
        let p = small(true);
        let scene = forest_scene(&p).expect("scene");
        let spec = forest_spec(&p, &scene);
        let thermal: Vec<&Band> = spec
            .bands
            .iter()
            .filter(|b| matches!(b.kind, BandKind::Thermal { .. }))
            .collect();
        assert_eq!(thermal.len(), 1);
        assert_eq!(spec.bands.len(), 3);
        assert_eq!(thermal[0].name, "tir");
        assert_eq!(thermal[0].range_um, Some([8.0, 14.0]));
        assert_eq!(
            thermal[0].kind,
            BandKind::Thermal {
                sky_temperature_k: 260.0
            }
        );
        // The reflective bands are those of the plain sweep.
        assert_eq!(
            spec.bands[..2],
            forest_spec(&small(false), &scene).bands[..]
        );
        let by_name = |n: &str| {
            scene
                .materials
                .iter()
                .find(|m| m.name == n)
                .expect("material")
        };
        for (name, rho, (sunlit_k, shaded_k)) in [
            ("leaf", 0.01, (303.0, 298.0)),
            ("soil", 0.05, (315.0, 300.0)),
        ] {
            let m = by_name(name);
            assert_eq!(
                m.optics["tir"],
                Optics {
                    reflectance: rho,
                    transmittance: 0.0
                },
                "{name}"
            );
            assert_eq!(
                m.temperature,
                Some(Temperature { sunlit_k, shaded_k }),
                "{name}"
            );
        }
        assert_eq!(scene.materials.len(), 2);
        // The geometry is that of the reflective forest: only materials change.
        assert_eq!(
            scene.geometry_hash(),
            forest_scene(&small(false)).expect("scene").geometry_hash()
        );
        // The pass resolves: every material has what the thermal band needs.
        let pass = sylva_render::Pass::new(&scene, &spec).expect("pass");
        assert_eq!(pass.n_bands, 3);
        assert!(pass
            .materials
            .iter()
            .all(|m| m.emission_sunlit[2] > m.emission_shaded[2] && m.emission_shaded[2] > 0.0));
    }
}
