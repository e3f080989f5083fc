//! The EXR files of the views: f32 scan-line images in one of OpenEXR's lossless compressions
//! ([`ExrCompression`], the experiment's `output: {exr_compression: ...}`), compressed block by
//! block on rayon's pool and written in increasing line order, so that the bytes do not depend
//! on the threads.
//!
//! The exr crate writes the header and the offset table, and compresses RLE and PIZ blocks.
//! ZIP blocks (ZIPS, ZIP) are compressed here: the crate's compressor is miniz_oxide at level 4
//! on a thread pool it creates for every file, and level 1 of zlib-rs ([`crate::deflate`]) is
//! 4.6 times faster for 14 % more bytes (docs/BENCHMARKS.md, issue 17). Before Deflate, a ZIP
//! block goes through OpenEXR's predictor (`ImfZip.cpp`): the bytes split into even and odd
//! halves, then each byte replaced by its difference to the previous one plus 128.

use ::exr::block::chunk::{Chunk, CompressedBlock, CompressedScanLineBlock};
use ::exr::block::writer::ChunksWriter;
use ::exr::block::{BlockIndex, UncompressedBlock};
use ::exr::meta::header::Header;
use ::exr::meta::{BlockDescription, Headers};
use ::exr::prelude::{
    AttributeValue, ChannelDescription, Compression, LayerAttributes, LineOrder, SampleType,
    SmallVec, Text, Vec2,
};
use rayon::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How the EXR files' pixels are compressed; every choice is lossless for f32. Names as
/// OpenEXR's (`exrheader` prints `ZIPS_COMPRESSION` and so on).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ExrCompression {
    /// Uncompressed: the fastest to write and read, about 2.6 times the bytes of ZIPS.
    None,
    /// Run-length encoding, one line per block (gains only on flat images).
    Rle,
    /// Deflate of one line per block (ZIP1): the default.
    #[default]
    Zips,
    /// Deflate of 16 lines per block (ZIP16): a few per cent smaller than ZIPS.
    Zip,
    /// Wavelet and Huffman coding of 32 lines per block (the exr crate's).
    Piz,
}

impl ExrCompression {
    /// Every choice, in the order of the docs.
    pub const ALL: [ExrCompression; 5] = [
        ExrCompression::None,
        ExrCompression::Rle,
        ExrCompression::Zips,
        ExrCompression::Zip,
        ExrCompression::Piz,
    ];

    /// The name in the experiment file and `run.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            ExrCompression::None => "none",
            ExrCompression::Rle => "rle",
            ExrCompression::Zips => "zips",
            ExrCompression::Zip => "zip",
            ExrCompression::Piz => "piz",
        }
    }

    /// The exr crate's name of it.
    fn to_exr(self) -> Compression {
        match self {
            ExrCompression::None => Compression::Uncompressed,
            ExrCompression::Rle => Compression::RLE,
            ExrCompression::Zips => Compression::ZIP1,
            ExrCompression::Zip => Compression::ZIP16,
            ExrCompression::Piz => Compression::PIZ,
        }
    }
}

/// One channel of an EXR file: its name and its pixels, row by row.
pub type ExrChannel<'a> = (&'a str, &'a [f32]);

