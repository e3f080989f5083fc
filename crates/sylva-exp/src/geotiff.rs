//! The GeoTIFF of an orthographic view (EXPERIMENTS.md, "Outputs"): float32, one band per
//! entry (GDAL reads the pixel-interleaved samples as bands), Deflate compressed, with the
//! band descriptions, units and wavelength ranges in GDAL's metadata tag, NaN as no-data, the
//! footprint's geotransform and the experiment's CRS in GeoKeys.
//!
//! How the CRS is said (checked by reading the files back with `gdalinfo`):
//! - an EPSG code of a geographic 2D CRS (a table generated from PROJ's database):
//!   GTModelType geographic and GeographicTypeGeoKey;
//! - another EPSG code below 32767 that is not geocentric, 3D, vertical or compound:
//!   GTModelType projected and ProjectedCSTypeGeoKey;
//! - a WKT of at most [`CITATION_MAX_WKT`] bytes: a user-defined GTModelType and the WKT in
//!   PCSCitationGeoKey after `ESRI PE String = `, which GDAL reads as the CRS;
//! - anything else (a longer WKT, a geocentric, 3D, vertical or compound EPSG CRS, a code over
//!   32766): no CRS GeoKey and GDAL's sidecar `FILE.tif.aux.xml` with the CRS in `<SRS>`.

use crate::epsg_codes::{EPSG_GEOGRAPHIC_2D, EPSG_NOT_2D};
use crate::georef::MapGrid;
use rayon::prelude::*;
use std::borrow::Cow;
use std::io::Cursor;
use sylva_scene::Crs;
use tiff::encoder::{Rational, TiffEncoder, TiffValue};
use tiff::tags::{
    CompressionMethod, ExtraSamples, PhotometricInterpretation, ResolutionUnit, SampleFormat, Tag,
    Type,
};

/// The longest WKT (bytes) written into PCSCitationGeoKey: GDAL reads that key into a
/// 2400-byte buffer that also holds the `ESRI PE String = ` prefix.
pub const CITATION_MAX_WKT: usize = 2382;

/// The prefix under which GDAL reads a WKT from PCSCitationGeoKey.
const PE_PREFIX: &str = "ESRI PE String = ";

/// GDAL's metadata tag (XML).
const GDAL_METADATA: u16 = 42112;

/// One band of a GeoTIFF.
#[derive(Clone, Copy, Debug)]
pub struct GeoBand<'a> {
    /// Its description (GDAL's band description): the EXR channel's name.
    pub name: &'a str,
    /// Its unit (GDAL's unit type): `1` for BRF, `K` for brightness temperature.
    pub unit: &'a str,
    /// The spectral band's wavelength range (µm), where it has one.
    pub wavelength_um: Option<[f64; 2]>,
    /// The pixels, row 0 north, NaN for no data.
    pub values: &'a [f32],
}

/// An encoded GeoTIFF.
#[derive(Clone, Debug, PartialEq)]
pub struct EncodedGeoTiff {
    /// The `.tif` file.
    pub tif: Vec<u8>,
    /// GDAL's sidecar (`.tif.aux.xml`), for a CRS that the GeoKeys cannot say.
    pub aux_xml: Option<Vec<u8>>,
}

/// How a CRS goes into the file.
#[derive(Clone, Debug, PartialEq, Eq)]
enum CrsKeys<'a> {
    None,
    Geographic(u16),
    Projected(u16),
    Citation(&'a str),
    Sidecar(String),
}

fn crs_keys(crs: Option<&Crs>) -> CrsKeys<'_> {
    match crs {
        None => CrsKeys::None,
        Some(Crs::Epsg(code)) => {
            let short = u16::try_from(*code).ok().filter(|&c| c < 32767);
            match short {
                Some(c) if EPSG_GEOGRAPHIC_2D.binary_search(code).is_ok() => CrsKeys::Geographic(c),
                Some(c) if EPSG_NOT_2D.binary_search(code).is_err() => CrsKeys::Projected(c),
                _ => CrsKeys::Sidecar(format!("EPSG:{code}")),
            }
        }
        Some(Crs::Wkt(w)) if w.len() <= CITATION_MAX_WKT => CrsKeys::Citation(w),
        Some(Crs::Wkt(w)) => CrsKeys::Sidecar(w.clone()),
    }
}

