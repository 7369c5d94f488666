//! The points of a `"points"` filament from a file: a CSV file of `x, y` rows, or a frame
//! of an earlier run's `frames.npz`.

use std::path::Path;

use ndarray::Array2;

/// Reads the points of `path`: frame `frame` (from the end if negative; default the last)
/// of a `frames.npz`, or else `x, y` rows of a CSV file ([`parse`]).
pub fn read(path: &Path, frame: Option<i64>) -> Result<Vec<[f64; 2]>, String> {
    if path.extension().is_some_and(|e| e == "npz") {
        return read_frame(path, frame.unwrap_or(-1));
    }
    if frame.is_some() {
        return Err("filament.frame is for a run's frames.npz".into());
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
    parse(&text)
}

/// The vertices of frame `frame` of a run's `frames.npz` (its `x` and `y`, frames × N).
fn read_frame(path: &Path, frame: i64) -> Result<Vec<[f64; 2]>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut npz =
        ndarray_npy::NpzReader::new(file).map_err(|e| format!("not an npz archive: {e}"))?;
    let mut array = |name: &str| -> Result<Array2<f64>, String> {
        npz.by_name(&format!("{name}.npy"))
            .map_err(|e| format!("no frames array {name} (F × N): {e}"))
    };
    let (x, y) = (array("x")?, array("y")?);
    let frames = x.nrows() as i64;
    let index = if frame < 0 { frames + frame } else { frame };
    if !(0..frames).contains(&index) || y.dim() != x.dim() {
        return Err(format!(
            "filament.frame = {frame} is not one of its {frames} frames (0 … {}, or −1 for the last)",
            frames - 1
        ));
    }
    let row = index as usize;
    Ok(x.row(row)
        .iter()
        .zip(y.row(row))
        .map(|(&x, &y)| [x, y])
        .collect())
}

/// `x, y` rows (commas or whitespace between the two numbers). Blank lines and lines
/// starting with `#` are skipped, and so is a first row that is not numeric (a header);
/// any other row that is not exactly two finite numbers is an error naming its line.
fn parse(text: &str) -> Result<Vec<[f64; 2]>, String> {
    let mut points = Vec::new();
    let mut first_row = true;
    for (index, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
        let header = first_row && numbers.iter().all(Option::is_none);
        first_row = false;
        if header {
            continue;
        }
        match numbers.as_slice() {
            [Some(x), Some(y)] if x.is_finite() && y.is_finite() => points.push([*x, *y]),
            _ => {
                return Err(format!(
                    "line {}: expected two finite numbers `x, y`, got \"{line}\"",
                    index + 1
                ));
            }
        }
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_headers_comments_and_bad_rows() {
        let text = "x,y\n# a square\n0, 0\n1,0\n\n1 1\n0.0\t1.0\n";
        assert_eq!(
            parse(text).unwrap(),
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        );
        for (bad, line) in [
            ("0,0\n1,0,2\n", 2),
            ("0,0\nx,y\n", 2),
            ("0,0\n1\n", 2),
            ("x,y\n0,nan\n", 2),
            ("0,0\n\n1,inf\n", 3),
        ] {
            let error = parse(bad).unwrap_err();
            assert!(
                error.starts_with(&format!("line {line}:")),
                "{bad:?}: {error}"
            );
        }
    }
}
