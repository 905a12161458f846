//! Explicit per-vertex targets: a CSV of `vertex,x,y` lines.

use super::MotionError;

/// Parses `vertex,x,y` lines (a header line and `#` comments are skipped).
pub fn targets_from_csv(
    text: &str,
    n_vertices: usize,
) -> Result<Vec<(u32, [f64; 2])>, MotionError> {
    let mut out = Vec::new();
    // A byte-order mark would hide a first line of data as a header.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        let err = |message: String| MotionError::Csv {
            line: i + 1,
            message,
        };
        if f.len() != 3 {
            return Err(err(format!(
                "expected 3 fields vertex,x,y, found {}",
                f.len()
            )));
        }
        let Ok(v) = f[0].parse::<usize>() else {
            if out.is_empty() && f[0].parse::<f64>().is_err() {
                continue; // header
            }
            return Err(err(format!("bad vertex index {:?}", f[0])));
        };
        if v >= n_vertices {
            return Err(err(format!(
                "vertex {v} does not exist ({n_vertices} vertices)"
            )));
        }
        let coord = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(format!("bad coordinate {s:?}")))
        };
        out.push((v as u32, [coord(f[1])?, coord(f[2])?]));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_targets() {
        let t = targets_from_csv("vertex,x,y\n0, 1.5, 2\n# c\n2,3,4\n", 3).unwrap();
        assert_eq!(t, vec![(0, [1.5, 2.0]), (2, [3.0, 4.0])]);
        // Without a header, behind a byte-order mark and with CRLF.
        let t = targets_from_csv("\u{feff}0,1.5,2\r\n2,3,4\r\n", 3).unwrap();
        assert_eq!(t, vec![(0, [1.5, 2.0]), (2, [3.0, 4.0])]);
        assert!(matches!(
            targets_from_csv("0,1,2\n7,1,2\n", 3),
            Err(MotionError::Csv { line: 2, .. })
        ));
        assert!(matches!(
            targets_from_csv("0,1\n", 3),
            Err(MotionError::Csv { line: 1, .. })
        ));
    }
}
