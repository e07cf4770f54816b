//! Numeric CSV columns and atomic file writes, shared by the station and
//! observed-anomaly files.

use std::path::Path;

use super::GravityError;

/// Reads the named numeric columns (case-insensitive header match, other
/// columns ignored) of a CSV text. Returns each row's 1-based line and its
/// values in the order of `names`.
pub(crate) fn read_columns(
    file: &str,
    text: &str,
    names: &[&str],
) -> Result<Vec<(u64, Vec<f64>)>, GravityError> {
    let expected = names.join(",");
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let malformed = |e: csv::Error| GravityError::Malformed {
        file: file.to_string(),
        line: e.position().map_or(0, |p| p.line()),
        message: e.to_string(),
    };
    let header = rdr.headers().map_err(malformed)?.clone();
    if header.iter().all(|h| h.is_empty()) {
        return Err(GravityError::Empty {
            file: file.into(),
            expected,
        });
    }
    let header_line = header.position().map_or(1, |p| p.line());
    let mut cols = Vec::with_capacity(names.len());
    for &name in names {
        let c = header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
            .ok_or_else(|| GravityError::MissingColumn {
                file: file.into(),
                line: header_line,
                field: name.into(),
                expected: expected.clone(),
            })?;
        cols.push(c);
    }
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(malformed)?;
        let line = rec.position().map_or(0, |p| p.line());
        let mut values = Vec::with_capacity(cols.len());
        for (&c, &name) in cols.iter().zip(names) {
            let text = rec.get(c).unwrap_or("");
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
                _ => {
                    return Err(GravityError::BadNumber {
                        file: file.into(),
                        line,
                        field: name.into(),
                        text: text.into(),
                    })
                }
            }
        }
        rows.push((line, values));
    }
    if rows.is_empty() {
        return Err(GravityError::Empty {
            file: file.into(),
            expected,
        });
    }
    Ok(rows)
}

/// Reads a whole file as UTF-8.
pub(crate) fn read_text(path: &Path) -> Result<String, GravityError> {
    std::fs::read_to_string(path).map_err(|e| GravityError::io(path, e))
}

/// Writes `bytes` to `path` atomically ([`crate::atomic`]), so a reader
/// never sees a half-written map or table.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), GravityError> {
    crate::atomic::write_bytes(path, bytes).map_err(|e| GravityError::io(path, e))
}
