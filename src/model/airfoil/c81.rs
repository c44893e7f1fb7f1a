//! C81 airfoil tables: reader, writer, validation and bilinear interpolation.
//!
//! # The format
//!
//! A C81 file is fixed-width Fortran text:
//!
//! ```text
//! header            A30, 6I2        name, then ML NL MD ND MM NM
//! lift Mach row     7X, 9F7.0       ML Mach numbers, wrapped onto (7X, 9F7.0) lines
//! lift rows (NL)    F7.0, 9F7.0     alpha in deg, then C_l at each Mach,
//!                   (7X, 9F7.0)     wrapped onto continuation lines past 9 Mach numbers
//! drag, moment      the same with MD, ND and MM, NM
//! ```
//!
//! `ML`/`NL` are the numbers of Mach numbers and angles of attack of the lift table, `MD`/`ND`
//! of the drag table, `MM`/`NM` of the moment table; the three tables may have different grids.
//!
//! # What the reader tolerates and what it rejects
//!
//! Tolerated, because real files differ in these: trailing blanks and CR-LF line ends; short
//! lines (a line ends after its last field); anything in the 7 skipped columns of a Mach line
//! or continuation line (Fortran's `7X` skips them); `D` as exponent letter; blank lines between
//! the three tables; a header whose counts are wider than `I2` (written blank-separated, as this
//! writer does for counts above 99); and rows written blank-separated instead of fixed-width
//! (each line must then hold exactly the values the fixed layout would put there, or a whole
//! row on one line). After the moment table only blank lines and comment lines starting with `#`
//! may follow: Fortran readers stop after the last table, so this is where provenance goes.
//!
//! Rejected, with the file, a key such as `lift.row 12.alpha` or `header.NL`, and the text:
//! a field that is not a number, a blank field inside a row (Fortran would read it as zero), a
//! missing row (truncated file), extra content on a line or after the last table, and every
//! violation of [`C81Data::validate`].

use std::fmt::Write as _;
use std::path::Path;

use crate::model::input::{InputError, InputIssue, Validator};
use crate::model::scalar::Real;

use super::SectionCoefficients;

/// Width of one fixed-format field (`F7.0`).
const FIELD_WIDTH: usize = 7;
/// Values on one line after the alpha field or the 7 skipped columns.
const VALUES_PER_LINE: usize = 9;
/// Width of the name in the header.
const NAME_WIDTH: usize = 30;
/// Largest count accepted in the header: guards against garbage allocating gigabytes.
const MAX_COUNT: usize = 100_000;
/// Most buckets in the alpha lookup index.
const MAX_BUCKETS: usize = 8192;

/// Which coefficient a table holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coefficient {
    /// Section lift coefficient C_l.
    Lift,
    /// Section drag coefficient C_d.
    Drag,
    /// Section pitching-moment coefficient C_m about the quarter chord.
    Moment,
}

impl Coefficient {
    /// The three tables in file order.
    pub const ALL: [Self; 3] = [Self::Lift, Self::Drag, Self::Moment];

    /// Key prefix in messages: `lift`, `drag`, `moment`.
    #[must_use]
    pub const fn key(self) -> &'static str {
        match self {
            Self::Lift => "lift",
            Self::Drag => "drag",
            Self::Moment => "moment",
        }
    }
}

/// One coefficient as read from or written to a file: a grid in alpha and Mach, unchecked.
#[derive(Clone, Debug, PartialEq)]
pub struct CoefficientGrid {
    /// Mach numbers of the columns.
    pub mach: Vec<f64>,
    /// Angles of attack of the rows, deg.
    pub alpha_deg: Vec<f64>,
    /// Values, row-major: `values[row * mach.len() + column]`.
    pub values: Vec<f64>,
}

impl CoefficientGrid {
    /// The grid of `f(alpha_deg, mach)` sampled at the given points.
    pub fn sample(mach: &[f64], alpha_deg: &[f64], mut f: impl FnMut(f64, f64) -> f64) -> Self {
        let values = alpha_deg
            .iter()
            .flat_map(|&a| mach.iter().map(move |&m| (a, m)))
            .map(|(a, m)| f(a, m))
            .collect();
        Self {
            mach: mach.to_vec(),
            alpha_deg: alpha_deg.to_vec(),
            values,
        }
    }

