//! The one Deflate rule of the outputs that Sylva compresses itself (the EXR's ZIP blocks and
//! the GeoTIFF's strips): a zlib stream (RFC 1950) at level 1, by `zlib-rs`. Each call
//! compresses one block, so callers run many at once on rayon's pool. The bytes depend only on
//! the input (zlib-rs chooses its SIMD routines at run time, and they find the same matches).

/// The zlib level: the fastest that still uses LZ77 matches (docs/BENCHMARKS.md, issue 17:
/// 4.6 times faster than level 4 for 14 % more bytes on a 1-spp EXR).
const LEVEL: i32 = 1;

thread_local! {
    /// Each thread's compressor, reset between streams: its state (window, hash chains) is
    /// allocated once per thread instead of once per block.
    static STREAM: std::cell::RefCell<Option<zlib_rs::Deflate>> =
        const { std::cell::RefCell::new(None) };
}

/// `data` as a zlib stream at level 1 (32 KiB window); the same bytes as
/// `zlib_rs::compress_slice` at that level.
///
/// # Errors
/// A message when zlib-rs fails (it does not for any input with this output size).
pub(crate) fn zlib(data: &[u8]) -> Result<Vec<u8>, String> {
    // Into spare capacity: zeroing a buffer that zlib-rs overwrites is wasted memory traffic.
    let mut out = Vec::with_capacity(zlib_rs::compress_bound(data.len()));
    STREAM.with_borrow_mut(|stream| {
        let deflate = stream.get_or_insert_with(|| zlib_rs::Deflate::new(LEVEL, true, 15));
        deflate.reset();
        match deflate.compress_uninit(
            data,
            out.spare_capacity_mut(),
            zlib_rs::DeflateFlush::Finish,
        ) {
            Ok(zlib_rs::Status::StreamEnd) => {}
            other => return Err(format!("deflate failed: {other:?}")),
        }
        let n = usize::try_from(deflate.total_out()).map_err(|e| e.to_string())?;
        // SAFETY: the stream wrote its `total_out` bytes (all of them since the reset) into the
        // start of the spare capacity, which holds them.
        unsafe { out.set_len(n) };
        Ok(())
    })?;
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

    #[test]
    fn a_reused_stream_gives_the_one_shot_bytes() {
        // The thread's compressor, reset between calls, gives compress_slice's stream each time.
        let inputs: Vec<Vec<u8>> = (0..4u32)
            .map(|k| {
                (0..(20_000 + 7_919 * k))
                    .map(|i| ((i * i + k) % 253) as u8)
                    .collect()
            })
            .collect();
        for data in inputs.iter().chain(inputs.iter().rev()) {
            let mut one_shot = vec![0u8; zlib_rs::compress_bound(data.len())];
            let (expected, code) = zlib_rs::compress_slice(
                &mut one_shot,
                data,
                zlib_rs::DeflateConfig::new(super::LEVEL),
            );
            assert_eq!(code, zlib_rs::ReturnCode::Ok);
            assert_eq!(super::zlib(data).unwrap(), expected);
        }
    }
}
