//! "Did you mean" suggestions.

/// Longest name compared, in bytes. Jaro-Winkler takes time in the product
/// of the two lengths; a typo of a name this long is not worth a hint, and
/// a 100,000-character name must not take seconds.
const MAX_LEN: usize = 64;

/// The candidate closest to `word`, if it is close enough to be a likely
/// typo (Jaro-Winkler similarity of at least 0.8, or a case-only
/// difference). Names longer than [`MAX_LEN`] get no suggestion.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    if word.len() > MAX_LEN {
        return None;
    }
    let lower = word.to_lowercase();
    candidates
        .into_iter()
        .filter(|c| *c != word && c.len() <= MAX_LEN)
        .map(|c| {
            let score = if c.to_lowercase() == lower {
                1.0
            } else {
                strsim::jaro_winkler(word, c)
            };
            (score, c)
        })
        .filter(|(s, _)| *s >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0).then_with(|| b.1.cmp(a.1)))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_a_near_name() {
        assert_eq!(closest("gravty", ["gravity", "mass"]), Some("gravity"));
    }

    #[test]
    fn a_very_long_name_is_not_compared() {
        let long = "a".repeat(100_000);
        let near = format!("{}b", &long[1..]);
        let start = std::time::Instant::now();
        assert_eq!(closest(&long, [near.as_str()]), None);
        assert_eq!(closest("aaa", [long.as_str()]), None);
        assert!(start.elapsed().as_millis() < 100, "{:?}", start.elapsed());
    }
}
