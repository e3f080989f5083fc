//! Table 1: run time of each backend on each scene of the performance sweep, stage by stage.

use std::path::Path;

use crate::error::Result;
use crate::io::write_atomic;

/// One row of the run-time table: one scene rendered by one backend on one device.
///
/// Times are wall-clock seconds; NaN means "not measured or not applicable" and is printed as
/// `–` in Markdown and as an empty field in CSV. `spp` 0 means unknown and is printed the same
/// way.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunTimeRow {
    /// Scene name, e.g. `trees-50k`.
    pub scene: String,
    /// Backend, e.g. `vulkan` or `cpu`.
    pub backend: String,
    /// Device name as the backend reports it, e.g. `NVIDIA H100 80GB HBM3` or the CPU model
    /// with its core count.
    pub device: String,
    /// Samples per pixel of the render (rows at different spp are not comparable; 0: unknown).
    pub spp: u32,
    /// Scene generation (s).
    pub generate_s: f64,
    /// Acceleration-structure build (s): BLAS/TLAS on Vulkan, BVH on the CPU.
    pub accel_build_s: f64,
    /// Rendering (s).
    pub render_s: f64,
    /// Writing the outputs (s).
    pub write_s: f64,
    /// The whole run (s); may exceed the sum of the stages (start-up, validation).
    pub total_s: f64,
}

const HEADER: [&str; 9] = [
    "Scene",
    "Backend",
    "Device",
    "spp",
    "Generate (s)",
    "AS build (s)",
    "Render (s)",
    "Write (s)",
    "Total (s)",
];

const CSV_HEADER: &str =
    "scene,backend,device,spp,generate_s,accel_build_s,render_s,write_s,total_s";

impl RunTimeRow {
    fn spp_text(&self, unknown: &str) -> String {
        if self.spp == 0 {
            unknown.to_string()
        } else {
            self.spp.to_string()
        }
    }

    fn times(&self) -> [f64; 5] {
        [
            self.generate_s,
            self.accel_build_s,
            self.render_s,
            self.write_s,
            self.total_s,
        ]
    }
}

/// The table as GitHub-flavoured Markdown: a header row, text columns left-aligned, spp and
/// times right-aligned, times with three decimals, `|` in text escaped, one line per row, each ending in `\n`.
pub fn runtime_markdown(rows: &[RunTimeRow]) -> String {
    let mut out = format!("| {} |\n", HEADER.join(" | "));
    out.push_str("|---|---|---|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        let mut cells: Vec<String> = [&r.scene, &r.backend, &r.device]
            .iter()
            .map(|s| md_escape(s))
            .collect();
        cells.push(r.spp_text("–"));
        cells.extend(r.times().iter().map(|&t| {
            if t.is_nan() {
                "–".to_string()
            } else {
                format!("{t:.3}")
            }
        }));
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}

/// The table as CSV (RFC 4180): header `scene,backend,device,spp,generate_s,accel_build_s,
/// render_s,write_s,total_s`, times at full precision (Rust's shortest round-trip form), NaN
/// (and spp 0) as an empty field, text quoted when it holds a comma, quote or line break; lines end in `\n`.
pub fn runtime_csv(rows: &[RunTimeRow]) -> String {
    let mut out = format!("{CSV_HEADER}\n");
    for r in rows {
        let mut cells: Vec<String> = [&r.scene, &r.backend, &r.device]
            .iter()
            .map(|s| csv_field(s))
            .collect();
        cells.push(r.spp_text(""));
        cells.extend(r.times().iter().map(|&t| {
            if t.is_nan() {
                String::new()
            } else {
                format!("{t}")
            }
        }));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// Writes [`runtime_markdown`] of `rows` to `path` atomically.
///
/// # Errors
/// [`crate::Error::Io`] naming the path when it cannot be written.
pub fn write_runtime_markdown(rows: &[RunTimeRow], path: &Path) -> Result<()> {
    write_atomic(path, runtime_markdown(rows).as_bytes())
}

/// Writes [`runtime_csv`] of `rows` to `path` atomically.
///
/// # Errors
/// [`crate::Error::Io`] naming the path when it cannot be written.
pub fn write_runtime_csv(rows: &[RunTimeRow], path: &Path) -> Result<()> {
    write_atomic(path, runtime_csv(rows).as_bytes())
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|").replace(['\n', '\r'], " ")
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<RunTimeRow> {
        vec![
            RunTimeRow {
                scene: "trees-50k".into(),
                backend: "vulkan".into(),
                device: "NVIDIA H100 80GB HBM3".into(),
                spp: 16,
                generate_s: 1.5,
                accel_build_s: 0.0421,
                render_s: 2.25,
                write_s: 0.1,
                total_s: 3.9,
            },
            RunTimeRow {
                scene: "trees-50k".into(),
                backend: "cpu".into(),
                device: "AMD EPYC 7B13, 2 cores | \"vm\"".into(),
                spp: 0,
                generate_s: 1.5,
                accel_build_s: f64::NAN,
                render_s: 812.0,
                write_s: 0.125,
                total_s: 815.75,
            },
        ]
    }

    #[test]
    fn markdown_exact() {
        assert_eq!(
            runtime_markdown(&rows()),
            "\
| Scene | Backend | Device | spp | Generate (s) | AS build (s) | Render (s) | Write (s) | Total (s) |
|---|---|---|---:|---:|---:|---:|---:|---:|
| trees-50k | vulkan | NVIDIA H100 80GB HBM3 | 16 | 1.500 | 0.042 | 2.250 | 0.100 | 3.900 |
| trees-50k | cpu | AMD EPYC 7B13, 2 cores \\| \"vm\" | – | 1.500 | – | 812.000 | 0.125 | 815.750 |
"
        );
    }

    #[test]
    fn csv_exact() {
        assert_eq!(
            runtime_csv(&rows()),
            "\
scene,backend,device,spp,generate_s,accel_build_s,render_s,write_s,total_s
trees-50k,vulkan,NVIDIA H100 80GB HBM3,16,1.5,0.0421,2.25,0.1,3.9
trees-50k,cpu,\"AMD EPYC 7B13, 2 cores | \"\"vm\"\"\",,1.5,,812,0.125,815.75
"
        );
    }

    #[test]
    fn empty_table_has_headers_only() {
        assert_eq!(runtime_csv(&[]), format!("{CSV_HEADER}\n"));
        assert_eq!(runtime_markdown(&[]).lines().count(), 2);
    }

    #[test]
    fn writers_write_the_strings() {
        let dir = tempfile::tempdir().unwrap();
        let (md, csv) = (
            dir.path().join("t/table1.md"),
            dir.path().join("t/table1.csv"),
        );
        write_runtime_markdown(&rows(), &md).unwrap();
        write_runtime_csv(&rows(), &csv).unwrap();
        assert_eq!(
            std::fs::read_to_string(md).unwrap(),
            runtime_markdown(&rows())
        );
        assert_eq!(std::fs::read_to_string(csv).unwrap(), runtime_csv(&rows()));
    }
}
