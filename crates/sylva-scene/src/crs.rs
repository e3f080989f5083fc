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

    /// The EPSG code the CRS is known by: its code, or for a WKT the top-level
    /// `AUTHORITY["EPSG","N"]` (WKT 1) or `ID["EPSG",N]` (WKT 2) that identifies the whole
    /// definition (not those of its datum or units); `None` for a WKT without one.
    pub fn authority_epsg(&self) -> Option<u32> {
        match self {
            Crs::Epsg(c) => Some(*c),
            Crs::Wkt(w) => top_level_epsg(w),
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

/// The code of a `AUTHORITY["EPSG", "N"]` or `ID["EPSG", N]` element directly inside the outer
/// brackets of WKT `t`.
fn top_level_epsg(t: &str) -> Option<u32> {
    let mut depth = 0usize;
    let mut quoted = false;
    let mut word_start = None;
    let mut found = None;
    for (i, c) in t.char_indices() {
        match c {
            '"' => quoted = !quoted,
            _ if quoted => {}
            '[' | '(' => {
                if depth == 1 {
                    let word = word_start.map_or("", |s| t[s..i].trim());
                    if word.eq_ignore_ascii_case("AUTHORITY") || word.eq_ignore_ascii_case("ID") {
                        let body = &t[i + 1..];
                        let end = body.find([']', ')'])?;
                        let mut parts = body[..end].split(',').map(|p| p.trim().trim_matches('"'));
                        if parts.next().is_some_and(|a| a.eq_ignore_ascii_case("EPSG")) {
                            found = parts.next().and_then(|n| n.trim().parse().ok());
                        }
                    }
                }
                depth += 1;
                word_start = None;
            }
            ']' | ')' => {
                depth = depth.saturating_sub(1);
                word_start = None;
            }
            ',' => word_start = Some(i + 1),
            _ if word_start.is_none() && !c.is_whitespace() => word_start = Some(i),
            _ => {}
        }
    }
    found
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
    fn a_wkt_is_known_by_its_top_level_authority_only() {
        let wkt1 = r#"PROJCS["WGS 84 / UTM zone 50N",GEOGCS["WGS 84",AUTHORITY["EPSG","4326"]],UNIT["metre",1,AUTHORITY["EPSG","9001"]],AUTHORITY["EPSG","32650"]]"#;
        assert_eq!(Crs::parse(wkt1).unwrap().authority_epsg(), Some(32650));
        let wkt2 = r#"PROJCRS["WGS 84 / UTM zone 50N", BASEGEOGCRS["WGS 84", ID["EPSG",4326]], ID["EPSG", 32650]]"#;
        assert_eq!(Crs::parse(wkt2).unwrap().authority_epsg(), Some(32650));
        let inner_only = r#"PROJCS["x",GEOGCS["WGS 84",AUTHORITY["EPSG","4326"]]]"#;
        assert_eq!(Crs::parse(inner_only).unwrap().authority_epsg(), None);
        assert_eq!(Crs::Epsg(2056).authority_epsg(), Some(2056));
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
