//! Reading C81 text: the fixed-width fields, the tolerated variants and the messages that
//! name file, key and text.

use super::{
    C81Data, Coefficient, CoefficientGrid, FIELD_WIDTH, MAX_COUNT, NAME_WIDTH, VALUES_PER_LINE,
};
use crate::model::input::{InputError, InputIssue};

impl C81Data {
    /// Parses C81 text. `file` names the source in messages. Checks the syntax only; see
    /// [`super::C81Table::parse`] for parsing and validating together.
    pub fn parse(text: &str, file: &str) -> Result<Self, InputError> {
        let mut reader = LineReader::new(text, file);
        let (name, counts) = reader.header()?;
        let lift = reader.table(Coefficient::Lift, counts[0], counts[1])?;
        let drag = reader.table(Coefficient::Drag, counts[2], counts[3])?;
        let moment = reader.table(Coefficient::Moment, counts[4], counts[5])?;
        reader.trailer()?;
        Ok(Self {
            name,
            lift,
            drag,
            moment,
        })
    }
}

/// Reads lines and reports problems with file, key, value and line number.
pub(super) struct LineReader<'a> {
    lines: Vec<&'a str>,
    next: usize,
    file: &'a str,
}

impl<'a> LineReader<'a> {
    fn new(text: &'a str, file: &'a str) -> Self {
        Self {
            lines: text
                .lines()
                .map(|l| l.trim_end_matches(['\r', ' ', '\t']))
                .collect(),
            next: 0,
            file,
        }
    }

    fn error(&self, key: &str, value: impl std::fmt::Display, message: String) -> InputError {
        InputError::single(InputIssue::new(self.file, key, value, message))
    }

    /// The next line and its 1-based number, or an end-of-file error naming what is missing.
    fn line(&mut self, key: &str, what: &str) -> Result<(&'a str, usize), InputError> {
        let Some(&line) = self.lines.get(self.next) else {
            return Err(self.error(
                key,
                "<end of file>",
                format!(
                    "file ends after line {} but {what} is missing (truncated file, or a count \
                     in the header too large?)",
                    self.lines.len()
                ),
            ));
        };
        self.next += 1;
        Ok((line, self.next))
    }

    fn header(&mut self) -> Result<(String, [usize; 6]), InputError> {
        const KEYS: [&str; 6] = [
            "header.ML",
            "header.NL",
            "header.MD",
            "header.ND",
            "header.MM",
            "header.NM",
        ];
        let (line, _) = self.line("header", "the header line")?;
        let name: String = line.chars().take(NAME_WIDTH).collect();
        let rest: String = line.chars().skip(NAME_WIDTH).collect();
        let fields: Vec<String> = if rest.len() <= 12 && rest.is_ascii() {
            (0..6)
                .map(|k| rest.get(2 * k..(2 * k + 2).min(rest.len())).unwrap_or(""))
                .map(|s| s.trim().to_string())
                .collect()
        } else {
            let tokens: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
            if tokens.len() != 6 {
                return Err(self.error(
                    "header",
                    rest.trim(),
                    format!(
                        "line 1: after the 30-character name expected 6 counts ML NL MD ND MM NM \
                         (6I2, or blank-separated), found {} items",
                        tokens.len()
                    ),
                ));
            }
            tokens
        };
        let mut counts = [0_usize; 6];
        for (k, field) in fields.iter().enumerate() {
            let minimum = if k % 2 == 0 { 1 } else { 2 };
            let what = if k % 2 == 0 {
                "the number of Mach numbers"
            } else {
                "the number of angles of attack"
            };
            match field.parse::<usize>() {
                Ok(n) if (minimum..=MAX_COUNT).contains(&n) => counts[k] = n,
                Ok(n) => {
                    return Err(self.error(
                        KEYS[k],
                        n,
                        format!("line 1: {what} must lie in {minimum}..={MAX_COUNT}"),
                    ));
                }
                Err(_) => {
                    let shown = if field.is_empty() { "<blank>" } else { field };
                    return Err(self.error(
                        KEYS[k],
                        shown,
                        format!(
                            "line 1, columns {}-{}: {what} must be a whole number",
                            NAME_WIDTH + 2 * k + 1,
                            NAME_WIDTH + 2 * k + 2
                        ),
                    ));
                }
            }
        }
        Ok((name.trim_end().to_string(), counts))
    }

