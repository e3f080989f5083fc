//! Quick-look PNG pictures: fixed scaling for reflective bands, a colour scale with a legend for
//! thermal bands.
//!
//! Reflective pictures map BRF to 8 bits as `255 · clamp(BRF / 0.5, 0, 1)^(1/2.2)` per channel
//! ([`REFLECTIVE_WHITE`]), so pictures of different runs compare by eye. Channels: `red`, `green`,
//! `blue` as true colour when all three bands exist; else true colour from the bands whose
//! responses hold 665, 560 and 490 nm ([`RGB_CENTRES_NM`]: a sensor's bands, such as
//! Sentinel-2's B4, B3, B2); else `nir`, `red`, `green` (or `red` again) as colour infrared when
//! `nir` and `red` exist; else the first reflective band in grey.
//! Thermal pictures map brightness temperature linearly onto the viridis colour scale over a
//! range given by the caller (the sensor's minimum and maximum over all its views), drawn with
//! its end values under the image. No-data pixels are magenta. Small images are enlarged by an
//! integer factor (nearest neighbour) to at least [`MIN_SIDE`] pixels.

use rayon::prelude::*;

/// BRF shown as full white in reflective pictures.
pub const REFLECTIVE_WHITE: f64 = 0.5;
/// Gamma of reflective pictures.
pub const GAMMA: f64 = 2.2;
/// Small images are enlarged until their longer side is at least this many pixels.
pub const MIN_SIDE: u32 = 256;
/// Colour of no-data pixels.
pub const NODATA_RGB: [u8; 3] = [255, 0, 255];

const MAX_SIDE: u32 = 4096;

use sylva_optics::spectrum::Response;

/// The wavelengths (nm) shown as red, green and blue when no bands are named so: the centres
/// of Sentinel-2's B4, B3 and B2.
pub const RGB_CENTRES_NM: [f64; 3] = [665.0, 560.0, 490.0];

/// Which bands go into the red, green and blue channels of a reflective picture, as indices into
/// `names` among the `reflective` ones (`responses[b]` is band b's spectral response, if it has
/// one); `None` when no band is reflective.
pub fn reflective_channels(
    names: &[&str],
    reflective: &[bool],
    responses: &[Option<Response>],
) -> Option<[usize; 3]> {
    let find = |n: &str| {
        names
            .iter()
            .zip(reflective)
            .position(|(m, &r)| r && *m == n)
    };
    if let (Some(r), Some(g), Some(b)) = (find("red"), find("green"), find("blue")) {
        return Some([r, g, b]);
    }
    // By wavelength: for each channel, the reflective band whose response's support holds its
    // wavelength, the one whose response-weighted centre is nearest (a panchromatic band holds
    // all three but is nearest to none).
    let placed: Vec<(usize, [f64; 2], f64)> = responses
        .iter()
        .enumerate()
        .filter(|(b, _)| reflective.get(*b).copied().unwrap_or(false))
        .filter_map(|(b, r)| r.as_ref().map(|r| (b, r.support_nm(), r.centre_um() * 1e3)))
        .collect();
    let nearest = |target: f64| {
        placed
            .iter()
            .filter(|(_, s, _)| s[0] <= target && target <= s[1])
            .min_by(|a, b| (a.2 - target).abs().total_cmp(&(b.2 - target).abs()))
            .map(|p| p.0)
    };
    let [r, g, b] = RGB_CENTRES_NM.map(nearest);
    if let (Some(r), Some(g), Some(b)) = (r, g, b) {
        return Some([r, g, b]);
    }
    if let (Some(n), Some(r)) = (find("nir"), find("red")) {
        return Some([n, r, find("green").unwrap_or(r)]);
    }
    let first = reflective.iter().position(|&r| r)?;
    Some([first; 3])
}

fn scale_factor(width: u32, height: u32) -> u32 {
    let side = width.max(height).max(1);
    let k = MIN_SIDE.div_ceil(side).max(1);
    k.min((MAX_SIDE / side).max(1))
}

/// The 8-bit value of BRF `v` (finite): `255 · clamp(v / 0.5, 0, 1)^(1/2.2)`, rounded.
fn brf_byte_by_power(v: f32) -> u8 {
    let x = (v as f64 / REFLECTIVE_WHITE)
        .clamp(0.0, 1.0)
        .powf(1.0 / GAMMA);
    (x * 255.0).round() as u8
}

