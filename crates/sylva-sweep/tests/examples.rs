//! Every sweep under scenes/sweeps/ and every sweep example of docs/SWEEPS.md loads, and the
//! forest LUT example is the file it claims to be.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The ```yaml blocks of a Markdown file.
fn yaml_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match &mut current {
            None if line.trim_start().starts_with("```yaml") => current = Some(String::new()),
            Some(_) if line.trim_start().starts_with("```") => {
                blocks.push(current.take().expect("open block"))
            }
            Some(body) => {
                body.push_str(line);
                body.push('\n');
            }
            None => {}
        }
    }
    blocks
}

#[test]
fn every_bundled_sweep_loads() {
    let dir = root().join("scenes/sweeps");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("scenes/sweeps").flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "yaml") {
            let s = sylva_sweep::load(&p).unwrap_or_else(|e| panic!("{e}"));
            assert!(s.len() > 1, "{}", p.display());
            n += 1;
        }
    }
    assert!(n >= 2);
    let lut = sylva_sweep::load(&dir.join("forest-lut.yaml")).expect("loads");
    assert_eq!(lut.len(), 27);
    assert_eq!(lut.parameter_names(), ["leaf_r_nir", "leaf_t_nir", "lai"]);
    // LAI varies slowest: 3 geometries in blocks of 9.
    let lai: Vec<f64> = lut.points.iter().map(|p| p.values[2]).collect();
    assert!(lai[..9].iter().all(|&v| v == 1.0) && lai[18..].iter().all(|&v| v == 5.0));
    let t: Vec<f64> = lut.points[..3].iter().map(|p| p.values[1]).collect();
    assert_eq!(t, [0.3, 0.35, 0.4]);
    // The oasis benchmark: 100 Latin-hypercube draws at each of 10 corn LAIs, LAI slowest.
    let oasis = sylva_sweep::load(&dir.join("oasis-lut.yaml")).expect("loads");
    assert_eq!(oasis.len(), 1000);
    assert_eq!(oasis.parameter_names()[0], "corn_lai");
    let lai: Vec<f64> = oasis.points.iter().map(|p| p.values[0]).collect();
    for (b, block) in lai.chunks(100).enumerate() {
        let want = [1.0, 1.3, 1.6, 1.9, 2.2, 2.5, 2.8, 3.1, 3.4, 3.7][b];
        assert!(block.iter().all(|&v| v == want), "block {b}");
    }
    // The same 100 draws at every LAI.
    assert_eq!(oasis.points[0].values[1..], oasis.points[900].values[1..]);
}

#[test]
fn the_sweep_examples_of_the_docs_load() {
    let doc = root().join("docs/SWEEPS.md");
    let text = std::fs::read_to_string(&doc).expect("docs/SWEEPS.md");
    let blocks = yaml_blocks(&text);
    assert!(blocks.len() >= 2);
    // The complete example, as if it were a file in scenes/sweeps (its relative output).
    let as_file = root().join("scenes/sweeps/doc-example.yaml");
    let full = sylva_sweep::from_str(&blocks[0], &as_file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(full.len(), 27);
    let bundled = sylva_sweep::load(&root().join("scenes/sweeps/forest-lut.yaml")).expect("ok");
    assert_eq!(full.points, bundled.points);
    assert_eq!(
        full.hash, bundled.hash,
        "the doc's example is scenes/sweeps/forest-lut.yaml"
    );
    // The random-draw example replaces the complete example's block.
    let base = &blocks[0][..blocks[0].find("sweep:\n").expect("a sweep block")];
    let lhs = format!("{base}{}", blocks[1]);
    let s = sylva_sweep::from_str(&lhs, &as_file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.len(), 200);
    assert_eq!(s.samples, Some(200));
}