    /// The value at row `row`, column `column`.
    #[must_use]
    pub fn at(&self, row: usize, column: usize) -> f64 {
        self.values[row * self.mach.len() + column]
    }

    /// Records every content problem of this grid under key prefix `prefix`.
    fn check(&self, prefix: &str, v: &mut Validator) {
        let nm = self.mach.len();
        if nm == 0 {
            v.issue(
                &format!("{prefix}.mach"),
                "",
                "need at least one Mach number",
            );
        }
        if self.values.len() != nm * self.alpha_deg.len() {
            v.issue(
                &format!("{prefix}.values"),
                self.values.len(),
                format!(
                    "expected {} values ({} angles x {nm} Mach numbers)",
                    nm * self.alpha_deg.len(),
                    self.alpha_deg.len()
                ),
            );
            return;
        }
        for (j, &m) in self.mach.iter().enumerate() {
            let key = format!("{prefix}.mach {}", j + 1);
            if !(m.is_finite() && (0.0..1.5).contains(&m)) {
                v.issue(&key, m, "Mach number must lie in [0, 1.5)");
            } else if j > 0 && self.mach[j - 1].is_finite() && m <= self.mach[j - 1] {
                v.issue(
                    &key,
                    m,
                    format!(
                        "Mach numbers must increase strictly; the previous one is {}",
                        self.mach[j - 1]
                    ),
                );
            }
        }
        for (i, &a) in self.alpha_deg.iter().enumerate() {
            let key = format!("{prefix}.row {}.alpha", i + 1);
            if !a.is_finite() {
                v.issue(&key, a, "angle of attack must be a finite number (deg)");
            } else if i > 0 && self.alpha_deg[i - 1].is_finite() && a <= self.alpha_deg[i - 1] {
                v.issue(
                    &key,
                    a,
                    format!(
                        "angles of attack must increase strictly; the previous row has {}",
                        self.alpha_deg[i - 1]
                    ),
                );
            }
            for j in 0..nm {
                let c = self.at(i, j);
                if !c.is_finite() {
                    v.issue(
                        &format!("{prefix}.row {}.value {}", i + 1, j + 1),
                        c,
                        "coefficient must be a finite number",
                    );
                }
            }
        }
        let first = self.alpha_deg.first().copied().unwrap_or(f64::NAN);
        let last = self.alpha_deg.last().copied().unwrap_or(f64::NAN);
        if !(first <= -180.0 && last >= 180.0) {
            v.issue(
                &format!("{prefix}.alpha"),
                format!("{first} .. {last}"),
                "angles of attack must cover -180 .. 180 deg (first row <= -180, last >= 180)",
            );
        }
    }
}

/// The content of a C81 file as read, before validation.
#[derive(Clone, Debug, PartialEq)]
pub struct C81Data {
    /// The free-text name, at most 30 characters.
    pub name: String,
    /// Lift coefficient table.
    pub lift: CoefficientGrid,
    /// Drag coefficient table.
    pub drag: CoefficientGrid,
    /// Quarter-chord pitching-moment coefficient table.
    pub moment: CoefficientGrid,
}

impl C81Data {
    /// The grid of one coefficient.
    #[must_use]
    pub const fn grid(&self, which: Coefficient) -> &CoefficientGrid {
        match which {
            Coefficient::Lift => &self.lift,
            Coefficient::Drag => &self.drag,
            Coefficient::Moment => &self.moment,
        }
    }

