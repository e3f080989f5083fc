//! A sweep design read from a CSV table (`sweep: {design: {file: ...}}`) is the same sweep as
//! its points written inline under `combine: zip`: the same points, the same experiments and
//! the same table; and a bad table is reported with its file, line and column.

mod common;

use common::*;

/// Four points over a geometry key (LAI), an optics key and the sun, not in geometry order.
const DESIGN: &str = "\
# lai first, as in the inline block below
lai,leaf_nir,sun_zenith
2.5,0.4,20
1,0.5,40
2.5,0.55,30.5
1,0.45,1e1
";

fn design_sweep() -> String {
    format!(
        "{FOREST}sweep:
  design: {{file: design.csv}}
  parameters:
    lai: {{path: 'scene.objects[0].leaf_cloud.lai'}}
    leaf_nir: {{path: materials.leaf.optics.nir.reflectance}}
    sun_zenith: {{path: illumination.sun.zenith}}
"
    )
}

fn inline_sweep() -> String {
    format!(
        "{FOREST}sweep:
  combine: zip
  parameters:
    lai: {{path: 'scene.objects[0].leaf_cloud.lai', values: [2.5, 1, 2.5, 1]}}
    leaf_nir: {{path: materials.leaf.optics.nir.reflectance, values: [0.4, 0.5, 0.55, 0.45]}}
    sun_zenith: {{path: illumination.sun.zenith, values: [20, 40, 30.5, 1e1]}}
"
    )
}

#[test]
fn a_csv_design_is_the_same_sweep_as_its_points_written_inline() {
    let dir = tempfile::tempdir().expect("temp dir");
    write(dir.path(), "design.csv", DESIGN);
    let a = sweep(dir.path(), "design.yaml", &design_sweep());
    let b = sweep(dir.path(), "inline.yaml", &inline_sweep());
    assert_eq!(a.parameter_names(), ["lai", "leaf_nir", "sun_zenith"]);
    assert_eq!(a.len(), 4);
    assert_eq!(a.points, b.points);
    // Geometry (LAI) varies slowest, as for inline zips; otherwise the table's order.
    let lai: Vec<f64> = a.points.iter().map(|p| p.values[0]).collect();
    assert_eq!(lai, [1.0, 1.0, 2.5, 2.5]);
    assert_eq!(a.points[1].values, [1.0, 0.45, 10.0]);
    for k in 0..a.len() {
        assert_eq!(a.point_yaml(k), b.point_yaml(k), "point {k}");
    }
    let ta = run(&a, &dir.path().join("out-design"), None).table;
    let tb = run(&b, &dir.path().join("out-inline"), None).table;
    assert!(!ta.rows.is_empty());
    assert_eq!(ta.to_csv(), tb.to_csv());
}

#[test]
fn bad_design_tables_name_the_file_line_and_column() {
    let dir = tempfile::tempdir().expect("temp dir");
    write(
        dir.path(),
        "design.csv",
        "lai,leaf_nir,sun_zenit\n1,0.4,20\n2,0.5\n3,high,30\n",
    );
    let e = load_error(dir.path(), &design_sweep());
    for want in [
        "design.csv:1:14: sweep.design.file: column `sun_zenit` is not a parameter",
        "did you mean `sun_zenith`?",
        "design.csv:1:1: sweep.design.file: no column `sun_zenith`",
        "design.csv:3:1: sweep.design.file: 2 fields on this line, but the header has 3",
        "design.csv:4:3: sweep.design.file: column `leaf_nir`: `high` is not a finite number",
    ] {
        assert!(e.contains(want), "missing `{want}` in:\n{e}");
    }

    // A missing table, values beside a design and `combine: grid` are errors at their keys.
    std::fs::remove_file(dir.path().join("design.csv")).unwrap();
    let e = load_error(dir.path(), &design_sweep());
    assert!(
        e.contains("sweep.design.file: cannot read the design table"),
        "{e}"
    );
    let text = design_sweep().replace(
        "leaf_nir: {path: materials.leaf.optics.nir.reflectance}",
        "leaf_nir: {path: materials.leaf.optics.nir.reflectance, values: [0.4]}",
    );
    let e = load_error(dir.path(), &text);
    let line = line_of(&text, "values: [0.4]");
    assert!(
        e.contains(&format!(
            "bad.yaml:{line}:5: sweep.parameters.leaf_nir: with a `design` table"
        )),
        "{e}"
    );
    let text = design_sweep().replace("  design:", "  combine: grid\n  design:");
    let e = load_error(dir.path(), &text);
    assert!(
        e.contains("sweep.combine: a `design` table gives whole points"),
        "{e}"
    );
    // A path the experiment lacks is named as for inline parameters.
    let text = design_sweep().replace("illumination.sun.zenith", "illumination.sun.zenit");
    let e = load_error(dir.path(), &text);
    assert!(
        e.contains("`illumination.sun.zenit` is not in the experiment file"),
        "{e}"
    );
}
