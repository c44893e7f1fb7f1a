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

//!
//! # Rooms
//! - this module: the data ([`C81Data`], [`CoefficientGrid`]) and its validation;
//! - `read`: [`C81Data::parse`];
//! - `write`: [`C81Data::to_c81_string`];
//! - `table`: the interpolating [`C81Table`] and [`CoefficientTable`].

mod read;
mod table;
mod write;

pub use table::{C81Table, CoefficientTable, wrap_deg};

use crate::model::input::{InputError, Validator};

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
}

#[cfg(test)]
mod tests {
    use super::read::parse_number;
    use super::table::AlphaIndex;
    use super::write::format_field;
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
