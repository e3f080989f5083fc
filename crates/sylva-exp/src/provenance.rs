//! Which experiment a scene file came from ([`sylva_scene::glb::Provenance`], recorded by
//! `sylva generate`), and whether rendering it with an experiment makes sense.
//!
//! The rule (docs/EXPERIMENTS.md, "Rendering a scene file"): a scene whose object names differ
//! from the experiment's was generated from another experiment, and is refused unless forced; a
//! scene generated from another version of the same objects (the file was edited since) is
//! rendered with a note, since it keeps the geometry generated then; materials that differ from
//! the experiment's get a note too, since the render uses the scene's.

use crate::error::{Diagnostic, Diagnostics, Error, Result};
use crate::experiment::Experiment;
use std::path::Path;
use sylva_scene::glb::Provenance;
use sylva_scene::Scene;

impl Experiment {
    /// What a scene file generated from this experiment records about it.
    pub fn provenance(&self) -> Provenance {
        Provenance {
            experiment: self.name.clone(),
            experiment_hash: self.hash.clone(),
            objects: self.objects.iter().map(|o| o.name.clone()).collect(),
        }
    }

    /// Checks the scene read from `scene_file` (with the provenance it `recorded`) against this
    /// experiment; returns the notes to show (and keep in `run.json`), empty when the scene was
    /// generated from this very file.
    ///
    /// # Errors
    /// [`Error::Invalid`] at `scene.objects` when the scene's objects are not this experiment's
    /// (it was generated from another experiment), unless `force`, which turns it into a note.
    pub fn check_scene_origin(
        &self,
        scene: &Scene,
        recorded: Option<&Provenance>,
        scene_file: &Path,
        force: bool,
    ) -> Result<Vec<String>> {
        let file = scene_file.display();
        let mut notes = Vec::new();
        let here = self.provenance();
        match recorded {
            None => notes.push(format!(
                "the scene file {file} does not record the experiment it was generated from \
                 (an older Sylva wrote it), so it was not checked against `{}`",
                self.name
            )),
            Some(p) if p.objects != here.objects => {
                let message = format!(
                    "the scene file {file} was generated from experiment `{}` (objects {}), not \
                     from this experiment `{}` (objects {}): regenerate it with `sylva generate {}`, \
                     or pass --force to render it anyway",
                    p.experiment,
                    names(&p.objects),
                    self.name,
                    names(&here.objects),
                    self.file.display()
                );
                if !force {
                    return Err(Error::Invalid(Diagnostics(vec![Diagnostic::at_key(
                        &self.file,
                        &self.spans,
                        "scene.objects",
                        message,
                    )])));
                }
                notes.push(format!("--force: {message}"));
            }
            Some(p) if p.experiment_hash != here.experiment_hash => {
                let from = if p.experiment == self.name {
                    "another version of this experiment".to_string()
                } else {
                    format!("experiment `{}`, which has the same objects", p.experiment)
                };
                notes.push(format!(
                    "the scene file {file} was generated from {from} (file hash {}, this \
                     file's {}): its geometry is as generated then; regenerate it with `sylva \
                     generate` if the scene changed",
                    short(&p.experiment_hash),
                    short(&here.experiment_hash)
                ));
            }
            Some(_) => {}
        }
        let differ: Vec<String> = scene
            .materials
            .iter()
            .filter(|m| self.materials.iter().find(|e| e.name == m.name) != Some(m))
            .map(|m| m.name.clone())
            .collect();
        if !differ.is_empty() || scene.materials.len() != self.materials.len() {
            notes.push(format!(
                "the scene file {file} has other materials than the experiment ({}): the render \
                 uses the scene's",
                if differ.is_empty() {
                    "a different list".to_string()
                } else {
                    names(&differ)
                }
            ));
        }
        Ok(notes)
    }
}

/// `` `a`, `b` `` (or "none").
fn names(list: &[String]) -> String {
    if list.is_empty() {
        return "none".into();
    }
    list.iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The first 12 hex digits of a hash.
fn short(hash: &str) -> &str {
    hash.get(..12).unwrap_or(hash)
}