    fn table(
        &mut self,
        which: Coefficient,
        mach_count: usize,
        alpha_count: usize,
    ) -> Result<CoefficientGrid, InputError> {
        let prefix = which.key();
        // Blank lines between tables are tolerated.
        while self.lines.get(self.next).is_some_and(|l| l.is_empty()) {
            self.next += 1;
        }
        let mach = self.record(&format!("{prefix}.mach"), "Mach numbers", false, mach_count)?;
        let mut alpha_deg = Vec::with_capacity(alpha_count);
        let mut values = Vec::with_capacity(alpha_count * mach_count);
        for row in 1..=alpha_count {
            let key = format!("{prefix}.row {row}");
            let record = self.record(&key, "values", true, mach_count)?;
            alpha_deg.push(record[0]);
            values.extend_from_slice(&record[1..]);
        }
        Ok(CoefficientGrid {
            mach,
            alpha_deg,
            values,
        })
    }

    /// One record: an alpha field (when `with_alpha`) and `count` values, wrapped as in the
    /// fixed format, or blank-separated.
    fn record(
        &mut self,
        key: &str,
        what: &str,
        with_alpha: bool,
        count: usize,
    ) -> Result<Vec<f64>, InputError> {
        let total = count + usize::from(with_alpha);
        let mut out = Vec::with_capacity(total);
        let missing = format!("{key} ({what})");
        let (line, number) = self.line(key, &missing)?;
        let on_first = count.min(VALUES_PER_LINE);
        let field_name = |index: usize| -> String {
            if with_alpha && index == 0 {
                format!("{key}.alpha")
            } else if with_alpha {
                format!("{key}.value {index}")
            } else {
                format!("{key} {}", index + 1)
            }
        };
        // First line: fixed width, then blank-separated (all values, or those of the first line).
        let (first_start, first_fields) = if with_alpha {
            (0, 1 + on_first)
        } else {
            (FIELD_WIDTH, on_first)
        };
        let fixed_error = match parse_fixed(line, first_start, first_fields) {
            Ok(v) => {
                out.extend(v);
                None
            }
            Err(e) => Some(e),
        };
        let mut free_format = false;
        if let Some(fixed_error) = fixed_error {
            match parse_tokens(line) {
                Some(t) if t.len() == total || t.len() == first_fields => {
                    out.extend(t);
                    free_format = true;
                }
                _ => {
                    return Err(self.field_error(
                        fixed_error,
                        key,
                        &field_name,
                        &Place {
                            line: number,
                            first_column: first_start,
                            offset: 0,
                            expected: first_fields,
                        },
                    ));
                }
            }
        }
        // Continuation lines (7X, 9F7.0), or blank-separated lines of the same content.
        while out.len() < total {
            let remaining = (total - out.len()).min(VALUES_PER_LINE);
            let (line, number) = self.line(key, &missing)?;
            let parsed = if free_format {
                parse_tokens(line)
                    .filter(|t| t.len() == remaining)
                    .ok_or(FieldError::Extra {
                        text: line.trim().to_string(),
                    })
            } else {
                parse_fixed(line, FIELD_WIDTH, remaining)
            };
            match parsed {
                Ok(v) => out.extend(v),
                Err(e) => {
                    return Err(self.field_error(
                        e,
                        key,
                        &field_name,
                        &Place {
                            line: number,
                            first_column: FIELD_WIDTH,
                            offset: out.len(),
                            expected: remaining,
                        },
                    ));
                }
            }
        }
        Ok(out)
    }