/// The least BRF at which [`brf_byte_by_power`] reaches 1, 2, ..., 255: found once by
/// bisection over the f32 values of [0, white] (non-negative f32s order as their bits, and
/// the byte rises with the BRF), so that a pixel costs a binary search instead of a power.
fn brf_thresholds() -> &'static [f32; 255] {
    static THRESHOLDS: std::sync::OnceLock<[f32; 255]> = std::sync::OnceLock::new();
    THRESHOLDS.get_or_init(|| {
        let white = (REFLECTIVE_WHITE as f32).to_bits();
        let mut t = [0f32; 255];
        for (k, slot) in (1..=255u8).zip(t.iter_mut()) {
            let (mut lo, mut hi) = (0u32, white);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if brf_byte_by_power(f32::from_bits(mid)) >= k {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            *slot = f32::from_bits(lo);
        }
        t
    })
}

/// How many low bits of a BRF's f32 pattern [`brf_key_bytes`] drops: 256 keys an octave, finer
/// than the thresholds' spacing (about 2.2/255 of the BRF near white).
const BRF_KEY_SHIFT: u32 = 15;

/// Per key (a positive BRF's f32 bits shifted right by [`BRF_KEY_SHIFT`]) below white's, the
/// byte of the key's least value: a pixel starts there and passes at most a threshold or two.
fn brf_key_bytes() -> &'static [u8] {
    static BYTES: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BYTES.get_or_init(|| {
        let t = brf_thresholds();
        let keys = (REFLECTIVE_WHITE as f32).to_bits() >> BRF_KEY_SHIFT;
        (0..=keys)
            .map(|k| t.partition_point(|&th| th <= f32::from_bits(k << BRF_KEY_SHIFT)) as u8)
            .collect()
    })
}

/// [`brf_byte_by_power`] of `v` by its thresholds ([`brf_thresholds`]); `None` for no data.
fn brf_byte(v: f32) -> Option<u8> {
    if !v.is_finite() {
        return None;
    }
    let t = brf_thresholds();
    if v < t[0] {
        return Some(0);
    }
    if v >= t[254] {
        return Some(255);
    }
    // v is positive and below white here, so its key is in the table.
    let mut byte = brf_key_bytes()[(v.to_bits() >> BRF_KEY_SHIFT) as usize];
    while t[byte as usize] <= v {
        byte += 1;
    }
    Some(byte)
}

/// A reflective picture from per-pixel BRF of the red, green and blue channels (row-major, row 0
/// north); returns PNG bytes.
pub fn reflective_png(width: u32, height: u32, rgb: [&[f32]; 3]) -> Result<Vec<u8>, String> {
    let k = scale_factor(width, height);
    let (w, h) = (width * k, height * k);
    let mut img = vec![0u8; (w * h * 3) as usize];
    // Row by row on rayon's pool (the bytes as sequentially).
    img.par_chunks_mut((w * 3) as usize)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, out) in row.chunks_exact_mut(3).enumerate() {
                let p = ((y as u32 / k) * width + x as u32 / k) as usize;
                let px = match (
                    brf_byte(rgb[0][p]),
                    brf_byte(rgb[1][p]),
                    brf_byte(rgb[2][p]),
                ) {
                    (Some(r), Some(g), Some(b)) => [r, g, b],
                    _ => NODATA_RGB,
                };
                out.copy_from_slice(&px);
            }
        });
    encode(w, h, &img)
}

const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// The viridis colour of `t` in [0, 1] (clamped), by linear interpolation of 9 stops.
pub fn viridis(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    // x ≥ 0 and each channel's value lies in [0, 255]: truncation is the floor, and adding a
    // half before it rounds (libm's floor and round were most of a pixel's cost).
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let mut c = [0u8; 3];
    for (k, out) in c.iter_mut().enumerate() {
        let a = VIRIDIS[i][k] as f64;
        let b = VIRIDIS[i + 1][k] as f64;
        *out = (a + (b - a) * f + 0.5) as u8;
    }
    c
}

/// The range a thermal picture shows for valid values `bt`: their minimum and maximum, widened
/// to at least 1 K around their middle; `None` when no value is finite.
pub fn thermal_range<'a>(bt: impl IntoIterator<Item = &'a f32>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for &v in bt {
        if v.is_finite() {
            lo = lo.min(v as f64);
            hi = hi.max(v as f64);
        }
    }
    if !lo.is_finite() {
        return None;
    }
    if hi - lo < 1.0 {
        let mid = 0.5 * (lo + hi);
        lo = mid - 0.5;
        hi = mid + 0.5;
    }
    Some((lo, hi))
}

/// Height of the legend strip under a thermal picture (pixels).
pub const LEGEND_HEIGHT: u32 = 34;