/// An ASCII-typed TIFF value holding any bytes but NUL (a WKT may hold UTF-8, e.g. `°`).
struct Text<'a>(&'a [u8]);

impl TiffValue for Text<'_> {
    const BYTE_LEN: u8 = 1;
    const FIELD_TYPE: Type = Type::ASCII;
    fn count(&self) -> usize {
        self.0.len() + 1
    }
    fn data(&self) -> Cow<'_, [u8]> {
        Cow::Owned([self.0, &[0]].concat())
    }
}

/// `s` with XML's special characters escaped.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// GDAL's metadata XML: per band its description, unit and wavelength range.
fn gdal_metadata(bands: &[GeoBand]) -> String {
    let mut x = String::from("<GDALMetadata>\n");
    for (i, b) in bands.iter().enumerate() {
        let item = |name: &str, role: Option<&str>, value: &str| {
            let role = role.map(|r| format!(" role=\"{r}\"")).unwrap_or_default();
            format!(
                "  <Item name=\"{name}\" sample=\"{i}\"{role}>{}</Item>\n",
                xml_escape(value)
            )
        };
        x.push_str(&item("DESCRIPTION", Some("description"), b.name));
        x.push_str(&item("UNITTYPE", Some("unittype"), b.unit));
        if let Some([lo, hi]) = b.wavelength_um {
            x.push_str(&item("WAVELENGTH_MIN_UM", None, &lo.to_string()));
            x.push_str(&item("WAVELENGTH_MAX_UM", None, &hi.to_string()));
        }
    }
    x.push_str("</GDALMetadata>");
    x
}

/// Bytes of pixel data per strip, about: small enough that a map's strips keep many threads
/// busy, large enough that Deflate finds its matches.
const STRIP_BYTES: usize = 256 * 1024;

/// Rows per strip of a `width`-pixel image of `bands` f32 samples per pixel.
fn strip_rows(width: usize, bands: usize) -> usize {
    STRIP_BYTES.div_ceil(width * bands * 4).max(1)
}

/// The image's strips, Deflate compressed ([`crate::deflate`]) on rayon's pool, in order: rows
/// of pixels, each pixel its bands' samples (native-endian, as the file's byte order).
fn compressed_strips(
    width: usize,
    height: usize,
    bands: &[GeoBand],
) -> Result<Vec<Vec<u8>>, String> {
    let rows = strip_rows(width, bands.len());
    (0..height.div_ceil(rows))
        .into_par_iter()
        .map(|s| {
            let pixels = s * rows * width..((s + 1) * rows).min(height) * width;
            let mut raw = Vec::with_capacity(pixels.len() * bands.len() * 4);
            for p in pixels {
                for b in bands {
                    raw.extend_from_slice(&b.values[p].to_ne_bytes());
                }
            }
            crate::deflate::zlib(&raw)
        })
        .collect()
}

