//! The state layout: the one place that says which state is where, with its name and unit.
//!
//! The first-order state of the coupled system is `x = [q, q', lambda]`: the second-order
//! coordinates `q` (rotor multi-blade coordinates, then wing coordinates), their rates with
//! respect to the azimuth `psi = Omega t`, then the first-order inflow states. Every state has
//! a name (`beta_1c`, `wing.q2`, `inflow.alpha_2^1`, `d/dpsi beta_1c`) that mode tables,
//! participation factors and exports use.

use serde::{Deserialize, Serialize};

/// What physical group a coordinate belongs to (used to label modes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoordinateKind {
    /// Blade flap in multi-blade coordinates (rad).
    Flap,
    /// Blade lag in multi-blade coordinates (rad).
    Lag,
    /// Wing coordinate (translations scaled by the rotor radius, rotations in rad).
    Wing,
    /// Inflow state (nondimensional, by Omega R).
    Inflow,
}

/// One coordinate of the layout.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Coordinate {
    /// State name, e.g. `beta_1c`, `xi_0`, `wing.q1`, `inflow.alpha_1^0`.
    pub name: String,
    /// Physical group.
    pub kind: CoordinateKind,
    /// SI units per unit of this state (R for wing translations, 1 for angles).
    pub si_per_unit: f64,
    /// Unit of the SI value (`rad`, `m`, `-`).
    pub si_unit: String,
}

/// The layout of the first-order state `x = [q, q', lambda]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateLayout {
    /// Second-order coordinates: rotor flap MBC, rotor lag MBC, wing.
    pub second_order: Vec<Coordinate>,
    /// First-order coordinates: inflow.
    pub first_order: Vec<Coordinate>,
    /// Index of the first flap coordinate in `q` and their count.
    pub flap: (usize, usize),
    /// Index of the first lag coordinate in `q` and their count.
    pub lag: (usize, usize),
    /// Index of the first wing coordinate in `q` and their count.
    pub wing: (usize, usize),
}

impl StateLayout {
    /// Builds the layout from the rotor's multi-blade coordinate suffixes (`0`, `1c`, `1s`, ...,
    /// `d`), which rotor DOFs are active, the wing's coordinates and the inflow states.
    #[must_use]
    pub fn new(
        mbc_suffixes: &[String],
        flap_active: bool,
        lag_active: bool,
        wing: Vec<Coordinate>,
        inflow: Vec<Coordinate>,
    ) -> Self {
        let mut second = Vec::new();
        let flap_start = second.len();
        if flap_active {
            for s in mbc_suffixes {
                second.push(Coordinate {
                    name: format!("beta_{s}"),
                    kind: CoordinateKind::Flap,
                    si_per_unit: 1.0,
                    si_unit: "rad".into(),
                });
            }
        }
        let flap = (flap_start, second.len() - flap_start);
        let lag_start = second.len();
        if lag_active {
            for s in mbc_suffixes {
                second.push(Coordinate {
                    name: format!("xi_{s}"),
                    kind: CoordinateKind::Lag,
                    si_per_unit: 1.0,
                    si_unit: "rad".into(),
                });
            }
        }
        let lag = (lag_start, second.len() - lag_start);
        let wing_start = second.len();
        let wing_count = wing.len();
        second.extend(wing);
        Self {
            second_order: second,
            first_order: inflow,
            flap,
            lag,
            wing: (wing_start, wing_count),
        }
    }

    /// Number of second-order coordinates `q`.
    #[must_use]
    pub fn n_second(&self) -> usize {
        self.second_order.len()
    }

    /// Number of first-order (inflow) states.
    #[must_use]
    pub fn n_first(&self) -> usize {
        self.first_order.len()
    }

    /// Size of the first-order state `x = [q, q', lambda]`.
    #[must_use]
    pub fn n_states(&self) -> usize {
        2 * self.n_second() + self.n_first()
    }

    /// Index of the rate of second-order coordinate `i` in `x`.
    #[must_use]
    pub fn rate_index(&self, i: usize) -> usize {
        self.n_second() + i
    }

    /// Index of inflow state `j` in `x`.
    #[must_use]
    pub fn inflow_index(&self, j: usize) -> usize {
        2 * self.n_second() + j
    }

    /// Names of all states of `x`, in order.
    #[must_use]
    pub fn state_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.second_order.iter().map(|c| c.name.clone()).collect();
        names.extend(
            self.second_order
                .iter()
                .map(|c| format!("d/dpsi {}", c.name)),
        );
        names.extend(self.first_order.iter().map(|c| c.name.clone()));
        names
    }

    /// The coordinate a state of `x` belongs to (rates map to their coordinate).
    #[must_use]
    pub fn coordinate_of_state(&self, state: usize) -> &Coordinate {
        let n = self.n_second();
        if state < n {
            &self.second_order[state]
        } else if state < 2 * n {
            &self.second_order[state - n]
        } else {
            &self.first_order[state - 2 * n]
        }
    }

    /// Index of the second-order coordinate named `name`.
    #[must_use]
    pub fn find(&self, name: &str) -> Option<usize> {
        self.second_order.iter().position(|c| c.name == name)
    }
}
