//! Terrain from a DEM: ESRI ASCII grids, GeoTIFF and XYZ points, triangulated (Delaunay, spade)
//! into a TIN that is both the ground mesh and the height field objects are snapped to.
//!
//! Fill policy: none. A nodata cell, a NaN height, or a query outside the points' convex hull is
//! an error naming where, because silently invented ground changes the soil's share of the
//! image. Periodic tiles: the renderer repeats the tile, so a terrain whose opposite edges
//! differ in height leaves a step at the seam; [`Terrain::edge_mismatch`] measures it so the
//! caller can warn (or refuse) with the number.

mod asc;
mod geotiff;
mod xyz;

use crate::placement::Placed;
use crate::{Error, Result};
use glam::Vec3;
use spade::{DelaunayTriangulation, FloatTriangulation, HasPosition, Point2, Triangulation};
use std::path::Path;
use sylva_scene::Mesh;

pub use asc::{read_asc, read_asc_limited};
pub use geotiff::{geokeys_epsg, read_geotiff, read_geotiff_limited, read_geotiff_with_crs};
pub use xyz::{read_xyz, read_xyz_limited};

/// Default budget of DEM cells (grid cells or points) a reader accepts: 2.5·10⁷, a 5000 × 5000
/// grid (about 0.6 GB of points before triangulation, 5·10⁷ ground triangles).
pub const MAX_DEM_CELLS: u64 = 25_000_000;

#[derive(Clone, Copy, Debug)]
struct GroundPoint {
    x: f64,
    y: f64,
    z: f64,
}

impl HasPosition for GroundPoint {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }
}

/// A DEM as read from its file, before triangulation: points in the file's (world) coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Dem {
    /// Ground points (x, y, z in m): the cell centres of a grid, or the points of a point file.
    pub points: Vec<[f64; 3]>,
    /// The EPSG code of the CRS the file names (GeoTIFF GeoKeys); `None` for formats that carry
    /// none (ESRI ASCII grids, XYZ) and GeoTIFFs without one.
    pub epsg: Option<u32>,
    /// Whether the file is a grid whose header places its cells (an ESRI ASCII grid's
    /// `xllcorner`/`xllcenter`), which a misread header shifts by half a cell.
    pub asc: bool,
}

impl Dem {
    /// Reads a DEM by its extension: `.asc` (ESRI ASCII grid), `.tif`/`.tiff` (GeoTIFF, with
    /// its CRS), `.xyz`/`.csv`/`.txt`/`.pts` (points), with a budget of `max_cells` grid cells
    /// or points, checked before the readers take memory for them.
    ///
    /// # Errors
    /// An unknown extension, or the readers' errors (a DEM over `max_cells` among them).
    pub fn read(path: &Path, max_cells: u64) -> Result<Dem> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let (points, epsg) = match ext.as_str() {
            "asc" => (read_asc_limited(path, max_cells)?, None),
            "tif" | "tiff" => read_geotiff_with_crs(path, max_cells)?,
            "xyz" | "csv" | "txt" | "pts" => (read_xyz_limited(path, max_cells)?, None),
            _ => {
                return Err(Error::Invalid(format!(
                    "{}: unknown DEM format `.{ext}` (use .asc, .tif, .xyz, .csv or .txt)",
                    path.display()
                )))
            }
        };
        Ok(Dem {
            points,
            epsg,
            asc: ext == "asc",
        })
    }

    /// The horizontal extent of the points, [[x_min, x_max], [y_min, y_max]] (cell centres for
    /// a grid); `None` without points.
    pub fn extent(&self) -> Option<[[f64; 2]; 2]> {
        let first = self.points.first()?;
        let mut e = [[first[0], first[0]], [first[1], first[1]]];
        for p in &self.points {
            e[0] = [e[0][0].min(p[0]), e[0][1].max(p[0])];
            e[1] = [e[1][0].min(p[1]), e[1][1].max(p[1])];
        }
        Some(e)
    }

    /// The lowest height; `None` without points.
    pub fn min_height(&self) -> Option<f64> {
        self.points.iter().map(|p| p[2]).reduce(f64::min)
    }
}