    /// Checks the content: in each table alpha strictly increasing and covering -180..180 deg,
    /// Mach strictly increasing within [0, 1.5), every value finite; the name printable ASCII of
    /// at most 30 characters. Returns every problem found, each naming `file`, the key
    /// (`lift.row 12.alpha`, `drag.mach 3`, `moment.row 4.value 2`) and the value.
    pub fn validate(&self, file: &str) -> Result<(), InputError> {
        let mut v = Validator::new(file);
        if self.name.chars().count() > NAME_WIDTH
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii() && !c.is_ascii_control())
        {
            v.issue(
                "header.name",
                &self.name,
                "name must be at most 30 printable ASCII characters",
            );
        }
        for which in Coefficient::ALL {
            self.grid(which).check(which.key(), &mut v);
        }
        v.finish()
    }

    /// Parses C81 text. `file` names the source in messages. Checks the syntax only; see
    /// [`C81Table::parse`] for parsing and validating together.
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

    /// Writes C81 text that [`C81Data::parse`] reads back to the same numbers once they are
    /// representable in 7-character fields (a value is rounded to the most decimals, at most 4,
    /// that fit in 6 characters, keeping one blank between fields: 4 decimals below 1 in
    /// magnitude, negative fractions written `-.1234`; 4 for positive and 3 for negative values
    /// below 10). Each line of `comments` is appended
    /// after the moment table as `# line`.
    #[must_use]
    pub fn to_c81_string(&self, comments: &[&str]) -> String {
        let mut out = String::new();
        let name: String = self.name.chars().take(NAME_WIDTH).collect();
        let _ = write!(out, "{name:<NAME_WIDTH$}");
        let counts: Vec<usize> = Coefficient::ALL
            .iter()
            .flat_map(|&w| [self.grid(w).mach.len(), self.grid(w).alpha_deg.len()])
            .collect();
        if counts.iter().all(|&n| n <= 99) {
            for n in counts {
                let _ = write!(out, "{n:2}");
            }
        } else {
            for n in counts {
                let _ = write!(out, " {n}");
            }
        }
        out.push('\n');
        for which in Coefficient::ALL {
            let grid = self.grid(which);
            write_wrapped(&mut out, None, &grid.mach);
            let nm = grid.mach.len();
            for (i, &alpha) in grid.alpha_deg.iter().enumerate() {
                let row = grid.values.get(i * nm..(i + 1) * nm).unwrap_or(&[]);
                write_wrapped(&mut out, Some(alpha), row);
            }
        }
        for line in comments {
            let _ = writeln!(out, "# {line}");
        }
        out
    }
}

/// Writes one record: the alpha field (or 7 blanks) and up to 9 values per line.
fn write_wrapped(out: &mut String, alpha_deg: Option<f64>, values: &[f64]) {
    let mut first = true;
    let mut chunks = values.chunks(VALUES_PER_LINE).peekable();
    loop {
        match (first, alpha_deg) {
            (true, Some(a)) => out.push_str(&format_field(a)),
            _ => out.push_str(&" ".repeat(FIELD_WIDTH)),
        }
        if let Some(chunk) = chunks.next() {
            for &v in chunk {
                out.push_str(&format_field(v));
            }
        }
        // Trailing blanks are not part of the format.
        let trimmed = out.trim_end_matches(' ').len();
        out.truncate(trimmed);
        out.push('\n');
        first = false;
        if chunks.peek().is_none() {
            break;
        }
    }
}

/// A number right-aligned in 7 characters with the most decimals (at most 4) that fit in 6,
/// so that fields stay blank-separated. A negative fraction drops its leading zero (`-.0123`,
/// as Fortran's `F6.4` writes it), so every value below 1 in magnitude keeps 4 decimals.
/// Exponent notation only for magnitudes of 10^6 and more.
fn format_field(v: f64) -> String {
    for decimals in (0..=4).rev() {
        let mut s = format!("{v:.decimals$}");
        if s.starts_with("-0.") {
            s.remove(1);
        }
        if s.parse::<f64>().is_ok_and(|x| x == 0.0) {
            // Rounds to zero (possibly "-0.000"): write the zero that 0.0 itself is written as.
            return format!("{:>FIELD_WIDTH$}", "0.0000");
        }
        if s.len() < FIELD_WIDTH {
            return format!("{s:>FIELD_WIDTH$}");
        }
    }
    for decimals in (0..=2).rev() {
        let s = format!("{v:.decimals$e}");
        if s.len() <= FIELD_WIDTH {
            return format!("{s:>FIELD_WIDTH$}");
        }
    }
    // Non-finite values (never in a validated table) still keep the layout.
    format!("{:>FIELD_WIDTH$}", format!("{v}"))
}

