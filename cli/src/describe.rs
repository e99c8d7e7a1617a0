//! Text for tables: lengths as millimetres. (The result enums' names and descriptions are the
//! core's: `FailureKind::name`, `FailureKind::description`, ….)

/// A length in m as millimetres with one decimal.
pub fn mm(x: f64) -> String {
    format!("{:.1} mm", x * 1e3)
}

/// Heights as millimetre ranges, e.g. "7–13 mm" or "3, 5–6 mm" ("no height" when empty).
pub fn millimetre_list(heights: &[f64]) -> String {
    let mm: Vec<i64> = heights.iter().map(|h| (h * 1e3).round() as i64).collect();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < mm.len() {
        let mut j = i;
        while j + 1 < mm.len() && mm[j + 1] == mm[j] + 1 {
            j += 1;
        }
        parts.push(if j > i { format!("{}–{}", mm[i], mm[j]) } else { mm[i].to_string() });
        i = j + 1;
    }
    if parts.is_empty() {
        "no height".to_string()
    } else {
        format!("{} mm", parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millimetre_lists_join_runs_of_millimetres() {
        assert_eq!(millimetre_list(&[0.003, 0.005, 0.006, 0.007]), "3, 5–7 mm");
        assert_eq!(millimetre_list(&[]), "no height");
    }
}