/// Why the distinct points `p` (x, y; heights ignored) span no area, if they do not: fewer
/// than 3, all at one (x, y), or all on one line. Checked in O(n) before triangulating,
/// because the Delaunay triangulation of many collinear points takes quadratic time.
///
/// "On one line" allows the rounding of coordinates: a point counts as off the line through
/// the two points farthest apart when its distance from it exceeds 10⁻⁹ of their distance.
pub fn degenerate(p: &[[f64; 3]]) -> Option<String> {
    if p.len() < 3 {
        return Some(format!("fewer than 3 points ({})", p.len()));
    }
    let d2 = |a: &[f64; 3], b: &[f64; 3]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    // The two points farthest apart, approximately: the farthest from the first, then the
    // farthest from that one.
    let far = |from: &[f64; 3]| {
        p.iter()
            .max_by(|a, b| d2(from, a).total_cmp(&d2(from, b)))
            .expect("at least 3 points")
    };
    let a = far(&p[0]);
    let b = far(a);
    let len2 = d2(a, b);
    if len2 == 0.0 {
        return Some(format!("all lie at ({}, {})", a[0], a[1]));
    }
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    // |cross| / |ab| is the distance from the line; compare squares to avoid the root.
    let off = p.iter().any(|q| {
        let cross = ux * (q[1] - a[1]) - uy * (q[0] - a[0]);
        cross * cross > 1e-18 * len2 * len2
    });
    (!off).then(|| {
        format!(
            "all lie on a line, from ({}, {}) to ({}, {})",
            a[0], a[1], b[0], b[1]
        )
    })
}

/// A triangulated irregular network (TIN) of ground points.
pub struct Terrain {
    name: String,
    tin: DelaunayTriangulation<GroundPoint>,
    /// Added to coordinates in messages: the world coordinates of the points' origin.
    origin: [f64; 3],
}

impl std::fmt::Debug for Terrain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Terrain({}, {} points)",
            self.name,
            self.tin.num_vertices()
        )
    }
}

impl Terrain {
    /// Triangulates `points` (x, y, z in m); `name` labels errors (a file name, say).
    ///
    /// # Errors
    /// Fewer than 3 points, non-finite coordinates, all points on a line, or two points at the
    /// same (x, y) with different heights.
    pub fn from_points(points: &[[f64; 3]], name: &str) -> Result<Terrain> {
        if let Some(p) = points.iter().find(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(Error::Invalid(format!(
                "{name}: point {p:?} is not finite (a hole in the DEM?)"
            )));
        }
        let mut sorted: Vec<[f64; 3]> = points.to_vec();
        sorted.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        sorted.dedup_by(|a, b| a[0] == b[0] && a[1] == b[1] && a[2] == b[2]);
        if let Some(w) = sorted
            .windows(2)
            .find(|w| w[0][0] == w[1][0] && w[0][1] == w[1][1])
        {
            return Err(Error::Invalid(format!(
                "{name}: two points at ({}, {}) have different heights {} and {}",
                w[0][0], w[0][1], w[0][2], w[1][2]
            )));
        }
        if let Some(why) = degenerate(&sorted) {
            return Err(Error::Invalid(format!(
                "{name}: {} points give no triangle: {why}; a DEM needs points that span an area",
                sorted.len()
            )));
        }
        let verts: Vec<GroundPoint> = sorted
            .iter()
            .map(|p| GroundPoint {
                x: p[0],
                y: p[1],
                z: p[2],
            })
            .collect();
        let tin = DelaunayTriangulation::<GroundPoint>::bulk_load_stable(verts)
            .map_err(|e| Error::Invalid(format!("{name}: cannot triangulate: {e:?}")))?;
        if tin.num_inner_faces() == 0 {
            return Err(Error::Invalid(format!(
                "{name}: {} points give no triangle (fewer than 3, or all on a line)",
                sorted.len()
            )));
        }
        Ok(Terrain {
            name: name.to_string(),
            tin,
            origin: [0.0; 3],
        })
    }

    /// Says that the points are local coordinates relative to the world point `origin`, so
    /// that messages give world coordinates (queries and the mesh stay local).
    pub fn with_origin(mut self, origin: [f64; 3]) -> Terrain {
        self.origin = origin;
        self
    }

    /// The world coordinates of the local (x, y), for messages.
    fn world_xy(&self, x: f64, y: f64) -> (f64, f64) {
        (x + self.origin[0], y + self.origin[1])
    }

