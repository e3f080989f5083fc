//! Georeferencing of the outputs: where the rendered scene lies in the world
//! ([`SceneFrame`]), the world footprint of an orthographic view ([`MapGrid`]) and the world
//! pose of a camera ([`CameraPose`]).
//!
//! The experiment's sensors (footprints, `z_ref`, camera positions) are in world coordinates, as
//! written; the scene is built in local ones, world = local + [`SceneFrame::origin`], so what
//! the writer takes from the scene (the tile, the ground's mean height) is moved by the origin.
//! An orthographic view's pixels are cells of its horizontal footprint, so its image is a map:
//! row 0 is the footprint's north edge and column 0 its west edge
//! ([`sylva_optics::sensor::OrthoGrid::cell_point`]), the order of the EXR's and the GeoTIFF's
//! rows alike.

use sylva_render::SensorKind;
use sylva_scene::Scene;

/// Where the rendered scene lies in the world: what the output writer needs to put the render's
/// local coordinates on a map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneFrame {
    /// World coordinates of the scene's local (0, 0, 0) (m): world = local + origin.
    pub origin: [f64; 3],
    /// The scene's tile `[[x0, x1], [y0, y1]]` (local): the footprint of an orthographic
    /// sensor that gives none.
    pub tile: [[f64; 2]; 2],
    /// The reference-plane height of an orthographic sensor without `z_ref` (local): the
    /// ground's mean height, 0 without ground (as `sylva_render::Pass::new` takes it).
    pub z_ground: f64,
}

impl SceneFrame {
    /// The frame of `scene`.
    pub fn of(scene: &Scene) -> SceneFrame {
        SceneFrame {
            // The one place the local origin enters the outputs.
            origin: scene.origin,
            tile: [scene.tile.x, scene.tile.y],
            z_ground: scene.ground_mean_height().unwrap_or(0.0),
        }
    }
}

/// The map of an orthographic view: its footprint in world coordinates, on a north-up grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapGrid {
    /// West and east edges (world, m).
    pub x: [f64; 2],
    /// South and north edges (world, m).
    pub y: [f64; 2],
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Height of the reference plane whose cells the pixels are (world, m).
    pub z_ref: f64,
}

impl MapGrid {
    /// The map of a `width` × `height` view of an orthographic sensor `kind` (world
    /// coordinates) in `frame`: its footprint, or else the scene's tile moved to the world;
    /// `None` for other sensors, which are not maps.
    pub fn of(kind: &SensorKind, frame: &SceneFrame, width: u32, height: u32) -> Option<MapGrid> {
        let SensorKind::Orthographic {
            footprint, z_ref, ..
        } = kind
        else {
            return None;
        };
        let [ox, oy, oz] = frame.origin;
        let t = frame.tile;
        let [x, y] =
            footprint.unwrap_or([[t[0][0] + ox, t[0][1] + ox], [t[1][0] + oy, t[1][1] + oy]]);
        Some(MapGrid {
            x,
            y,
            width,
            height,
            z_ref: z_ref.unwrap_or(frame.z_ground + oz),
        })
    }

    /// Pixel width and height (m): the footprint over the pixel count.
    pub fn pixel_size(&self) -> [f64; 2] {
        [
            (self.x[1] - self.x[0]) / self.width as f64,
            (self.y[1] - self.y[0]) / self.height as f64,
        ]
    }

    /// GDAL's geotransform `[x_west, pixel_width, 0, y_north, 0, −pixel_height]`: pixel
    /// (col, row) covers x_west + [col, col + 1] · pixel_width, y_north − [row, row + 1] ·
    /// pixel_height.
    pub fn geotransform(&self) -> [f64; 6] {
        let [pw, ph] = self.pixel_size();
        [self.x[0], pw, 0.0, self.y[1], 0.0, -ph]
    }

    /// The corners `[x, y]`: north-west, north-east, south-east, south-west.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let ([w, e], [s, n]) = (self.x, self.y);
        [[w, n], [e, n], [e, s], [w, s]]
    }
}

/// A camera's pose in world coordinates (cameras are not maps).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CameraPose {
    /// Centre of projection (world, m).
    pub position: [f64; 3],
    /// Look direction (unit; straight down or up for a fisheye).
    pub look: [f64; 3],
    /// The image's up direction (as given; perspective cameras only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub up: Option<[f64; 3]>,
    /// Horizontal (perspective) or full (fisheye) field of view (degrees).
    pub fov_deg: f64,
}

impl CameraPose {
    /// The pose of camera `kind` (world coordinates, as the experiment gives it); `None` for
    /// sensors that are not cameras.
    pub fn of(kind: &SensorKind) -> Option<CameraPose> {
        match *kind {
            SensorKind::Perspective {
                position,
                look,
                up,
                fov_deg,
                ..
            } => {
                let n = (look[0] * look[0] + look[1] * look[1] + look[2] * look[2]).sqrt();
                Some(CameraPose {
                    position,
                    look: look.map(|c| c / n),
                    up: Some(up),
                    fov_deg,
                })
            }
            SensorKind::Fisheye {
                position,
                looking_up,
                fov_deg,
                ..
            } => Some(CameraPose {
                position,
                look: [0.0, 0.0, if looking_up { 1.0 } else { -1.0 }],
                up: None,
                fov_deg,
            }),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ortho(footprint: Option<[[f64; 2]; 2]>) -> SensorKind {
        SensorKind::Orthographic {
            resolution_m: 0.5,
            footprint,
            z_ref: None,
        }
    }

    #[test]
    fn the_map_is_the_footprint_moved_by_the_origin() {
        let frame = SceneFrame {
            origin: [412_000.0, 4_312_000.0, 1500.0],
            tile: [[0.0, 10.0], [0.0, 6.0]],
            z_ground: 2.0,
        };
        let g = MapGrid::of(&ortho(None), &frame, 20, 12).expect("a map");
        assert_eq!(g.x, [412_000.0, 412_010.0]);
        assert_eq!(g.y, [4_312_000.0, 4_312_006.0]);
        assert_eq!(g.z_ref, 1502.0);
        assert_eq!(
            g.geotransform(),
            [412_000.0, 0.5, 0.0, 4_312_006.0, 0.0, -0.5]
        );
        assert_eq!(g.corners()[0], [412_000.0, 4_312_006.0]);
        assert_eq!(g.corners()[2], [412_010.0, 4_312_000.0]);
        // A footprint and z_ref are world coordinates already.
        let world = [[412_002.0, 412_004.0], [4_312_001.0, 4_312_002.0]];
        let kind = SensorKind::Orthographic {
            resolution_m: 0.5,
            footprint: Some(world),
            z_ref: Some(1501.0),
        };
        let fp = MapGrid::of(&kind, &frame, 4, 2).unwrap();
        assert_eq!([fp.x, fp.y], world);
        assert_eq!(fp.z_ref, 1501.0);
        let cam = SensorKind::Fisheye {
            position: [412_001.0, 4_312_002.0, 1500.5],
            looking_up: true,
            fov_deg: 180.0,
            size: 8,
            rings: 2,
        };
        assert!(MapGrid::of(&cam, &frame, 8, 8).is_none());
        let pose = CameraPose::of(&cam).expect("a camera");
        assert_eq!(pose.position, [412_001.0, 4_312_002.0, 1500.5]);
        assert_eq!(pose.look, [0.0, 0.0, 1.0]);
    }
}