    /// The error for a field that could not be read: the field's key and text, with line and
    /// columns in the message; extra content is reported against the record's key.
    fn field_error(
        &self,
        error: FieldError,
        key: &str,
        field_name: &dyn Fn(usize) -> String,
        place: &Place,
    ) -> InputError {
        let line = place.line;
        let columns = |index: usize| {
            let start = place.first_column + FIELD_WIDTH * index;
            format!("line {line}, columns {}-{}", start + 1, start + FIELD_WIDTH)
        };
        match error {
            FieldError::Bad { index, text } => self.error(
                &field_name(place.offset + index),
                text,
                format!("{}: not a number", columns(index)),
            ),
            FieldError::Blank { index } => self.error(
                &field_name(place.offset + index),
                "<blank>",
                format!(
                    "{}: field is blank (line too short or value missing)",
                    columns(index)
                ),
            ),
            FieldError::Extra { text } => self.error(
                key,
                text,
                format!(
                    "line {line}: expected {} fields of 7 columns{}",
                    place.expected,
                    if place.first_column > 0 {
                        " after 7 skipped columns"
                    } else {
                        ""
                    }
                ),
            ),
        }
    }

    /// After the moment table only blank lines and `#` comments may follow.
    fn trailer(&mut self) -> Result<(), InputError> {
        while let Some(&line) = self.lines.get(self.next) {
            self.next += 1;
            let trimmed = line.trim_start();
            if !(trimmed.is_empty() || trimmed.starts_with('#')) {
                return Err(self.error(
                    "trailer",
                    trimmed.chars().take(40).collect::<String>(),
                    format!(
                        "line {}: content after the moment table (only blank lines and '#' \
                         comments may follow; is a count in the header too small?)",
                        self.next
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Why a fixed-width line could not be read.
pub(super) enum FieldError {
    /// Field `index` (0-based) holds `text`, which is not a number.
    Bad { index: usize, text: String },
    /// Field `index` is blank or beyond the end of the line.
    Blank { index: usize },
    /// The line holds more than the expected fields.
    Extra { text: String },
}

/// Where a line of a record sits, for messages.
pub(super) struct Place {
    /// 1-based line number.
    line: usize,
    /// Column (0-based) where the line's first field starts.
    first_column: usize,
    /// Values of the record read before this line.
    offset: usize,
    /// Fields expected on this line.
    expected: usize,
}

/// Reads `fields` fixed-width fields starting at byte `start`.
pub(super) fn parse_fixed(line: &str, start: usize, fields: usize) -> Result<Vec<f64>, FieldError> {
    let end = start + FIELD_WIDTH * fields;
    if !line.is_ascii() {
        return Err(FieldError::Extra {
            text: line.chars().take(40).collect(),
        });
    }
    if line.len() > end {
        return Err(FieldError::Extra {
            text: line[end..].trim().chars().take(40).collect(),
        });
    }
    (0..fields)
        .map(|index| {
            let a = start + FIELD_WIDTH * index;
            let text = line.get(a..(a + FIELD_WIDTH).min(line.len())).unwrap_or("");
            let text = text.trim();
            if text.is_empty() {
                Err(FieldError::Blank { index })
            } else {
                parse_number(text).ok_or_else(|| FieldError::Bad {
                    index,
                    text: text.to_string(),
                })
            }
        })
        .collect()
}

/// Blank-separated numbers, or `None` if any token is not a number.
pub(super) fn parse_tokens(line: &str) -> Option<Vec<f64>> {
    line.split_whitespace().map(parse_number).collect()
}

/// A Fortran real: decimal, optional exponent with `E` or `D`. Rejects `inf` and `nan` words
/// so that non-numbers are reported where they are written.
pub(super) fn parse_number(text: &str) -> Option<f64> {
    if text.bytes().any(|b| {
        !(b.is_ascii_digit() || matches!(b, b'.' | b'+' | b'-' | b'e' | b'E' | b'd' | b'D'))
    }) {
        return None;
    }
    text.replace(['d', 'D'], "e").parse().ok()
}