    /// Reads a DEM by its extension ([`Dem::read`]) and triangulates it.
    ///
    /// # Errors
    /// As [`Dem::read`] and [`Terrain::from_points`]. As [`Terrain::from_file_limited`] with
    /// [`MAX_DEM_CELLS`].
    pub fn from_file(path: &Path) -> Result<Terrain> {
        Terrain::from_file_limited(path, MAX_DEM_CELLS)
    }

    /// Reads and triangulates a DEM as [`Terrain::from_file`] does, with a budget of
    /// `max_cells` grid cells or points, checked before the readers take memory for them.
    ///
    /// # Errors
    /// As [`Terrain::from_file`], and a DEM over `max_cells`.
    pub fn from_file_limited(path: &Path, max_cells: u64) -> Result<Terrain> {
        let dem = Dem::read(path, max_cells)?;
        Terrain::from_points(&dem.points, &path.display().to_string())
    }

    /// Number of ground points.
    pub fn num_points(&self) -> usize {
        self.tin.num_vertices()
    }

    /// The ground height at (x, y): linear inside the TIN triangle holding the point, exact at
    /// the data points.
    ///
    /// # Errors
    /// A point outside the convex hull of the data.
    pub fn height_at(&self, x: f64, y: f64) -> Result<f64> {
        let (wx, wy) = self.world_xy(x, y);
        if !(x.is_finite() && y.is_finite()) {
            return Err(Error::Invalid(format!(
                "{}: height query at ({wx}, {wy})",
                self.name
            )));
        }
        self.tin
            .barycentric()
            .interpolate(|v| v.data().z, Point2::new(x, y))
            .ok_or_else(|| {
                Error::Invalid(format!(
                    "{}: ({wx}, {wy}) is outside the terrain's data",
                    self.name
                ))
            })
    }

    /// The TIN as a mesh (one vertex per point, triangles counter-clockwise seen from above so
    /// normals point up), every triangle with `material`.
    pub fn mesh(&self, material: u32) -> Mesh {
        let positions = self
            .tin
            .vertices()
            .map(|v| {
                let d = v.data();
                Vec3::new(d.x as f32, d.y as f32, d.z as f32)
            })
            .collect();
        let triangles: Vec<[u32; 3]> = self
            .tin
            .inner_faces()
            .map(|f| f.vertices().map(|v| v.fix().index() as u32))
            .collect();
        Mesh {
            name: "terrain".into(),
            materials: vec![material; triangles.len()],
            positions,
            triangles,
        }
    }

    /// The largest height difference (m) between opposite edges of `extent`
    /// ([[x0, x1], [y0, y1]]), sampled at `samples` + 1 points along each edge: what a periodic
    /// tile would show as a step at its seams.
    ///
    /// # Errors
    /// An edge point outside the terrain.
    pub fn edge_mismatch(&self, extent: [[f64; 2]; 2], samples: usize) -> Result<f64> {
        let [[x0, x1], [y0, y1]] = extent;
        let n = samples.max(1);
        let mut worst = 0.0f64;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let y = y0 + t * (y1 - y0);
            worst = worst.max((self.height_at(x0, y)? - self.height_at(x1, y)?).abs());
            let x = x0 + t * (x1 - x0);
            worst = worst.max((self.height_at(x, y0)? - self.height_at(x, y1)?).abs());
        }
        Ok(worst)
    }
}

/// Snaps placed objects to the ground: each object without a z gets z = ground height +
/// `offset_m`; objects with an explicit z keep it. Positions are in the terrain's coordinates
/// (local ones for a terrain [`Terrain::with_origin`]); messages give world ones.
///
/// # Errors
/// An object outside the terrain (the message gives its index and position).
pub fn snap_to_ground(placed: &mut [Placed], terrain: &Terrain, offset_m: f64) -> Result<()> {
    for (i, p) in placed.iter_mut().enumerate() {
        if p.z.is_none() {
            let h = terrain.height_at(p.xy[0], p.xy[1]).map_err(|e| {
                let (x, y) = terrain.world_xy(p.xy[0], p.xy[1]);
                Error::Invalid(format!("object {} at ({x}, {y}): {e}", i + 1))
            })?;
            p.z = Some(h + offset_m);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
