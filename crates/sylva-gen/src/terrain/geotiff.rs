//! Single-band GeoTIFF DEMs: pixel scale (tag 33550), tie point (33922), raster type and CRS
//! from the GeoKey directory (34735: keys 1025, 3072 and 2048) and GDAL's nodata (42113).

use crate::{Error, Result};
use std::path::Path;
use sylva_scene::range;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

/// Reads a single-band GeoTIFF (integer or float samples) as points at the pixel centres.
///
/// Pixel (column c, row r) maps to x = X + (c + ½ − I)·sx, y = Y − (r + ½ − J)·sy with the tie
/// point (I, J) → (X, Y) and pixel scale (sx, sy) for PixelIsArea (the default); without the
/// ½ for PixelIsPoint. Rotated or sheared rasters (ModelTransformationTag) are not supported.
///
/// # Errors
/// A missing file, an undecodable or multi-band image, missing georeferencing tags, or a
/// nodata/NaN pixel (named by row and column; no fill). As [`read_geotiff_limited`] with
/// [`super::MAX_DEM_CELLS`].
pub fn read_geotiff(path: &Path) -> Result<Vec<[f64; 3]>> {
    read_geotiff_limited(path, super::MAX_DEM_CELLS)
}

/// Reads a GeoTIFF as [`read_geotiff`] does, refusing an image of more than `max_cells`
/// pixels before it is decoded.
///
/// # Errors
/// As [`read_geotiff`], and an image over `max_cells` pixels (the message says how to raise
/// the limit).
pub fn read_geotiff_limited(path: &Path, max_cells: u64) -> Result<Vec<[f64; 3]>> {
    read_geotiff_with_crs(path, max_cells).map(|(points, _)| points)
}

/// GeoKey `ProjectedCSTypeGeoKey`: the EPSG code of a projected CRS.
const PROJECTED_CS_TYPE: u16 = 3072;
/// GeoKey `GeographicTypeGeoKey`: the EPSG code of a geographic CRS.
const GEOGRAPHIC_TYPE: u16 = 2048;
/// GeoKey `GTRasterTypeGeoKey`: 1 PixelIsArea, 2 PixelIsPoint.
const RASTER_TYPE: u16 = 1025;

/// The value of GeoKey `key` when it is stored in the directory itself (TIFFTagLocation 0).
fn geokey(keys: &[u16], key: u16) -> Option<u16> {
    keys.get(4..)?
        .chunks_exact(4)
        .find(|e| e[0] == key && e[1] == 0)
        .map(|e| e[3])
}

/// The EPSG code of the CRS a GeoKey directory names: the projected CRS (key 3072) if one is
/// given, else the geographic one (key 2048); `None` for none, undefined (0) or user-defined
/// (32767) CRSs.
pub fn geokeys_epsg(keys: &[u16]) -> Option<u32> {
    let code = |k| geokey(keys, k).filter(|&c| c != 0 && c != 32767);
    code(PROJECTED_CS_TYPE)
        .or_else(|| code(GEOGRAPHIC_TYPE))
        .map(u32::from)
}