/// A thermal picture of per-pixel brightness temperature `bt` (K) on the viridis scale from
/// `range.0` to `range.1`, with a legend strip (colour bar and its end values) underneath;
/// returns PNG bytes.
pub fn thermal_png(
    width: u32,
    height: u32,
    bt: &[f32],
    range: (f64, f64),
) -> Result<Vec<u8>, String> {
    let k = scale_factor(width, height);
    let w = (width * k).max(160);
    let (iw, ih) = (width * k, height * k);
    let h = ih + LEGEND_HEIGHT;
    let bg = [24u8, 24, 24];
    let mut img: Vec<u8> = std::iter::repeat_n(bg, (w * h) as usize)
        .flatten()
        .collect();
    let span = (range.1 - range.0).max(1e-12);
    let put = |img: &mut Vec<u8>, x: u32, y: u32, c: [u8; 3]| {
        let o = ((y * w + x) * 3) as usize;
        img[o..o + 3].copy_from_slice(&c);
    };
    img[..(w * ih * 3) as usize]
        .par_chunks_mut((w * 3) as usize)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, out) in row.chunks_exact_mut(3).take(iw as usize).enumerate() {
                let v = bt[((y as u32 / k) * width + x as u32 / k) as usize];
                let c = if v.is_finite() {
                    viridis((v as f64 - range.0) / span)
                } else {
                    NODATA_RGB
                };
                out.copy_from_slice(&c);
            }
        });
    // Colour bar.
    let (x0, x1) = (4, w - 4);
    for y in ih + 4..ih + 14 {
        for x in x0..x1 {
            put(
                &mut img,
                x,
                y,
                viridis((x - x0) as f64 / (x1 - x0 - 1) as f64),
            );
        }
    }
    // End values.
    let lo = format!("{:.2}K", range.0);
    let hi = format!("{:.2}K", range.1);
    let ty = ih + 19;
    draw_text(&mut img, w, x0, ty, &lo);
    let hi_w = text_width(&hi);
    draw_text(&mut img, w, x1.saturating_sub(hi_w), ty, &hi);
    encode(w, h, &img)
}

const GLYPH_SCALE: u32 = 2;

fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b001, 0b001, 0b001],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        'K' => [0b101, 0b101, 0b110, 0b101, 0b101],
        _ => [0; 5],
    }
}

fn text_width(s: &str) -> u32 {
    s.chars().count() as u32 * 4 * GLYPH_SCALE
}

fn draw_text(img: &mut [u8], w: u32, x0: u32, y0: u32, s: &str) {
    for (i, c) in s.chars().enumerate() {
        let g = glyph(c);
        let cx = x0 + i as u32 * 4 * GLYPH_SCALE;
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3u32 {
                if bits & (0b100 >> col) == 0 {
                    continue;
                }
                for dy in 0..GLYPH_SCALE {
                    for dx in 0..GLYPH_SCALE {
                        let x = cx + col * GLYPH_SCALE + dx;
                        let y = y0 + row as u32 * GLYPH_SCALE + dy;
                        if x < w {
                            let o = ((y * w + x) * 3) as usize;
                            if o + 3 <= img.len() {
                                img[o..o + 3].copy_from_slice(&[235, 235, 235]);
                            }
                        }
                    }
                }
            }
        }
    }
}