/// Encodes `bands` (each `grid.width` × `grid.height` pixels) as a GeoTIFF of `grid` in `crs`.
///
/// # Errors
/// No bands, bands of the wrong size, or an error of the TIFF encoder, as a message.
pub fn encode_geotiff(
    grid: &MapGrid,
    crs: Option<&Crs>,
    bands: &[GeoBand],
) -> Result<EncodedGeoTiff, String> {
    let n = grid.width as usize * grid.height as usize;
    if bands.is_empty() || bands.iter().any(|b| b.values.len() != n) {
        return Err(format!(
            "a GeoTIFF needs at least one band of {} × {} pixels",
            grid.width, grid.height
        ));
    }
    let keys = crs_keys(crs);
    // GeoKeyDirectory: header (version 1.1.0, key count), then (id, location, count, value)
    // sorted by id.
    let mut dir: Vec<[u16; 4]> = Vec::new();
    let mut ascii = String::new();
    match &keys {
        CrsKeys::Geographic(_) => dir.push([1024, 0, 1, 2]),
        CrsKeys::Projected(_) => dir.push([1024, 0, 1, 1]),
        CrsKeys::Citation(_) => dir.push([1024, 0, 1, 32767]),
        CrsKeys::None | CrsKeys::Sidecar(_) => {}
    }
    // GTRasterTypeGeoKey: PixelIsArea (the geotransform gives pixel corners).
    dir.push([1025, 0, 1, 1]);
    match &keys {
        CrsKeys::Geographic(c) => dir.push([2048, 0, 1, *c]),
        CrsKeys::Projected(c) => dir.push([3072, 0, 1, *c]),
        CrsKeys::Citation(w) => {
            ascii = format!("{PE_PREFIX}{w}|");
            let count = u16::try_from(ascii.len()).map_err(|e| e.to_string())?;
            dir.push([3073, 34737, count, 0]);
        }
        CrsKeys::None | CrsKeys::Sidecar(_) => {}
    }
    let mut geokeys = vec![1u16, 1, 0, dir.len() as u16];
    geokeys.extend(dir.iter().flatten());
    let [pw, ph] = grid.pixel_size();
    let gt = grid.geotransform();

    let strips = compressed_strips(grid.width as usize, grid.height as usize, bands)?;
    let tiff_err = |e: tiff::TiffError| e.to_string();
    let mut buf = Cursor::new(Vec::new());
    {
        let mut enc = TiffEncoder::new(&mut buf).map_err(tiff_err)?;
        let mut dir = enc.image_directory().map_err(tiff_err)?;
        let mut offsets = Vec::with_capacity(strips.len());
        let mut counts = Vec::with_capacity(strips.len());
        for strip in &strips {
            let at = dir.write_data(&strip[..]).map_err(tiff_err)?;
            offsets.push(u32::try_from(at).map_err(|e| e.to_string())?);
            counts.push(u32::try_from(strip.len()).map_err(|e| e.to_string())?);
        }
        let samples = u16::try_from(bands.len()).map_err(|e| e.to_string())?;
        dir.write_tag(Tag::ImageWidth, grid.width)
            .map_err(tiff_err)?;
        dir.write_tag(Tag::ImageLength, grid.height)
            .map_err(tiff_err)?;
        dir.write_tag(Tag::BitsPerSample, &vec![32u16; bands.len()][..])
            .map_err(tiff_err)?;
        dir.write_tag(Tag::Compression, CompressionMethod::Deflate.to_u16())
            .map_err(tiff_err)?;
        dir.write_tag(
            Tag::PhotometricInterpretation,
            PhotometricInterpretation::BlackIsZero.to_u16(),
        )
        .map_err(tiff_err)?;
        dir.write_tag(Tag::StripOffsets, &offsets[..])
            .map_err(tiff_err)?;
        dir.write_tag(Tag::SamplesPerPixel, samples)
            .map_err(tiff_err)?;
        dir.write_tag(
            Tag::RowsPerStrip,
            strip_rows(grid.width as usize, bands.len()) as u32,
        )
        .map_err(tiff_err)?;
        dir.write_tag(Tag::StripByteCounts, &counts[..])
            .map_err(tiff_err)?;
        dir.write_tag(Tag::XResolution, Rational { n: 1, d: 1 })
            .map_err(tiff_err)?;
        dir.write_tag(Tag::YResolution, Rational { n: 1, d: 1 })
            .map_err(tiff_err)?;
        dir.write_tag(Tag::ResolutionUnit, ResolutionUnit::None.to_u16())
            .map_err(tiff_err)?;
        if bands.len() > 1 {
            let extra = vec![ExtraSamples::Unspecified.to_u16(); bands.len() - 1];
            dir.write_tag(Tag::ExtraSamples, &extra[..])
                .map_err(tiff_err)?;
        }
        dir.write_tag(
            Tag::SampleFormat,
            &vec![SampleFormat::IEEEFP.to_u16(); bands.len()][..],
        )
        .map_err(tiff_err)?;
        dir.write_tag(Tag::ModelPixelScaleTag, &[pw, ph, 0.0][..])
            .map_err(tiff_err)?;
        dir.write_tag(
            Tag::ModelTiepointTag,
            &[0.0, 0.0, 0.0, gt[0], gt[3], 0.0][..],
        )
        .map_err(tiff_err)?;
        dir.write_tag(Tag::GeoKeyDirectoryTag, &geokeys[..])
            .map_err(tiff_err)?;
        if !ascii.is_empty() {
            dir.write_tag(Tag::GeoAsciiParamsTag, Text(ascii.as_bytes()))
                .map_err(tiff_err)?;
        }
        dir.write_tag(Tag::Unknown(GDAL_METADATA), &*gdal_metadata(bands))
            .map_err(tiff_err)?;
        dir.write_tag(Tag::GdalNodata, "nan").map_err(tiff_err)?;
        dir.finish().map_err(tiff_err)?;
    }
    let aux_xml = match keys {
        CrsKeys::Sidecar(srs) => Some(
            format!(
                "<PAMDataset>\n  <SRS>{}</SRS>\n</PAMDataset>\n",
                xml_escape(&srs)
            )
            .into_bytes(),
        ),
        _ => None,
    };
    Ok(EncodedGeoTiff {
        tif: buf.into_inner(),
        aux_xml,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epsg_codes_are_keyed_by_their_kind() {
        assert_eq!(crs_keys(Some(&Crs::Epsg(4326))), CrsKeys::Geographic(4326));
        assert_eq!(crs_keys(Some(&Crs::Epsg(32650))), CrsKeys::Projected(32650));
        // Projected codes inside 4000..5000 stay projected; geographic ones outside it are
        // geographic.
        assert_eq!(crs_keys(Some(&Crs::Epsg(4026))), CrsKeys::Projected(4026));
        assert_eq!(crs_keys(Some(&Crs::Epsg(7844))), CrsKeys::Geographic(7844));
        // WGS 84 geocentric, WGS 84 3D and a code over 65535 need the sidecar.
        for c in [4978, 4979, 900_913] {
            assert_eq!(
                crs_keys(Some(&Crs::Epsg(c))),
                CrsKeys::Sidecar(format!("EPSG:{c}"))
            );
        }
        assert!(EPSG_GEOGRAPHIC_2D.windows(2).all(|w| w[0] < w[1]));
        assert!(EPSG_NOT_2D.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn long_wkt_goes_to_the_sidecar() {
        let short = Crs::Wkt("GEOGCS[\"x\"]".into());
        assert_eq!(crs_keys(Some(&short)), CrsKeys::Citation("GEOGCS[\"x\"]"));
        let long = format!("GEOGCS[\"{}\"]", "x".repeat(CITATION_MAX_WKT));
        assert_eq!(
            crs_keys(Some(&Crs::Wkt(long.clone()))),
            CrsKeys::Sidecar(long)
        );
    }

    #[test]
    fn metadata_names_every_band_and_escapes() {
        let v = [0.0f32; 4];
        let bands = [
            GeoBand {
                name: "red",
                unit: "1",
                wavelength_um: Some([0.6, 0.7]),
                values: &v,
            },
            GeoBand {
                name: "a<b",
                unit: "K",
                wavelength_um: None,
                values: &v,
            },
        ];
        let x = gdal_metadata(&bands);
        assert!(x.contains(r#"<Item name="DESCRIPTION" sample="0" role="description">red</Item>"#));
        assert!(x.contains(r#"<Item name="WAVELENGTH_MAX_UM" sample="0">0.7</Item>"#));
        assert!(x.contains(r#"<Item name="UNITTYPE" sample="1" role="unittype">K</Item>"#));
        assert!(x.contains("a&lt;b"));
    }
}
