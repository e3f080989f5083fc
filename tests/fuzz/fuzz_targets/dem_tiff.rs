//! The GeoTIFF DEM reader, then the triangulation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_gen::terrain::{read_geotiff, Terrain};

fuzz_target!(|data: &[u8]| {
    let path = sylva_fuzz::scratch_file("dem_tiff", "tif", data);
    if let Ok(points) = read_geotiff(&path) {
        if let Ok(t) = Terrain::from_points(&points, "fuzz") {
            let _ = t.mesh(0);
        }
    }
});
