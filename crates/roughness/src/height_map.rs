//! The [`HeightMap`] type: one crack-surface height per `(x, y)` column.

use serde::{Deserialize, Serialize};

use crate::error::RoughnessError;

/// A single-valued crack surface `h(x, y)` on an `lx × ly` grid.
///
/// Values are stored x-major: the height of column `(x, y)` is
/// `values[x * ly + y]`, matching the nested `heights[x][y]` layout (outer
/// index x) used by beamfrac's JSON files. Every height is finite and both
/// dimensions are at least 1; the constructors check this.
///
/// A height map holds exactly one height per column, so overhangs must
/// already be removed. [`HeightMap::from_occupancy`] does that for a
/// column-wise occupancy ("the first occupied site met moving down from
/// the top").
///
/// With serde the map (de)serialises as `{"heights": [[...], ...]}`
/// (`heights[x][y]`); deserialisation validates like [`HeightMap::from_nested`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NestedRepr", into = "NestedRepr")]
pub struct HeightMap {
    lx: usize,
    ly: usize,
    values: Vec<f64>,
}

/// Serde representation: the nested `heights[x][y]` array.
#[derive(Serialize, Deserialize)]
struct NestedRepr {
    heights: Vec<Vec<f64>>,
}

impl TryFrom<NestedRepr> for HeightMap {
    type Error = RoughnessError;
    fn try_from(repr: NestedRepr) -> Result<Self, Self::Error> {
        HeightMap::from_nested(&repr.heights)
    }
}

impl From<HeightMap> for NestedRepr {
    fn from(map: HeightMap) -> Self {
        NestedRepr {
            heights: map.to_nested(),
        }
    }
}

impl HeightMap {
    /// Builds a map from x-major values: `values[x * ly + y]` is `h(x, y)`.
    ///
    /// # Errors
    /// [`RoughnessError::EmptyMap`] if a dimension is zero,
    /// [`RoughnessError::TooLarge`] if `lx * ly` overflows,
    /// [`RoughnessError::LengthMismatch`] if `values.len() != lx * ly`,
    /// [`RoughnessError::NonFiniteHeight`] for a NaN or infinite value.
    pub fn new(lx: usize, ly: usize, values: Vec<f64>) -> Result<Self, RoughnessError> {
        if lx == 0 || ly == 0 {
            return Err(RoughnessError::EmptyMap { lx, ly });
        }
        let expected = lx
            .checked_mul(ly)
            .ok_or(RoughnessError::TooLarge { lx, ly })?;
        if values.len() != expected {
            return Err(RoughnessError::LengthMismatch {
                lx,
                ly,
                expected,
                got: values.len(),
            });
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(RoughnessError::NonFiniteHeight {
                x: i / ly,
                y: i % ly,
                value: values[i],
            });
        }
        Ok(HeightMap { lx, ly, values })
    }

    /// Builds a map from nested rows `heights[x][y]` (outer index x).
    ///
    /// # Errors
    /// [`RoughnessError::EmptyMap`] if there are no rows or `heights[0]` is
    /// empty, [`RoughnessError::Ragged`] if rows differ in length, and the
    /// errors of [`HeightMap::new`].
    pub fn from_nested<R: AsRef<[f64]>>(heights: &[R]) -> Result<Self, RoughnessError> {
        let lx = heights.len();
        let ly = heights.first().map_or(0, |row| row.as_ref().len());
        if lx == 0 || ly == 0 {
            return Err(RoughnessError::EmptyMap { lx, ly });
        }
        let mut values = Vec::with_capacity(lx.saturating_mul(ly));
        for (x, row) in heights.iter().enumerate() {
            let row = row.as_ref();
            if row.len() != ly {
                return Err(RoughnessError::Ragged {
                    x,
                    expected: ly,
                    got: row.len(),
                });
            }
            values.extend_from_slice(row);
        }
        HeightMap::new(lx, ly, values)
    }

    /// Builds a map by evaluating `h(x, y)` on every column.
    ///
    /// # Errors
    /// As [`HeightMap::new`] (zero dimensions, non-finite values).
    pub fn from_fn(
        lx: usize,
        ly: usize,
        mut h: impl FnMut(usize, usize) -> f64,
    ) -> Result<Self, RoughnessError> {
        if lx == 0 || ly == 0 {
            return Err(RoughnessError::EmptyMap { lx, ly });
        }
        let n = lx
            .checked_mul(ly)
            .ok_or(RoughnessError::TooLarge { lx, ly })?;
        let mut values = Vec::with_capacity(n);
        for x in 0..lx {
            for y in 0..ly {
                values.push(h(x, y));
            }
        }
        HeightMap::new(lx, ly, values)
    }