/// Encodes a `width` × `height` image of `channels` (f32, stored in name order as OpenEXR
/// requires) as an EXR file in memory, compressed with `compression`, with at most one text
/// attribute `(name, value)` in the header (the exr crate keeps further attributes in a hash
/// map, whose order, and so the file's bytes, would vary from run to run).
///
/// # Errors
/// A message for no channels, a channel of the wrong size, repeated names, more than one
/// attribute, or an error of the exr crate.
pub fn encode_exr(
    width: u32,
    height: u32,
    channels: &[ExrChannel],
    attributes: &[(&str, &str)],
    compression: ExrCompression,
) -> Result<Vec<u8>, String> {
    if attributes.len() > 1 {
        return Err("an EXR gets at most one custom attribute (their order is not kept)".into());
    }
    let (w, h) = (width as usize, height as usize);
    if channels.is_empty() || channels.iter().any(|(_, v)| v.len() != w * h) {
        return Err(format!(
            "an EXR needs at least one channel of {width} × {height} pixels"
        ));
    }
    let mut sorted: Vec<ExrChannel> = channels.to_vec();
    sorted.sort_by(|a, b| a.0.cmp(b.0));
    if sorted.windows(2).any(|p| p[0].0 == p[1].0) {
        return Err("EXR channel names repeat".into());
    }
    let mut layer_attributes = LayerAttributes::default();
    for (name, value) in attributes {
        // EXR text is bytes; UTF-8 (a WKT's `°`) passes through unchanged.
        layer_attributes.other.insert(
            Text::from(*name),
            AttributeValue::Text(Text::from_slice_unchecked(value.as_bytes())),
        );
    }
    let descriptions = sorted
        .iter()
        .map(|(n, _)| ChannelDescription::named(*n, SampleType::F32))
        .collect();
    let header = Header::new(Text::from(""), (w, h), descriptions)
        .with_encoding(
            compression.to_exr(),
            BlockDescription::ScanLines,
            LineOrder::Increasing,
        )
        .with_attributes(layer_attributes);
    let headers: Headers = SmallVec::from_vec(vec![header]);
    let lines = compression.to_exr().scan_lines_per_block();
    let chunks: Vec<Chunk> = (0..h.div_ceil(lines))
        .into_par_iter()
        .map(|block| {
            let y0 = block * lines;
            let rows = y0..(y0 + lines).min(h);
            compress_block(&headers, &sorted, w, rows, compression)
        })
        .collect::<Result<_, String>>()?;
    // The file is its chunks, their offset table and the header: reserved at once, so that the
    // buffer is not copied as it grows.
    let chunk_bytes: usize = chunks.iter().map(chunk_len).sum();
    let mut buf = std::io::Cursor::new(Vec::with_capacity(chunk_bytes + 16 * chunks.len() + 65536));
    ::exr::block::write(&mut buf, headers, true, |_, writer| {
        for (index, chunk) in chunks.into_iter().enumerate() {
            writer.write_chunk(index, chunk)?;
        }
        Ok(())
    })
    .map_err(|e| e.to_string())?;
    Ok(buf.into_inner())
}

/// The size of a chunk's pixel data (what the file holds beside its few header bytes).
fn chunk_len(chunk: &Chunk) -> usize {
    match &chunk.compressed_block {
        CompressedBlock::ScanLine(b) => b.compressed_pixels_le.len(),
        CompressedBlock::Tile(b) => b.compressed_pixels_le.len(),
        CompressedBlock::DeepScanLine(b) => b.compressed_sample_data_le.len(),
        CompressedBlock::DeepTile(b) => b.compressed_sample_data_le.len(),
    }
}

/// The bytes of scan lines `rows` as an EXR block holds them: per line, per channel (in name
/// order), the line's samples; little-endian when `le`, else native-endian (the exr crate's
/// compressors take native-endian blocks).
fn block_bytes(
    channels: &[ExrChannel],
    width: usize,
    rows: std::ops::Range<usize>,
    le: bool,
) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(rows.len() * channels.len() * width * 4);
    for y in rows {
        for (_, values) in channels {
            for v in &values[y * width..(y + 1) * width] {
                bytes.extend_from_slice(&if le { v.to_le_bytes() } else { v.to_ne_bytes() });
            }
        }
    }
    bytes
}

/// OpenEXR's ZIP predictor, in place of `raw`'s order: even bytes, then odd bytes, each as
/// its difference to the previous plus 128 (mod 256).
fn zip_predict(raw: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(raw.len());
    let pairs = raw.chunks_exact(2);
    let last = pairs.remainder().first().copied();
    out.extend(pairs.clone().map(|p| p[0]));
    out.extend(last);
    out.extend(pairs.map(|p| p[1]));
    let mut previous = out.first().copied().unwrap_or(0);
    for b in out.iter_mut().skip(1) {
        let here = *b;
        *b = here.wrapping_sub(previous).wrapping_add(128);
        previous = here;
    }
    out
}

