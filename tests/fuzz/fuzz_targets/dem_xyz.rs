//! The DEM reader for .xyz files, then the triangulation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_gen::terrain::{read_xyz, Terrain};

fuzz_target!(|data: &[u8]| {
    let path = sylva_fuzz::scratch_file("dem_xyz", "xyz", data);
    if let Ok(points) = read_xyz(&path) {
        if let Ok(t) = Terrain::from_points(&points, "fuzz") {
            let _ = t.mesh(0);
            let _ = t.height_at(0.5, 0.5);
        }
    }
});
