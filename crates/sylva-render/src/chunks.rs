//! Any number of bands: a spec with more bands than one pass carries
//! ([`sylva_optics::MAX_BANDS`]) is rendered as consecutive passes of at most that many bands
//! over the same scene, and their images are put back together as if from one pass.
//!
//! Key design decision: the split is the one place that knows of it ([`RenderSpec::band_chunks`],
//! resolved into one [`Pass`] each, and [`render_bands`]); both
//! backends keep their acceleration structures between the passes (they reuse them for a scene
//! of the same [`sylva_scene::Scene::geometry_hash`]), so geometry is built once. Each pass is
//! exactly the render of its bands alone: every sample's random stream depends on the view,
//! pixel and sample, not on the bands, so a band's pixels equal, bit for bit on the CPU, those of
//! a run of its chunk's bands. Within a pass the bands share paths (lobe choice and Russian
//! roulette look at all of its bands, docs/PHYSICS_CHOICES.md), so a band's noise — not its
//! expectation — depends on the bands it shares a pass with, as in any multi-band run.

use crate::{Error, Pass, Progress, Render, RenderSpec, Renderer, Result};
use sylva_optics::MAX_BANDS;

impl RenderSpec {
    /// The spec split into consecutive passes of at most [`MAX_BANDS`] bands (bands 1–8, 9–16,
    /// ...), each with every sensor; a spec that fits one pass (or has no band) is itself.
    pub fn band_chunks(&self) -> Vec<RenderSpec> {
        if self.bands.len() <= MAX_BANDS {
            return vec![self.clone()];
        }
        self.bands
            .chunks(MAX_BANDS)
            .map(|bands| RenderSpec {
                bands: bands.to_vec(),
                ..self.clone()
            })
            .collect()
    }
}

impl Render {
    /// The renders of [`RenderSpec::band_chunks`] put together: each view's band images in
    /// chunk order, the rays and the stage timings summed (by stage, first-seen order). The
    /// views must agree in sensor, label and size. A view's `spp` and `nodata` are the largest
    /// over the chunks (they differ only when a `stderr_target` sensor stopped its rounds at
    /// different counts for different chunks).
    ///
    /// # Errors
    /// [`Error::Spec`] when the parts do not have the same views.
    pub fn concat_bands(parts: Vec<Render>) -> Result<Render> {
        let mut parts = parts.into_iter();
        let Some(mut out) = parts.next() else {
            return Err(Error::Spec("no render to put together".into()));
        };
        for p in parts {
            if p.views.len() != out.views.len() {
                return Err(Error::Spec(format!(
                    "band passes have {} and {} views",
                    out.views.len(),
                    p.views.len()
                )));
            }
            for (v, w) in out.views.iter_mut().zip(p.views) {
                if (&v.sensor, &v.view.label, v.width, v.height)
                    != (&w.sensor, &w.view.label, w.width, w.height)
                {
                    return Err(Error::Spec(format!(
                        "band passes differ in view {} {}",
                        v.sensor, v.view.label
                    )));
                }
                v.bands.extend(w.bands);
                v.spp = v.spp.max(w.spp);
                v.nodata = v.nodata.max(w.nodata);
            }
            out.rays += p.rays;
            for t in p.timings {
                match out.timings.iter_mut().find(|o| o.stage == t.stage) {
                    Some(o) => o.seconds += t.seconds,
                    None => out.timings.push(t),
                }
            }
        }
        Ok(out)
    }
}