/// Scan lines `rows` compressed as one chunk of the file.
fn compress_block(
    headers: &[Header],
    channels: &[ExrChannel],
    width: usize,
    rows: std::ops::Range<usize>,
    compression: ExrCompression,
) -> Result<Chunk, String> {
    let y0 = rows.start;
    let height = rows.len();
    match compression {
        ExrCompression::Zips | ExrCompression::Zip => {
            let raw = block_bytes(channels, width, rows, true);
            let packed = crate::deflate::zlib(&zip_predict(&raw))?;
            // As OpenEXR: a block that does not shrink is stored as it is.
            let compressed_pixels_le = if packed.len() < raw.len() {
                packed
            } else {
                raw
            };
            Ok(Chunk {
                layer_index: 0,
                compressed_block: CompressedBlock::ScanLine(CompressedScanLineBlock {
                    y_coordinate: i32::try_from(y0).map_err(|e| e.to_string())?,
                    compressed_pixels_le,
                }),
            })
        }
        ExrCompression::None | ExrCompression::Rle | ExrCompression::Piz => UncompressedBlock {
            index: BlockIndex {
                layer: 0,
                pixel_position: Vec2(0, y0),
                pixel_size: Vec2(width, height),
                level: Vec2(0, 0),
            },
            data: block_bytes(channels, width, rows, false),
        }
        .compress_to_chunk(headers)
        .map_err(|e| e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_predictor_is_openexrs() {
        // ImfZip.cpp on [1, 2, 3, 4, 5]: reordered [1, 3, 5, 2, 4], then differences + 128.
        assert_eq!(zip_predict(&[1, 2, 3, 4, 5]), [1, 130, 130, 125, 130]);
        assert_eq!(zip_predict(&[]), Vec::<u8>::new());
        assert_eq!(zip_predict(&[7]), [7]);
    }

    /// A noisy `w` × `h` image of three channels, given out of name order.
    fn noise(w: u32, h: u32) -> Vec<(String, Vec<f32>)> {
        let mut x = 12345u32;
        let mut noise = || {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (x >> 8) as f32 / (1 << 24) as f32
        };
        ["red", "red.stderr", "nir"]
            .iter()
            .map(|n| (n.to_string(), (0..w * h).map(|_| noise()).collect()))
            .collect()
    }

    #[test]
    fn bytes_do_not_depend_on_the_threads() {
        let (w, h) = (300u32, 257u32);
        let owned = noise(w, h);
        let channels: Vec<ExrChannel> = owned
            .iter()
            .map(|(n, v)| (n.as_str(), v.as_slice()))
            .collect();
        let attr = [("sylva.georef", "{\"crs\": \"EPSG:32650\"}")];
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        for c in ExrCompression::ALL {
            let one = pool(1).install(|| encode_exr(w, h, &channels, &attr, c).unwrap());
            let many = pool(4).install(|| encode_exr(w, h, &channels, &attr, c).unwrap());
            assert!(one.len() > 100_000, "{c:?}: {}", one.len());
            assert!(one == many, "{c:?}: parallel EXR bytes differ");
        }
        assert!(encode_exr(w, h, &channels, &[attr[0], attr[0]], ExrCompression::Zips).is_err());
        let short = [("a", &channels[0].1[1..])];
        assert!(encode_exr(w, h, &short, &[], ExrCompression::Zips).is_err());
        let twice = [channels[0], channels[0]];
        assert!(encode_exr(w, h, &twice, &[], ExrCompression::Zips).is_err());
        assert!(encode_exr(w, h, &[], &[], ExrCompression::Zips).is_err());
    }

    #[test]
    fn names_are_openexrs() {
        for (c, name) in [
            (ExrCompression::None, "none"),
            (ExrCompression::Rle, "rle"),
            (ExrCompression::Zips, "zips"),
            (ExrCompression::Zip, "zip"),
            (ExrCompression::Piz, "piz"),
        ] {
            assert_eq!(c.as_str(), name);
            assert_eq!(serde_json::to_string(&c).unwrap(), format!("\"{name}\""));
        }
        assert_eq!(ExrCompression::default(), ExrCompression::Zips);
    }
}
