//! The one Deflate rule of the outputs that Sylva compresses itself (the EXR's ZIP blocks and
//! the GeoTIFF's strips): a zlib stream (RFC 1950) at level 1, by `zlib-rs`. Each call
//! compresses one block, so callers run many at once on rayon's pool. The bytes depend only on
//! the input (zlib-rs chooses its SIMD routines at run time, and they find the same matches).

/// The zlib level: the fastest that still uses LZ77 matches (docs/BENCHMARKS.md, issue 17:
/// 4.6 times faster than level 4 for 14 % more bytes on a 1-spp EXR).
const LEVEL: i32 = 1;

/// `data` as a zlib stream at level 1.
///
/// # Errors
/// A message when zlib-rs fails (it does not for any input with this output size).
pub(crate) fn zlib(data: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = vec![0u8; zlib_rs::compress_bound(data.len())];
    let (written, code) =
        zlib_rs::compress_slice(&mut out, data, zlib_rs::DeflateConfig::new(LEVEL));
    if code != zlib_rs::ReturnCode::Ok {
        return Err(format!("deflate failed: {code:?}"));
    }
    let n = written.len();
    out.truncate(n);
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn streams_inflate_to_the_input() {
        let data: Vec<u8> = (0..100_000u32)
            .map(|i| (i.wrapping_mul(i) % 251) as u8)
            .collect();
        let z = super::zlib(&data).unwrap();
        assert!(z.len() < data.len() / 2, "{}", z.len());
        // zlib header: deflate, 32 KiB window, check bits.
        assert_eq!(z[0], 0x78);
        assert_eq!(u16::from_be_bytes([z[0], z[1]]) % 31, 0);
        let mut back = vec![0u8; data.len()];
        let (out, code) =
            zlib_rs::decompress_slice(&mut back, &z, zlib_rs::InflateConfig::default());
        assert_eq!(code, zlib_rs::ReturnCode::Ok);
        assert!(out == &data[..]);
        assert!(super::zlib(&[]).is_ok());
    }
}
