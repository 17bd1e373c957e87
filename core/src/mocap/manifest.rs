//! The manifest of usable clip ranges: the format of `../shared/mocap/manifest.csv`, a CSV with at
//! least the columns `clip`, `category` and `usable_ranges`, ranges written `a-b;c-d`, 0-based, end
//! exclusive. Errors name the file and the line.

use super::MocapError;
use std::path::Path;

/// One manifest line.
pub struct ManifestRow {
    /// 1-based line number in the file.
    pub line: usize,
    pub clip: String,
    pub category: String,
    /// Usable frame ranges (start, end exclusive).
    pub ranges: Vec<(u32, u32)>,
}

/// Split one CSV line into fields (double quotes, "" escapes).
pub fn csv_fields(line: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => out.push(std::mem::take(&mut field)),
            (_, c) => field.push(c),
        }
    }
    if quoted {
        return Err("unterminated quoted field".into());
    }
    out.push(field);
    Ok(out)
}

/// Read a manifest file.
pub fn read_manifest(path: &Path) -> Result<Vec<ManifestRow>, MocapError> {
    let text = std::fs::read_to_string(path).map_err(|source| MocapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let err = |line: usize, message: String| MocapError::Manifest {
        file: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let header = loop {
        match lines.next() {
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((i, l)) => break (i + 1, csv_fields(l.trim_end()).map_err(|m| err(i + 1, m))?),
            None => return Err(err(1, "empty manifest: expected a CSV header line".into())),
        }
    };
    let col = |name: &str| {
        header
            .1
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| {
                err(
                    header.0,
                    format!("expected a column named '{name}' in the header (columns clip, category, usable_ranges are needed)"),
                )
            })
    };
    let (c_clip, c_cat, c_ranges) = (col("clip")?, col("category")?, col("usable_ranges")?);
    let mut rows = Vec::new();
    for (i, l) in lines {
        let line = i + 1;
        if l.trim().is_empty() {
            continue;
        }
        let f = csv_fields(l.trim_end()).map_err(|m| err(line, m))?;
        let get = |c: usize| {
            f.get(c).map(|s| s.trim().to_string()).ok_or_else(|| {
                err(
                    line,
                    format!("expected at least {} fields, found {}", c + 1, f.len()),
                )
            })
        };
        let clip = get(c_clip)?;
        if clip.is_empty() {
            return Err(err(line, "empty clip name".into()));
        }
        let mut ranges = Vec::new();
        for part in get(c_ranges)?
            .split(';')
            .map(str::trim)
            .filter(|p| !p.is_empty())
        {
            let bad = || {
                err(
                    line,
                    format!("expected a frame range 'a-b' (0-based, end exclusive, a < b), found '{part}'"),
                )
            };
            let (a, b) = part.split_once('-').ok_or_else(bad)?;
            let a: u32 = a.trim().parse().map_err(|_| bad())?;
            let b: u32 = b.trim().parse().map_err(|_| bad())?;
            if a >= b {
                return Err(bad());
            }
            ranges.push((a, b));
        }
        rows.push(ManifestRow {
            line,
            clip,
            category: get(c_cat)?,
            ranges,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes() {
        let f = csv_fields("a.bvh,1,\"x, y\",\"say \"\"hi\"\"\",").unwrap();
        assert_eq!(f, ["a.bvh", "1", "x, y", "say \"hi\"", ""]);
    }
}
