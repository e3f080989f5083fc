//! The GeoTIFF DEM reader as the experiment layer calls it (`Dem::read`: points, GeoKey CRS,
//! extent, lowest height), then the triangulation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_gen::terrain::{Dem, Terrain, MAX_DEM_CELLS};

fuzz_target!(|data: &[u8]| {
    let path = sylva_fuzz::scratch_file("dem_tiff", "tif", data);
    if let Ok(dem) = Dem::read(&path, MAX_DEM_CELLS) {
        let _ = (dem.extent(), dem.min_height(), dem.epsg);
        if let Ok(t) = Terrain::from_points(&dem.points, "fuzz") {
            let _ = t.mesh(0);
        }
    }
});
