//! One curve of a rig test: a run's series, or the rows of a measured file
//! that share a curve-column value, with its channels in the rig's units.

use crate::math::Real;
use crate::output::{Channel, unit_factor};

/// The curve-column value that identifies a curve (`target_normal_stress_kPa`
/// = 200): a simulated curve is compared with the measured one of equal key.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveKey {
    pub channel: Channel,
    pub value: Real,
}

impl CurveKey {
    /// `200 kPa`, or `specimen 2` for a dimensionless curve column.
    pub fn label(&self) -> String {
        if self.channel.unit.is_empty() {
            format!("{} {}", self.channel.name, self.value)
        } else {
            format!("{} {}", self.value, self.channel.unit)
        }
    }

    /// Whether `other` names the same curve: same channel, and values equal
    /// after unit conversion up to rounding (100 kPa read as 0.1 MPa).
    pub fn matches(&self, other: &CurveKey) -> bool {
        let Some(factor) = (self.channel.name == other.channel.name)
            .then(|| unit_factor(&other.channel.unit, &self.channel.unit))
            .flatten()
        else {
            return false;
        };
        let value = other.value * factor;
        (value - self.value).abs() <= 1e-9 * self.value.abs().max(value.abs()).max(1.0)
    }
}

/// Columns of one curve; every column has one value per row.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    source: String,
    key: Option<CurveKey>,
    /// Which repeat of the test this is, in a file that holds several
    /// (its `repeat` column); None in a file without one.
    repeat: Option<Real>,
    /// Data row (1 = first row after the header) of each value in `source`.
    rows: Vec<usize>,
    columns: Vec<(Channel, Vec<Real>)>,
}

impl Curve {
    /// A curve built in code; `source` names it in messages. Values must be
    /// in the rig's units (see [`super::RigKind::channels`]).
    ///
    /// Panics when the columns differ in length: curves are made by code here.
    pub fn new(source: impl Into<String>, columns: Vec<(Channel, Vec<Real>)>) -> Curve {
        let len = columns.first().map_or(0, |(_, values)| values.len());
        assert!(columns.iter().all(|(_, values)| values.len() == len), "curve columns differ in length");
        Curve { source: source.into(), key: None, repeat: None, rows: (1..=len).collect(), columns }
    }

    /// The rows `rows` (data rows of the file, 1-based) of a file's columns.
    pub(super) fn from_rows(
        source: String,
        key: Option<CurveKey>,
        repeat: Option<Real>,
        rows: Vec<usize>,
        columns: Vec<(Channel, Vec<Real>)>,
    ) -> Curve {
        Curve { source, key, repeat, rows, columns }
    }

    /// The same curve identified by `channel` = `value`: a run whose series
    /// lacks the curve column gets its key from its scenario.
    pub fn with_key(mut self, channel: Channel, value: Real) -> Curve {
        self.key = Some(CurveKey { channel, value });
        self
    }

    pub fn source(&self) -> &str {
        &self.source
    }

    pub fn key(&self) -> Option<&CurveKey> {
        self.key.as_ref()
    }

    /// The same curve without its key: a run compared with a file of one
    /// curve that names no key.
    pub fn without_key(mut self) -> Curve {
        self.key = None;
        self
    }

    /// The repeat this curve is, in a file of repeated tests.
    pub fn repeat(&self) -> Option<Real> {
        self.repeat
    }

    /// `200 kPa`, `200 kPa, repeat 2`, or "" for the one curve of a file
    /// without curve or repeat column.
    pub fn label(&self) -> String {
        let key = self.key.as_ref().map_or_else(String::new, CurveKey::label);
        match (self.repeat, key.is_empty()) {
            (None, _) => key,
            (Some(r), true) => format!("repeat {r}"),
            (Some(r), false) => format!("{key}, repeat {r}"),
        }
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Data row of the `k`-th value in the source file.
    pub fn row(&self, k: usize) -> usize {
        self.rows[k]
    }

    pub fn channels(&self) -> impl Iterator<Item = &Channel> {
        self.columns.iter().map(|(channel, _)| channel)
    }

    /// Values of `channel` (name and unit both equal).
    pub fn values(&self, channel: &Channel) -> Option<&[Real]> {
        self.columns.iter().find(|(c, _)| c == channel).map(|(_, values)| values.as_slice())
    }
}
