//! Writing C81 text that the reader reads back.

use super::{C81Data, Coefficient, FIELD_WIDTH, NAME_WIDTH, VALUES_PER_LINE};
use std::fmt::Write as _;

impl C81Data {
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
pub(super) fn write_wrapped(out: &mut String, alpha_deg: Option<f64>, values: &[f64]) {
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
pub(super) fn format_field(v: f64) -> String {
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