/// Reads lines and reports problems with file, key, value and line number.
struct LineReader<'a> {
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
enum FieldError {
    /// Field `index` (0-based) holds `text`, which is not a number.
    Bad { index: usize, text: String },
    /// Field `index` is blank or beyond the end of the line.
    Blank { index: usize },
    /// The line holds more than the expected fields.
    Extra { text: String },
}

/// Where a line of a record sits, for messages.
struct Place {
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
fn parse_fixed(line: &str, start: usize, fields: usize) -> Result<Vec<f64>, FieldError> {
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
fn parse_tokens(line: &str) -> Option<Vec<f64>> {
    line.split_whitespace().map(parse_number).collect()
}

/// A Fortran real: decimal, optional exponent with `E` or `D`. Rejects `inf` and `nan` words
/// so that non-numbers are reported where they are written.
fn parse_number(text: &str) -> Option<f64> {
    if text.bytes().any(|b| {
        !(b.is_ascii_digit() || matches!(b, b'.' | b'+' | b'-' | b'e' | b'E' | b'd' | b'D'))
    }) {
        return None;
    }
    text.replace(['d', 'D'], "e").parse().ok()
}

/// Finds, for an angle of attack, the table segment containing it in O(1): a uniform bucket
/// grid over the alpha range stores the segment at each bucket's start.
#[derive(Clone, Debug, PartialEq)]
struct AlphaIndex {
    start_deg: f64,
    buckets_per_deg: f64,
    segment_at_bucket: Vec<u32>,
}

impl AlphaIndex {
    fn new(alpha_deg: &[f64]) -> Self {
        let n = alpha_deg.len();
        let start_deg = alpha_deg[0];
        let span = alpha_deg[n - 1] - start_deg;
        let smallest_step = alpha_deg
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let buckets = ((span / smallest_step).ceil() as usize).clamp(1, MAX_BUCKETS);
        let buckets_per_deg = buckets as f64 / span;
        let mut segment = 0_usize;
        let segment_at_bucket = (0..buckets)
            .map(|b| {
                let a = start_deg + b as f64 / buckets_per_deg;
                while segment + 2 < n && alpha_deg[segment + 1] <= a {
                    segment += 1;
                }
                segment as u32
            })
            .collect();
        Self {
            start_deg,
            buckets_per_deg,
            segment_at_bucket,
        }
    }

    /// The segment `i` with `alpha[i] <= a < alpha[i + 1]`, clamped to the first and last.
    #[inline]
    fn segment(&self, alpha_deg: &[f64], a: f64) -> usize {
        let last_bucket = self.segment_at_bucket.len() - 1;
        // NaN and negative offsets cast to 0; the clamp keeps the index inside.
        let bucket = (((a - self.start_deg) * self.buckets_per_deg) as usize).min(last_bucket);
        let mut i = self.segment_at_bucket[bucket] as usize;
        while i + 2 < alpha_deg.len() && alpha_deg[i + 1] <= a {
            i += 1;
        }
        i
    }
}

/// One validated coefficient table with its lookup index.
#[derive(Clone, Debug, PartialEq)]
pub struct CoefficientTable {
    grid: CoefficientGrid,
    index: AlphaIndex,
}

/// Where a point lies in a table: the lower-left node and the fractions along alpha and Mach.
#[derive(Clone, Copy, Debug)]
struct Stencil<T> {
    row: usize,
    column: usize,
    next_column: usize,
    alpha_fraction: T,
    mach_fraction: T,
}

impl CoefficientTable {
    /// Builds from a grid that passed validation (at least 2 rows and one Mach number, both
    /// increasing).
    fn from_valid(grid: CoefficientGrid) -> Self {
        let index = AlphaIndex::new(&grid.alpha_deg);
        Self { grid, index }
    }

    /// The underlying grid.
    #[must_use]
    pub const fn grid(&self) -> &CoefficientGrid {
        &self.grid
    }

    #[inline]
    fn stencil<T: Real>(&self, alpha_deg: T, mach: T) -> Stencil<T> {
        let alphas = &self.grid.alpha_deg;
        let machs = &self.grid.mach;
        let row = self.index.segment(alphas, alpha_deg.re());
        let alpha_fraction = (alpha_deg - alphas[row]) / (alphas[row + 1] - alphas[row]);
        let nm = machs.len();
        let m = mach.re();
        let (column, mach_fraction) = if nm == 1 || m < machs[0] || m.is_nan() {
            (0, T::zero())
        } else if m >= machs[nm - 1] {
            (nm - 2, T::one())
        } else {
            let j = machs.partition_point(|&x| x <= m) - 1;
            (j, (mach - machs[j]) / (machs[j + 1] - machs[j]))
        };
        Stencil {
            row,
            column,
            next_column: (column + 1).min(nm - 1),
            alpha_fraction,
            mach_fraction,
        }
    }

    #[inline]
    fn evaluate<T: Real>(&self, st: &Stencil<T>) -> T {
        let nm = self.grid.mach.len();
        let v = &self.grid.values;
        let lower = st.row * nm;
        let upper = lower + nm;
        let f00 = v[lower + st.column];
        let f01 = v[lower + st.next_column];
        let f10 = v[upper + st.column];
        let f11 = v[upper + st.next_column];
        st.alpha_fraction * (f10 - f00)
            + st.mach_fraction * (f01 - f00)
            + st.alpha_fraction * st.mach_fraction * (f11 - f10 - f01 + f00)
            + f00
    }

    /// Bilinear interpolation at `alpha_deg` (already in the table's range) and `mach`
    /// (clamped to the table's Mach range: constant beyond it, zero Mach derivative).
    /// Derivatives carried by `T` are those of the bilinear patch containing the point; on a
    /// grid line the patch above is used (at the highest Mach number, the constant beyond).
    #[inline]
    pub fn interpolate<T: Real>(&self, alpha_deg: T, mach: T) -> T {
        let st = self.stencil(alpha_deg, mach);
        self.evaluate(&st)
    }
}

/// A validated C81 airfoil table, ready for interpolation.
#[derive(Clone, Debug, PartialEq)]
pub struct C81Table {
    name: String,
    lift: CoefficientTable,
    drag: CoefficientTable,
    moment: CoefficientTable,
    /// The three tables have the same alpha and Mach grids, so one lookup serves all three.
    shared_grid: bool,
}

impl C81Table {
    /// Validates `data` (see [`C81Data::validate`]) and builds the table; `file` names the
    /// source in messages.
    pub fn new(data: C81Data, file: &str) -> Result<Self, InputError> {
        data.validate(file)?;
        let shared_grid = data.lift.alpha_deg == data.drag.alpha_deg
            && data.lift.alpha_deg == data.moment.alpha_deg
            && data.lift.mach == data.drag.mach
            && data.lift.mach == data.moment.mach;
        Ok(Self {
            name: data.name,
            lift: CoefficientTable::from_valid(data.lift),
            drag: CoefficientTable::from_valid(data.drag),
            moment: CoefficientTable::from_valid(data.moment),
            shared_grid,
        })
    }

    /// Parses and validates C81 text; `file` names the source in messages.
    pub fn parse(text: &str, file: &str) -> Result<Self, InputError> {
        Self::new(C81Data::parse(text, file)?, file)
    }

    /// Reads, parses and validates a C81 file.
    pub fn read(path: &Path) -> Result<Self, InputError> {
        let file = path.display().to_string();
        let text = crate::model::input::read_input_file(path, "C81")?;
        Self::parse(&text, &file)
    }

    /// The name from the header.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The table of one coefficient.
    #[must_use]
    pub const fn table(&self, which: Coefficient) -> &CoefficientTable {
        match which {
            Coefficient::Lift => &self.lift,
            Coefficient::Drag => &self.drag,
            Coefficient::Moment => &self.moment,
        }
    }

    /// The content as plain data (for writing or editing).
    #[must_use]
    pub fn to_data(&self) -> C81Data {
        C81Data {
            name: self.name.clone(),
            lift: self.lift.grid.clone(),
            drag: self.drag.grid.clone(),
            moment: self.moment.grid.clone(),
        }
    }

    /// C81 text of this table; see [`C81Data::to_c81_string`].
    #[must_use]
    pub fn to_c81_string(&self, comments: &[&str]) -> String {
        self.to_data().to_c81_string(comments)
    }

    /// Lift, drag and moment coefficients at `alpha_rad` (any value: wrapped into
    /// [-180, 180) deg) and `mach` (clamped to each table's Mach range), interpolated
    /// bilinearly. Allocation-free; one alpha lookup when the three grids agree.
    #[inline]
    pub fn coefficients<T: Real>(&self, alpha_rad: T, mach: T) -> SectionCoefficients<T> {
        let alpha_deg = wrap_deg(alpha_rad * (180.0 / std::f64::consts::PI));
        if self.shared_grid {
            let st = self.lift.stencil(alpha_deg, mach);
            SectionCoefficients {
                lift: self.lift.evaluate(&st),
                drag: self.drag.evaluate(&st),
                moment: self.moment.evaluate(&st),
            }
        } else {
            SectionCoefficients {
                lift: self.lift.interpolate(alpha_deg, mach),
                drag: self.drag.interpolate(alpha_deg, mach),
                moment: self.moment.interpolate(alpha_deg, mach),
            }
        }
    }
}

/// An angle in degrees wrapped into [-180, 180) by whole turns (derivative unchanged).
#[inline]
pub fn wrap_deg<T: Real>(alpha_deg: T) -> T {
    let a = alpha_deg.re();
    if (-180.0..180.0).contains(&a) {
        alpha_deg
    } else {
        let turns = ((a + 180.0) / 360.0).floor();
        let wrapped = alpha_deg - turns * 360.0;
        // Round-off can land exactly on +180; that is the same point as -180.
        if wrapped.re() >= 180.0 {
            wrapped - 360.0
        } else {
            wrapped
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_format_fits_and_reads_back() {
        for &v in &[
            0.0, -0.0, 0.1234, -0.1234, -0.99996, 1.0, -180.0, 180.0, 12.345, 1234.5, 99999.9,
            -9999.99, 1.0e7, -3.2e12, 9.99996, -4e-6, -0.00004, -0.00006,
        ] {
            let s = format_field(v);
            assert_eq!(s.len(), FIELD_WIDTH, "{v}: '{s}'");
            assert!(s.starts_with(' ') || v.abs() >= 1e6, "{v}: '{s}'");
            let back = parse_number(s.trim()).expect("number");
            // Rounded to the shown digits: half a unit in the last one.
            let t = s.trim();
            let bound = if let Some((mantissa, exponent)) = t.split_once('e') {
                let digits = mantissa.split_once('.').map_or(0, |(_, f)| f.len());
                0.5 * 10_f64.powi(exponent.parse::<i32>().expect("exponent") - digits as i32)
            } else {
                0.5 * 10_f64.powi(-(t.split_once('.').map_or(0, |(_, f)| f.len()) as i32))
            };
            assert!((back - v).abs() <= bound * (1.0 + 1e-12), "{v} -> {back}");
            assert_eq!(format_field(back), s, "idempotent for {v}");
        }
    }

    #[test]
    fn wrap_lands_in_half_open_interval() {
        for &(a, w) in &[
            (180.0, -180.0),
            (-180.0, -180.0),
            (190.0, -170.0),
            (-190.0, 170.0),
            (540.0, -180.0),
            (725.0, 5.0),
            (-725.0, -5.0),
            (179.5, 179.5),
        ] {
            assert!((wrap_deg(a) - w).abs() < 1e-12, "{a} -> {}", wrap_deg(a));
        }
    }

    #[test]
    fn alpha_index_finds_segments() {
        let alpha = [-180.0, -10.0, -1.0, 0.0, 0.5, 1.0, 10.0, 180.0];
        let index = AlphaIndex::new(&alpha);
        for k in 0..2000 {
            let a = -180.0 + 360.0 * f64::from(k) / 2000.0;
            let i = index.segment(&alpha, a);
            assert!(alpha[i] <= a && a < alpha[i + 1], "{a}: segment {i}");
        }
        for (k, &a) in alpha.iter().enumerate().take(alpha.len() - 1) {
            assert_eq!(index.segment(&alpha, a), k, "node {a}");
        }
        assert_eq!(index.segment(&alpha, 180.0), alpha.len() - 2);
        assert_eq!(index.segment(&alpha, f64::NAN), 0);
    }
}