    /// Builds a map from a column-wise occupancy on an `lx × ly × lz` grid,
    /// removing overhangs.
    ///
    /// For each column `(x, y)` the height is the largest `z` in `0..lz` with
    /// `occupied(x, y, z)`, i.e. the first occupied site met moving down from
    /// the top. Occupied sites below an empty gap (overhangs, detached
    /// islands seen from above) are ignored. Heights are the integer `z`
    /// index as `f64`.
    ///
    /// # Errors
    /// [`RoughnessError::EmptyGrid`] if a dimension is zero,
    /// [`RoughnessError::EmptyColumn`] for the first column (in x-major
    /// order) with no occupied site.
    pub fn from_occupancy(
        lx: usize,
        ly: usize,
        lz: usize,
        mut occupied: impl FnMut(usize, usize, usize) -> bool,
    ) -> Result<Self, RoughnessError> {
        if lx == 0 || ly == 0 || lz == 0 {
            return Err(RoughnessError::EmptyGrid { lx, ly, lz });
        }
        let n = lx
            .checked_mul(ly)
            .ok_or(RoughnessError::TooLarge { lx, ly })?;
        let mut values = Vec::with_capacity(n);
        for x in 0..lx {
            for y in 0..ly {
                let top = (0..lz)
                    .rev()
                    .find(|&z| occupied(x, y, z))
                    .ok_or(RoughnessError::EmptyColumn { x, y })?;
                values.push(top as f64);
            }
        }
        HeightMap::new(lx, ly, values)
    }

    /// Extent along x (number of sites of an X trace).
    pub fn lx(&self) -> usize {
        self.lx
    }

    /// Extent along y (number of sites of a Y trace).
    pub fn ly(&self) -> usize {
        self.ly
    }

    /// Number of columns, `lx * ly`.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always `false`: a valid height map has at least one column.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Height of column `(x, y)`.
    ///
    /// # Panics
    /// If `x >= lx` or `y >= ly`. Use [`HeightMap::try_get`] for a checked
    /// access.
    pub fn get(&self, x: usize, y: usize) -> f64 {
        assert!(
            x < self.lx && y < self.ly,
            "HeightMap::get({x}, {y}) out of bounds for a {} x {} map",
            self.lx,
            self.ly
        );
        self.values[x * self.ly + y]
    }

    /// Height of column `(x, y)`, or `None` if out of bounds.
    pub fn try_get(&self, x: usize, y: usize) -> Option<f64> {
        (x < self.lx && y < self.ly).then(|| self.values[x * self.ly + y])
    }

    /// The x-major values, `values()[x * ly + y] == get(x, y)`.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Consumes the map, returning the x-major values.
    pub fn into_values(self) -> Vec<f64> {
        self.values
    }

    /// The nested `heights[x][y]` form (outer index x).
    pub fn to_nested(&self) -> Vec<Vec<f64>> {
        self.values.chunks(self.ly).map(<[f64]>::to_vec).collect()
    }

    /// The X trace `h(·, y)` (length `lx`), for `y < ly`.
    ///
    /// # Panics
    /// If `y >= ly`.
    pub fn x_trace(&self, y: usize) -> impl ExactSizeIterator<Item = f64> + '_ {
        assert!(
            y < self.ly,
            "HeightMap::x_trace({y}) out of bounds for ly = {}",
            self.ly
        );
        self.values.iter().skip(y).step_by(self.ly).copied()
    }

    /// The Y trace `h(x, ·)` (length `ly`), for `x < lx`. Contiguous in memory.
    ///
    /// # Panics
    /// If `x >= lx`.
    pub fn y_trace(&self, x: usize) -> &[f64] {
        assert!(
            x < self.lx,
            "HeightMap::y_trace({x}) out of bounds for lx = {}",
            self.lx
        );
        &self.values[x * self.ly..(x + 1) * self.ly]
    }

    /// The map with x and y exchanged: `t.get(y, x) == self.get(x, y)`.
    pub fn transposed(&self) -> HeightMap {
        let (lx, ly) = (self.lx, self.ly);
        let mut values = Vec::with_capacity(self.values.len());
        for y in 0..ly {
            values.extend(self.values.iter().skip(y).step_by(ly).copied());
        }
        HeightMap {
            lx: ly,
            ly: lx,
            values,
        }
    }
}
