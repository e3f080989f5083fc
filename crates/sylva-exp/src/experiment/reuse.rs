//! Reusing a built scene for another experiment of the same geometry (a sweep point or a
//! retrieval step that changes only optics, temperatures, sun or sensors): the key that says
//! when two experiments build the same geometry, and the swap of the materials.

use super::{Experiment, Object};
use crate::error::{Error, Result};
use crate::schema::SceneDef;
use std::path::PathBuf;
use sylva_scene::{Scene, Tile};

/// What the scene of an experiment depends on: equal keys give equal scenes, up to materials.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryKey {
    scene: SceneDef,
    seed: u64,
    tile: Tile,
    objects: Vec<Object>,
    dem: Option<PathBuf>,
    ground: Option<u32>,
}

impl Experiment {
    /// The key of this experiment's geometry ([`GeometryKey`]).
    pub fn geometry_key(&self) -> GeometryKey {
        GeometryKey {
            scene: self.source.scene.clone(),
            seed: self.seed,
            tile: self.tile,
            objects: self.objects.clone(),
            dem: self.dem.clone(),
            ground: self.ground,
        }
    }

    /// Gives `scene`, built for an experiment with the same [`GeometryKey`], this experiment's
    /// materials, exactly as [`Experiment::build_scene`] would.
    ///
    /// # Errors
    /// [`Error::Scene`] when a material is invalid.
    pub fn set_materials(&self, scene: &mut Scene) -> Result<()> {
        let mut fresh = Scene::new(self.tile);
        for m in &self.materials {
            m.validate()
                .map_err(|e| Error::Scene(sylva_scene::Error::Invalid(e)))?;
            fresh.add_material(m.clone());
        }
        scene.materials = fresh.materials;
        Ok(())
    }
}

/// The last scene built, kept for the next experiment of the same geometry
/// ([`Experiment::geometry_key`]): that one gets the scene with its own materials
/// ([`Experiment::set_materials`]), exactly as [`Experiment::build_scene`] would build it.
/// Sweeps and the Python package keep one.
#[derive(Default)]
pub struct SceneCache {
    scene: Option<(GeometryKey, Scene)>,
    builds: usize,
}

impl SceneCache {
    /// The scene of `exp`, built when its geometry differs from the cached scene's, else the
    /// cached scene with `exp`'s materials; the flag says whether it was built.
    ///
    /// # Errors
    /// As [`Experiment::build_scene`] (the cache is then empty).
    pub fn scene(&mut self, exp: &Experiment) -> Result<(&Scene, bool)> {
        let key = exp.geometry_key();
        let built = match self.scene.as_mut() {
            Some((old, s)) if *old == key => {
                exp.set_materials(s)?;
                false
            }
            _ => {
                // Free the old scene before building the new one.
                drop(self.scene.take());
                let s = exp.build_scene()?;
                self.builds += 1;
                self.scene = Some((key, s));
                true
            }
        };
        Ok((
            &self.scene.as_ref().expect("built or reused above").1,
            built,
        ))
    }

    /// The cached scene, if any.
    pub fn current(&self) -> Option<&Scene> {
        self.scene.as_ref().map(|(_, s)| s)
    }

    /// Forgets the cached scene (after a failed render, whose state is not trusted).
    pub fn clear(&mut self) {
        self.scene = None;
    }

    /// Scenes built so far.
    pub fn builds(&self) -> usize {
        self.builds
    }
}