/// Reads a GeoTIFF DEM as [`read_geotiff_limited`] does, and the EPSG code of its CRS from its
/// GeoKeys ([`geokeys_epsg`]; `None` when it names none).
///
/// # Errors
/// As [`read_geotiff_limited`].
pub fn read_geotiff_with_crs(path: &Path, max_cells: u64) -> Result<(Vec<[f64; 3]>, Option<u32>)> {
    let file = sylva_scene::input::open_capped(path, sylva_scene::input::MAX_DEM_TIFF_BYTES)
        .map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
    let bad = |m: String| Error::Invalid(format!("{}: {m}", path.display()));
    let mut dec =
        Decoder::new(std::io::BufReader::new(file)).map_err(|e| bad(format!("not a TIFF: {e}")))?;
    let (w, h) = dec.dimensions().map_err(|e| bad(e.to_string()))?;
    let cells = u64::from(w) * u64::from(h);
    if cells > max_cells {
        return Err(bad(format!(
            "the {w} × {h} image has {cells} pixels, more than the DEM cell limit of {max_cells} \
             (raise it with `limits: {{max_dem_cells: N}}` in the experiment)"
        )));
    }
    let color = dec.colortype().map_err(|e| bad(e.to_string()))?;
    if !matches!(color, tiff::ColorType::Gray(_)) {
        return Err(bad(format!(
            "a DEM must have one band, this image is {color:?}"
        )));
    }
    let scale = dec
        .get_tag_f64_vec(Tag::ModelPixelScaleTag)
        .map_err(|_| bad("no ModelPixelScaleTag (33550): the image is not georeferenced".into()))?;
    let tie = dec
        .get_tag_f64_vec(Tag::ModelTiepointTag)
        .map_err(|_| bad("no ModelTiepointTag (33922): the image is not georeferenced".into()))?;
    if scale.len() < 2 || tie.len() < 6 || !(scale[0] > 0.0 && scale[1] > 0.0) {
        return Err(bad("malformed pixel scale or tie point".into()));
    }
    let keys = dec
        .get_tag_u16_vec(Tag::GeoKeyDirectoryTag)
        .unwrap_or_default();
    let pixel_is_point = geokey(&keys, RASTER_TYPE) == Some(2);
    let epsg = geokeys_epsg(&keys);
    // GDAL_NODATA (42113) is ASCII text; one that is not a number would silently mark no
    // cell, so it is an error.
    let nodata: Option<f64> = match dec.get_tag(Tag::GdalNodata).ok() {
        None => None,
        Some(v) => {
            let text = v.into_string().map_err(|_| {
                bad(
                    "the GDAL_NODATA tag (42113) is not text: cannot tell which cells are holes"
                        .into(),
                )
            })?;
            let t = text.trim_matches(char::from(0)).trim();
            Some(t.parse::<f64>().map_err(|_| {
                bad(format!(
                    "the GDAL_NODATA tag (42113) is `{t}`, not a number: cannot tell which \
                     cells are holes"
                ))
            })?)
        }
    };
    for (what, v, r) in [
        (
            "pixel width (ModelPixelScaleTag)",
            scale[0],
            range::DEM_CELL,
        ),
        (
            "pixel height (ModelPixelScaleTag)",
            scale[1],
            range::DEM_CELL,
        ),
        ("tie point x (ModelTiepointTag)", tie[3], range::WORLD_XY),
        ("tie point y (ModelTiepointTag)", tie[4], range::WORLD_XY),
        (
            "east edge",
            tie[3] + f64::from(w) * scale[0],
            range::WORLD_XY,
        ),
        (
            "south edge",
            tie[4] - f64::from(h) * scale[1],
            range::WORLD_XY,
        ),
    ] {
        r.check(v).map_err(|m| bad(format!("{what}: {m}")))?;
    }
    let data: Vec<f64> = match dec
        .read_image()
        .map_err(|e| bad(format!("cannot decode the {w} × {h} image: {e}")))?
    {
        DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U64(v) => v.into_iter().map(|x| x as f64).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I64(v) => v.into_iter().map(|x| x as f64).collect(),
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        other => {
            return Err(bad(format!(
                "unsupported sample type {:?}",
                std::mem::discriminant(&other)
            )))
        }
    };
    let (w, h) = (w as usize, h as usize);
    if data.len() != w * h {
        return Err(bad(format!("{} samples for a {w} × {h} image", data.len())));
    }
    let half = if pixel_is_point { 0.0 } else { 0.5 };
    let (sx, sy) = (scale[0], scale[1]);
    let mut points = Vec::with_capacity(w * h);
    for r in 0..h {
        for c in 0..w {
            let z = data[r * w + c];
            if z.is_nan() || nodata == Some(z) {
                return Err(bad(format!(
                    "nodata at row {} column {}: the DEM has a hole; fill it before use",
                    r + 1,
                    c + 1
                )));
            }
            range::WORLD_Z
                .check(z)
                .map_err(|m| bad(format!("height at row {} column {}: {m}", r + 1, c + 1)))?;
            let x = tie[3] + (c as f64 + half - tie[0]) * sx;
            let y = tie[4] - (r as f64 + half - tie[1]) * sy;
            points.push([x, y, z]);
        }
    }
    Ok((points, epsg))
}