/// Renders `passes` (the resolved [`RenderSpec::band_chunks`] of one spec, in order) with
/// `renderer` and puts them together ([`Render::concat_bands`]); a single pass is a plain
/// render.
///
/// # Errors
/// The renderer's.
pub fn render_bands(
    renderer: &mut dyn Renderer,
    scene: &sylva_scene::Scene,
    passes: &[Pass],
    progress: &dyn Progress,
) -> Result<Render> {
    if let [pass] = passes {
        return renderer.render(scene, pass, progress);
    }
    let parts = passes
        .iter()
        .map(|p| renderer.render(scene, p, progress))
        .collect::<Result<Vec<_>>>()?;
    Render::concat_bands(parts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Band, BandImage, BandKind, Sun, Timing, View, ViewImage};

    fn spec(n: usize) -> RenderSpec {
        RenderSpec {
            bands: (0..n)
                .map(|i| Band {
                    name: format!("b{i}"),
                    range_um: Some([0.4 + 0.01 * i as f64, 0.41 + 0.01 * i as f64]),
                    srf: None,
                    kind: BandKind::Reflective {
                        direct_fraction: 0.8,
                    },
                })
                .collect(),
            sun: Sun {
                zenith_deg: 30.0,
                azimuth_deg: 0.0,
            },
            sensors: Vec::new(),
            min_depth: 3,
            max_depth: 64,
            seed: 1,
            surround: crate::Surround::NoData,
        }
    }

    #[test]
    fn chunks_are_consecutive_and_at_most_a_pass() {
        assert_eq!(spec(8).band_chunks().len(), 1);
        let c = spec(211).band_chunks();
        assert_eq!(c.len(), 27);
        assert!(c.iter().all(|s| s.bands.len() <= MAX_BANDS));
        assert_eq!(c[26].bands.len(), 211 - 26 * 8);
        let names: Vec<String> = c
            .iter()
            .flat_map(|s| s.bands.iter().map(|b| b.name.clone()))
            .collect();
        let all: Vec<String> = spec(211).bands.iter().map(|b| b.name.clone()).collect();
        assert_eq!(names, all);
    }

    /// A renderer that writes, in each band's single pixel, the band's lower wavelength, and
    /// counts its calls.
    struct Echo(usize);

    impl Renderer for Echo {
        fn backend(&self) -> &'static str {
            "echo"
        }
        fn device(&self) -> String {
            "none".into()
        }
        fn render(
            &mut self,
            _: &sylva_scene::Scene,
            pass: &Pass,
            _: &dyn Progress,
        ) -> Result<Render> {
            self.0 += 1;
            assert!(pass.n_bands <= MAX_BANDS);
            let view = ViewImage {
                sensor: "s".into(),
                view: View::nadir(),
                width: 1,
                height: 1,
                spp: 4,
                bands: pass
                    .range_um
                    .iter()
                    .map(|r| BandImage {
                        mean: vec![r.unwrap()[0] as f32],
                        stderr: vec![0.0],
                    })
                    .collect(),
                nodata: 0,
                gap: None,
            };
            Ok(Render {
                backend: "echo".into(),
                device: "none".into(),
                views: vec![view],
                timings: vec![Timing {
                    stage: "trace".into(),
                    seconds: 1.0,
                }],
                rays: 10,
            })
        }
    }

    #[test]
    fn passes_are_put_back_in_band_order() {
        let scene = sylva_scene::Scene::new(sylva_scene::Tile {
            x: [0.0, 1.0],
            y: [0.0, 1.0],
            boundary: sylva_scene::Boundary::Periodic,
        });
        let mut r = Echo(0);
        let s = spec(20);
        let passes: Vec<Pass> = s
            .band_chunks()
            .iter()
            .map(|c| Pass::new(&scene, c).unwrap())
            .collect();
        let out = render_bands(&mut r, &scene, &passes, &crate::NoProgress).unwrap();
        assert_eq!(r.0, 3);
        assert_eq!(out.views[0].bands.len(), 20);
        for (b, img) in s.bands.iter().zip(&out.views[0].bands) {
            assert_eq!(img.mean[0], b.range_um.unwrap()[0] as f32);
        }
        assert_eq!(out.rays, 30);
        assert_eq!(
            out.timings,
            vec![Timing {
                stage: "trace".into(),
                seconds: 3.0
            }]
        );
    }
}