fn encode(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().expect("png header");
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).expect("png frame");
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    #[test]
    fn reflective_scaling_is_fixed_and_nodata_is_magenta() {
        let v = [0.0f32, 0.5, 0.125, f32::NAN];
        let bytes = reflective_png(2, 2, [&v, &v, &v]).expect("encode");
        let (w, h, px) = decode(&bytes);
        assert_eq!((w, h), (256, 256));
        assert_eq!(&px[0..3], &[0, 0, 0]);
        let at = |x: u32, y: u32| {
            let o = ((y * w + x) * 3) as usize;
            [px[o], px[o + 1], px[o + 2]]
        };
        assert_eq!(at(200, 0), [255, 255, 255]);
        // 0.125 / 0.5 = 0.25; 0.25^(1/2.2) · 255 = 136.
        assert_eq!(at(0, 200), [136, 136, 136]);
        assert_eq!(at(200, 200), NODATA_RGB);
    }

    #[test]
    fn brf_bytes_by_thresholds_equal_the_power_law() {
        // A mismatch could only sit beside a threshold (where the power's last bit decides the
        // rounding): every f32 within 256 steps of each, then a sweep over the whole range.
        let t = brf_thresholds();
        assert!(t.windows(2).all(|w| w[0] < w[1]), "thresholds rise");
        let check = |v: f32| {
            assert_eq!(
                brf_byte(v),
                Some(brf_byte_by_power(v)),
                "v = {v:e} ({:#x})",
                v.to_bits()
            );
        };
        for &th in t {
            let b = th.to_bits();
            for bits in b.saturating_sub(256)..=b + 256 {
                check(f32::from_bits(bits));
            }
        }
        for bits in (0..=0.6f32.to_bits()).step_by(257) {
            check(f32::from_bits(bits));
        }
        for v in [
            -1.0,
            -0.0,
            0.0,
            0.5,
            0.5000001,
            1.0,
            1e30,
            f32::MAX,
            -f32::MAX,
        ] {
            check(v);
        }
        assert_eq!(brf_byte(f32::NAN), None);
        assert_eq!(brf_byte(f32::INFINITY), None);
        assert_eq!(brf_byte(0.5), Some(255));
        assert_eq!(brf_byte(0.0), Some(0));
    }

    #[test]
    fn channel_choice_follows_band_names() {
        let none = [None, None, None];
        assert_eq!(
            reflective_channels(&["red", "nir", "tir"], &[true, true, false], &none),
            Some([1, 0, 0])
        );
        assert_eq!(
            reflective_channels(&["blue", "green", "red"], &[true; 3], &none),
            Some([2, 1, 0])
        );
        assert_eq!(reflective_channels(&["b1"], &[true], &none), Some([0; 3]));
        assert_eq!(reflective_channels(&["tir"], &[false], &none), None);
    }

    /// A bundled sensor's band names and responses.
    fn sensor_bands(name: &str) -> (Vec<&'static str>, Vec<Option<Response>>) {
        let bands = sylva_optics::srf::sensor(name).expect("bundled");
        let names = bands.iter().map(|(n, _)| n.as_str()).collect();
        let responses = bands
            .iter()
            .map(|(_, s)| Some(Response::Table(s.clone())))
            .collect();
        (names, responses)
    }

    fn boxed(nm: [f64; 2]) -> Option<Response> {
        Some(Response::Box {
            range_um: [nm[0] / 1e3, nm[1] / 1e3],
        })
    }

    #[test]
    fn sensor_bands_make_true_colour_by_wavelength() {
        // All 13 Sentinel-2A bands: B4, B3, B2 (indices 3, 2, 1), whatever their names.
        let (names, responses) = sensor_bands("sentinel-2a-msi");
        let rgb = reflective_channels(&names, &[true; 13], &responses).unwrap();
        assert_eq!(rgb.map(|i| names[i]), ["B4", "B3", "B2"]);
        // Landsat 9 OLI-2 with its panchromatic B8 (503–676 nm holds all three wavelengths):
        // the nearest centres win, B4, B3, B2.
        let (names, responses) = sensor_bands("landsat-9-oli");
        let rgb = reflective_channels(&names, &[true; 9], &responses).unwrap();
        assert_eq!(rgb.map(|i| names[i]), ["B4", "B3", "B2"]);
        // Box bands named otherwise, out of order; a thermal band is never a channel.
        let names = ["g", "tir", "r", "b"];
        let responses = [
            boxed([540.0, 580.0]),
            boxed([600.0, 700.0]),
            boxed([640.0, 690.0]),
            boxed([450.0, 520.0]),
        ];
        assert_eq!(
            reflective_channels(&names, &[true, false, true, true], &responses),
            Some([2, 0, 3])
        );
        // A band that misses a wavelength leaves the choice to the names (here grey).
        let responses = [
            boxed([540.0, 580.0]),
            None,
            boxed([640.0, 690.0]),
            boxed([400.0, 450.0]),
        ];
        assert_eq!(
            reflective_channels(&names, &[true, false, true, true], &responses),
            Some([0; 3])
        );
        // Names still come first.
        let names = ["red", "green", "blue"];
        let swapped = [
            boxed([450.0, 520.0]),
            boxed([540.0, 580.0]),
            boxed([640.0, 690.0]),
        ];
        assert_eq!(
            reflective_channels(&names, &[true; 3], &swapped),
            Some([0, 1, 2])
        );
    }

    #[test]
    fn thermal_picture_has_a_legend_and_the_scale_ends() {
        let bt = [290.0f32, 300.0, f32::NAN, 295.0];
        let range = thermal_range(&bt).expect("finite values");
        assert_eq!(range, (290.0, 300.0));
        let (w, h, px) = decode(&thermal_png(2, 2, &bt, range).expect("encode"));
        assert_eq!((w, h), (256, 256 + LEGEND_HEIGHT));
        assert_eq!(&px[0..3], &viridis(0.0));
        let o = (255 * 3) as usize;
        assert_eq!(&px[o..o + 3], &viridis(1.0));
        assert_eq!(thermal_range(&[300.0f32, 300.0]), Some((299.5, 300.5)));
        assert_eq!(thermal_range(&[f32::NAN]), None);
    }
}
