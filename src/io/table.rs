//! A small CSV layer shared by the GemPy, LoopStructural and drill-hole
//! readers: delimiter sniffing, column aliases, and cell parsing that
//! reports file, line and column.

use super::error::CsvError;
use crate::data::ValueError;

/// A parsed CSV file: header and rows, each row with its 1-based line.
pub(crate) struct Table {
    pub file: String,
    pub header: Vec<String>,
    pub header_line: u64,
    pub rows: Vec<Row>,
    /// `;`-separated files from European spreadsheets write decimal commas.
    decimal_comma: bool,
}

pub(crate) struct Row {
    pub line: u64,
    pub cells: Vec<String>,
}

/// A column found in the header: its index and canonical name (the name
/// error messages use, so they match the documentation).
#[derive(Clone, Copy)]
pub(crate) struct Col {
    pub index: usize,
    pub name: &'static str,
}

fn sniff_delimiter(text: &str) -> u8 {
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    let count = |c: char| first.matches(c).count();
    let (commas, semis, tabs) = (count(','), count(';'), count('\t'));
    if tabs > commas && tabs > semis {
        b'\t'
    } else if semis > commas {
        b';'
    } else {
        b','
    }
}

/// Normalises a header cell for alias matching: GemPy itself matches
/// several spellings (`X`/`x`, `G_x`/`gradient_x`), and spreadsheets add
/// BOMs and stray spaces.
fn norm(h: &str) -> String {
    h.trim_start_matches('\u{feff}').trim().to_ascii_lowercase()
}

impl Table {
    /// Parses `text`; `expected` is an example header for the empty-file error.
    pub fn parse(file: &str, text: &str, expected: &str) -> Result<Table, CsvError> {
        let delimiter = sniff_delimiter(text);
        let mut rdr = csv::ReaderBuilder::new()
            .delimiter(delimiter)
            .has_headers(false)
            .flexible(false)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let mut header: Option<(Vec<String>, u64)> = None;
        let mut rows = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| CsvError::Malformed {
                file: file.to_string(),
                line: e.position().map(|p| p.line()).unwrap_or(0),
                message: match e.kind() {
                    csv::ErrorKind::UnequalLengths {
                        expected_len, len, ..
                    } => format!(
                        "row has {len} fields but the header has {expected_len}; check the separator and quoting"
                    ),
                    _ => e.to_string(),
                },
            })?;
            let line = rec.position().map(|p| p.line()).unwrap_or(0);
            let cells: Vec<String> = rec.iter().map(str::to_string).collect();
            if cells.iter().all(|c| c.is_empty()) {
                continue;
            }
            if header.is_none() {
                header = Some((cells, line));
            } else {
                rows.push(Row { line, cells });
            }
        }
        let Some((header, header_line)) = header else {
            return Err(CsvError::Empty {
                file: file.to_string(),
                expected: expected.to_string(),
            });
        };
        Ok(Table {
            file: file.to_string(),
            header,
            header_line,
            rows,
            decimal_comma: delimiter == b';',
        })
    }

    /// The first column whose header matches one of `aliases` (case-insensitive).
    pub fn optional(&self, name: &'static str, aliases: &[&str]) -> Option<Col> {
        let normed: Vec<String> = self.header.iter().map(|h| norm(h)).collect();
        aliases.iter().find_map(|a| {
            let a = a.to_ascii_lowercase();
            normed
                .iter()
                .position(|h| *h == a)
                .map(|index| Col { index, name })
        })
    }

    /// Like [`Table::optional`] but a missing column is an error.
    pub fn required(&self, name: &'static str, aliases: &[&str]) -> Result<Col, CsvError> {
        self.optional(name, aliases)
            .ok_or_else(|| CsvError::MissingColumn {
                file: self.file.clone(),
                line: self.header_line,
                field: name.to_string(),
                accepted: aliases.join(", "),
            })
    }

    /// The raw cell (empty string when absent).
    pub fn cell<'a>(&self, row: &'a Row, col: Col) -> &'a str {
        row.cells.get(col.index).map(String::as_str).unwrap_or("")
    }

    /// A non-empty text cell.
    pub fn text<'a>(&self, row: &'a Row, col: Col) -> Result<&'a str, CsvError> {
        let c = self.cell(row, col);
        if c.is_empty() {
            Err(CsvError::MissingValue {
                file: self.file.clone(),
                line: row.line,
                field: col.name.to_string(),
            })
        } else {
            Ok(c)
        }
    }

    fn parse_num(&self, text: &str) -> Option<f64> {
        text.parse::<f64>().ok().or_else(|| {
            if self.decimal_comma && text.contains(',') && !text.contains('.') {
                text.replace(',', ".").parse().ok()
            } else {
                None
            }
        })
    }

    /// A required finite number.
    pub fn num(&self, row: &Row, col: Col) -> Result<f64, CsvError> {
        let t = self.text(row, col)?;
        let v = self.parse_num(t).ok_or_else(|| CsvError::BadNumber {
            file: self.file.clone(),
            line: row.line,
            field: col.name.to_string(),
            text: t.to_string(),
        })?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.value_err(row, col, ValueError::NotFinite))
        }
    }

    /// An optional number: `None` for an empty cell and, when `nan_is_absent`,
    /// for `NaN` (pandas writes missing values of LoopStructural frames so).
    pub fn opt_num(
        &self,
        row: &Row,
        col: Option<Col>,
        nan_is_absent: bool,
    ) -> Result<Option<f64>, CsvError> {
        let Some(col) = col else { return Ok(None) };
        let t = self.cell(row, col);
        if t.is_empty() {
            return Ok(None);
        }
        let v = self.parse_num(t).ok_or_else(|| CsvError::BadNumber {
            file: self.file.clone(),
            line: row.line,
            field: col.name.to_string(),
            text: t.to_string(),
        })?;
        if v.is_nan() && nan_is_absent {
            Ok(None)
        } else if v.is_finite() {
            Ok(Some(v))
        } else {
            Err(self.value_err(row, col, ValueError::NotFinite))
        }
    }

    /// Wraps a value error with this row's location.
    pub fn value_err(&self, row: &Row, col: Col, source: ValueError) -> CsvError {
        CsvError::Value {
            file: self.file.clone(),
            line: row.line,
            field: col.name.to_string(),
            source,
        }
    }
}
