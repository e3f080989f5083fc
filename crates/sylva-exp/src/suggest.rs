//! "Did you mean" suggestions for misspelt keys, names and variants.

/// Edit distance between `a` and `b` by characters: insertions, deletions, substitutions and
/// transpositions of neighbours each cost 1 (optimal string alignment), so `lia` is 1 from `lai`.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let (n, m) = (a.len(), b.len());
    let mut d = vec![vec![0usize; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=n {
        for j in 1..=m {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[n][m]
}

/// The candidate closest to `word`, if it is close enough to be a likely typo: a candidate that
/// differs only in case (`LAI` for `lai`) first, else the nearest by [`edit_distance`] between
/// lower-cased words, at most max(2, len/3) (ties go to the nearest with case, then to the
/// first candidate).
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let candidates: Vec<&'a str> = candidates.into_iter().collect();
    let lower = word.to_lowercase();
    if let Some(&c) = candidates
        .iter()
        .find(|&&c| c == word)
        .or_else(|| candidates.iter().find(|c| c.to_lowercase() == lower))
    {
        return Some(c);
    }
    let limit = (word.chars().count() / 3).max(2);
    candidates
        .into_iter()
        .map(|c| {
            let d = edit_distance(&lower, &c.to_lowercase());
            (d, edit_distance(word, c), c)
        })
        .filter(|&(d, _, _)| d <= limit)
        .min_by_key(|&(d, cased, _)| (d, cased))
        .map(|(_, _, c)| c)
}

/// Adds "; did you mean `x`?" to serde's "unknown field `a`, expected one of `b`, `c`" and
/// "unknown variant ..." messages when one of the expected words is close.
pub fn improve_serde_message(msg: &str) -> String {
    if !(msg.starts_with("unknown field") || msg.starts_with("unknown variant")) {
        return msg.to_string();
    }
    let ticked: Vec<&str> = msg.split('`').skip(1).step_by(2).collect();
    match ticked.split_first() {
        Some((word, rest)) => match closest(word, rest.iter().copied()) {
            Some(best) => format!("{msg}; did you mean `{best}`?"),
            None => msg.to_string(),
        },
        None => msg.to_string(),
    }
}

/// "unknown X `word`" with a suggestion from `known` and the list of known names.
pub fn unknown(what: &str, word: &str, known: &[&str]) -> String {
    let mut s = format!("unknown {what} `{word}`");
    if let Some(best) = closest(word, known.iter().copied()) {
        s.push_str(&format!("; did you mean `{best}`?"));
    }
    if known.is_empty() {
        s.push_str(&format!(" (no {what}s are defined)"));
    } else {
        let list: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
        s.push_str(&format!(" (known: {})", list.join(", ")));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_and_suggestion() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("lia", "lai"), 1);
        assert_eq!(closest("lia", ["lai", "count", "file"]), Some("lai"));
        assert_eq!(closest("zzzzzz", ["lai", "count"]), None);
        // Case alone is no typo distance: `LAI` is `lai`, and case does not count in edits.
        assert_eq!(closest("LAI", ["count", "lai", "file"]), Some("lai"));
        assert_eq!(closest("Reflectence", ["reflectance"]), Some("reflectance"));
        assert_eq!(closest("LIA", ["count", "lai"]), Some("lai"));
        // An exact match with case wins over one differing in case only.
        assert_eq!(closest("Spp", ["spp", "Spp"]), Some("Spp"));
        let m = improve_serde_message("unknown field `LAI`, expected one of `count`, `lai`");
        assert!(m.ends_with("did you mean `lai`?"), "{m}");
        let m = improve_serde_message(
            "unknown field `reflectence`, expected one of `reflectance`, `transmittance`",
        );
        assert!(m.ends_with("did you mean `reflectance`?"), "{m}");
        assert_eq!(
            improve_serde_message("missing field `x`"),
            "missing field `x`"
        );
    }
}
