//! A coordinate reference system, as the experiment's `crs:` key names it.
//!
//! Sylva does no reprojection: the CRS says what the experiment's world coordinates mean, is
//! compared with the CRS of georeferenced inputs (a GeoTIFF DEM) and is written into the map
//! outputs (GeoTIFF, EXR attributes, `run.json`) so that GIS tools place them.

use std::fmt;

/// A coordinate reference system: an EPSG code or a WKT definition.
#[derive(Clone, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Crs {
    /// `EPSG:code`, e.g. `EPSG:32650` (WGS 84 / UTM zone 50N).
    Epsg(u32),
    /// A WKT (1 or 2) definition, kept as written (trimmed).
    Wkt(String),
}

/// WKT keywords a definition may start with (WKT 1 and WKT 2).
const WKT_KEYWORDS: [&str; 12] = [
    "PROJCS",
    "GEOGCS",
    "GEOCCS",
    "COMPD_CS",
    "LOCAL_CS",
    "PROJCRS",
    "PROJECTEDCRS",
    "GEOGCRS",
    "GEOGRAPHICCRS",
    "GEODCRS",
    "GEODETICCRS",
    "COMPOUNDCRS",
];

impl Crs {
    /// Parses `EPSG:NNNN` (case-insensitive, code 1..=999999) or a WKT definition.
    ///
    /// # Errors
    /// A message saying what was expected, for anything else.
    pub fn parse(text: &str) -> Result<Crs, String> {
        let t = text.trim();
        if let Some(code) = t
            .get(..5)
            .filter(|p| p.eq_ignore_ascii_case("EPSG:"))
            .map(|_| t[5..].trim())
        {
            return match code.parse::<u32>() {
                Ok(c) if (1..=999_999).contains(&c) => Ok(Crs::Epsg(c)),
                _ => Err(format!(
                    "`{t}` is not an EPSG code: expected `EPSG:` and a number such as `EPSG:32650`"
                )),
            };
        }
        let keyword: String = t
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect::<String>()
            .to_ascii_uppercase();
        let rest = t[keyword.len()..].trim_start();
        if WKT_KEYWORDS.contains(&keyword.as_str())
            && (rest.starts_with('[') || rest.starts_with('('))
            && (t.ends_with(']') || t.ends_with(')'))
        {
            if !brackets_balance(t) {
                return Err("the WKT's brackets do not balance".into());
            }
            return Ok(Crs::Wkt(t.to_string()));
        }
        Err(format!(
            "`{}` is not a coordinate reference system: give an EPSG code such as `EPSG:32650`, \
             or a WKT definition starting with PROJCS[, GEOGCS[, PROJCRS[ or GEOGCRS[",
            shorten(t)
        ))
    }

    /// The EPSG code, when the CRS is given by one.
    pub fn epsg(&self) -> Option<u32> {
        match self {
            Crs::Epsg(c) => Some(*c),
            Crs::Wkt(_) => None,
        }
    }
}

impl fmt::Display for Crs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Crs::Epsg(c) => write!(f, "EPSG:{c}"),
            Crs::Wkt(w) => f.write_str(w),
        }
    }
}

/// Whether `[`/`]` and `(`/`)` nest properly outside quoted strings.
fn brackets_balance(t: &str) -> bool {
    let mut stack = Vec::new();
    let mut quoted = false;
    for c in t.chars() {
        match c {
            '"' => quoted = !quoted,
            '[' | '(' if !quoted => stack.push(c),
            ']' | ')' if !quoted => {
                let open = if c == ']' { '[' } else { '(' };
                if stack.pop() != Some(open) {
                    return false;
                }
            }
            _ => {}
        }
    }
    stack.is_empty() && !quoted
}

/// At most 60 characters of `t`, for messages.
fn shorten(t: &str) -> String {
    if t.chars().count() <= 60 {
        t.to_string()
    } else {
        format!("{}…", t.chars().take(60).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epsg_codes_parse_in_any_case() {
        assert_eq!(Crs::parse("EPSG:32650"), Ok(Crs::Epsg(32650)));
        assert_eq!(Crs::parse(" epsg:4326 "), Ok(Crs::Epsg(4326)));
        assert_eq!(Crs::Epsg(32650).to_string(), "EPSG:32650");
    }

    #[test]
    fn wkt_is_kept_as_written() {
        let wkt = r#"PROJCS["WGS 84 / UTM zone 50N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],UNIT["metre",1]]"#;
        assert_eq!(Crs::parse(wkt), Ok(Crs::Wkt(wkt.to_string())));
        assert!(Crs::parse(r#"GEOGCRS["x",DATUM["y"]]"#).is_ok());
    }

    #[test]
    fn anything_else_is_refused_with_what_was_expected() {
        for bad in [
            "EPSG:",
            "EPSG:abc",
            "EPSG:0",
            "EPSG:12345678",
            "UTM 50N",
            "PROJCS[\"x\"",
            "PROJCS[\"x\"]]",
            "",
        ] {
            let e = Crs::parse(bad).expect_err(bad);
            assert!(e.contains("EPSG") || e.contains("brackets"), "{bad:?}: {e}");
        }
    }
}
