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
