//! The interpolating tables built from validated C81 data: bilinear in angle of attack and
//! Mach number, with the angle wrapped into [-180, 180) deg.

use super::{C81Data, Coefficient, CoefficientGrid, MAX_BUCKETS};
use crate::model::airfoil::SectionCoefficients;
use crate::model::input::InputError;
use crate::model::scalar::Real;
use std::path::Path;

/// Finds, for an angle of attack, the table segment containing it in O(1): a uniform bucket
/// grid over the alpha range stores the segment at each bucket's start.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct AlphaIndex {
    start_deg: f64,
    buckets_per_deg: f64,
    segment_at_bucket: Vec<u32>,
}

impl AlphaIndex {
    pub(super) fn new(alpha_deg: &[f64]) -> Self {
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
    #[inline(always)]
    pub(super) fn segment(&self, alpha_deg: &[f64], a: f64) -> usize {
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

    #[inline(always)]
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

    #[inline(always)]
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
    #[inline(always)]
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
    #[inline(always)]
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
#[inline(always)]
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
