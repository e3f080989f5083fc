//! Validation of an object's placement: random, explicit positions, tree lists, rows.

use crate::schema::PlacementDef;
use sylva_gen::placement::Placed;
use sylva_scene::{Boundary, Tile};

use super::{wrap_xy, Placement, Validator};

impl Validator<'_> {
    pub(super) fn placement(
        &mut self,
        key: &str,
        p: &PlacementDef,
        tile: &Tile,
        tile_ok: bool,
    ) -> Option<Placement> {
        match p {
            PlacementDef::Random {
                count,
                min_distance,
                random_rotation,
            } => {
                let mut ok = true;
                if *count == 0 {
                    self.err(&format!("{key}.random.count"), "must be at least 1");
                    ok = false;
                }
                let dkey = format!("{key}.random.min_distance");
                ok &= self.non_negative(&dkey, *min_distance)
                    && (*min_distance == 0.0 || self.size(&dkey, *min_distance));
                if ok && tile_ok && *min_distance > 0.0 {
                    // No packing of discs of diameter d covers more than π/(2√3) of the plane.
                    let r = 0.5 * min_distance;
                    let needed = *count as f64 * std::f64::consts::PI * r * r;
                    let densest = std::f64::consts::PI / (2.0 * 3f64.sqrt()) * tile.area();
                    if needed > densest {
                        self.err(
                            &format!("{key}.random"),
                            format!(
                                "{count} objects at least {min_distance} m apart cannot fit \
                                 in the {} m² tile",
                                tile.area()
                            ),
                        );
                        ok = false;
                    }
                }
                ok.then_some(Placement::Random {
                    count: *count,
                    min_distance: *min_distance,
                    random_rotation: *random_rotation,
                })
            }
            PlacementDef::At(points) => {
                if points.is_empty() {
                    self.err(&format!("{key}.at"), "at least one position is needed");
                    return None;
                }
                let mut out = Vec::with_capacity(points.len());
                let mut ok = true;
                for (i, pt) in points.iter().enumerate() {
                    let pkey = format!("{key}.at[{i}]");
                    if pt.len() != 2 && pt.len() != 3 {
                        self.err(
                            &pkey,
                            format!(
                                "a position is [x, y] or [x, y, z], not {} numbers",
                                pt.len()
                            ),
                        );
                        ok = false;
                        continue;
                    }
                    for (j, v) in pt.iter().enumerate() {
                        let jkey = format!("{pkey}[{j}]");
                        ok &= if j < 2 {
                            self.world_xy(&jkey, *v)
                        } else {
                            self.finite(&jkey, *v)
                                && self.in_range(&jkey, *v, sylva_scene::range::WORLD_Z)
                        };
                    }
                    let mut xy = [pt[0], pt[1]];
                    if tile_ok && tile.boundary == Boundary::Periodic {
                        xy = wrap_xy(xy, tile);
                    }
                    out.push(Placed {
                        xy,
                        z: pt.get(2).copied(),
                        rotation_deg: 0.0,
                        scale: 1.0,
                        ..Placed::default()
                    });
                }
                ok.then_some(Placement::At(out))
            }
            PlacementDef::File {
                path,
                format,
                corner,
                species,
            } => self.file_placement(key, path, *format, *corner, species.as_deref(), tile),
            PlacementDef::Rows(r) => self.rows_placement(&format!("{key}.rows"), r, tile),
        }
    }
}
