//! Measured data: a series CSV (lab data, or any run's output, which has the
//! same format) checked against what a rig needs and split into curves.
//! Every error names the file, the column and the value, so that the user
//! can fix the file.

use super::curve::{Curve, CurveKey};
use super::rig::{MainSampling, RigKind};
use crate::error::{InputError, InputResult};
use crate::math::Real;
use crate::output::{Channel, Series, unit_factor};
use serde::Serialize;
use std::path::Path;

/// A column read in another unit than the rig's and converted on reading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conversion {
    /// The column as found (`shear_stress_MPa`).
    pub column: String,
    /// The column it became (`shear_stress_kPa`).
    pub into: String,
    /// Value in `into` per value in `column`.
    pub factor: Real,
}

/// The curves of one measured file, in the rig's units.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredData {
    file: String,
    curves: Vec<Curve>,
    conversions: Vec<Conversion>,
}

impl MeasuredData {
    /// Reads `path` and checks it for `rig`. Rows are split into curves by
    /// `curve_column` (a column name such as `target_normal_stress_kPa`) or,
    /// when none is named, by the rig's default curve column if the file
    /// has it (see [`RigKind::default_curve_column`]).
    ///
    /// A run's `series.csv` reads the same way: that is how the simulated
    /// curves of `compare` are loaded, and how any run serves as measurement.
    ///
    /// A rig that declares a long format reads a file with its quantity
    /// column as one curve of the scenario's conditions, or one curve per
    /// value of the condition `curve_column` names ([`super::long_format`]).
    pub fn read(path: impl AsRef<Path>, rig: RigKind, curve_column: Option<&str>) -> InputResult<MeasuredData> {
        if let Some(format) = rig.long_format()
            && super::long_format::is_long_format(path.as_ref(), format)
        {
            let file = path.as_ref();
            let (curves, conversions) = super::long_format::read(file, rig, format, curve_column)?;
            for curve in &curves {
                validate_curve(rig, curve)?;
            }
            return Ok(MeasuredData { file: file.display().to_string(), curves, conversions });
        }
        let series = Series::read(path.as_ref())?;
        MeasuredData::from_series(path, &series, rig, curve_column)
    }

    /// Checks a series read from `file` (see [`MeasuredData::read`]).
    pub fn from_series(
        file: impl AsRef<Path>,
        series: &Series,
        rig: RigKind,
        curve_column: Option<&str>,
    ) -> InputResult<MeasuredData> {
        let file = file.as_ref();
        let available: Vec<String> = series.channels().iter().map(Channel::column).collect();
        if series.is_empty() {
            return Err(InputError::new(file, "", "the file has a header but no data rows"));
        }
        let mut conversions = Vec::new();
        let mut columns = Vec::new();
        for (wanted, _) in rig.channels() {
            if let Some(values) = in_unit(file, series, &wanted, &mut conversions)? {
                columns.push((wanted, values));
            }
        }
        let has = |wanted: &Channel| columns.iter().any(|(channel, _)| channel == wanted);
        let independent = [rig.independent()];
        let mains = rig.mains();
        for needed in [&independent[..], &mains] {
            if !needed.iter().any(has) {
                return Err(missing(file, rig, needed, &available));
            }
        }
        let curve_channel = match curve_column {
            Some(column) => {
                let channel = Channel::parse_column(column);
                if series.channel(&channel.name).is_none() {
                    return Err(InputError::new(
                        file,
                        format!("column '{column}'"),
                        format!(
                            "missing: it is named as the curve column; the file has columns {}",
                            quoted(&available)
                        ),
                    ));
                }
                Some(channel)
            }
            None => rig.default_curve_column().filter(|channel| series.channel(&channel.name).is_some()),
        };
        let keys = match curve_channel {
            Some(channel) => {
                let values =
                    in_unit(file, series, &channel, &mut conversions)?.expect("the curve column was found above");
                Some((channel, values))
            }
            None => None,
        };
        let repeats = series.channel(REPEAT).map(|(_, values)| values.to_vec());
        let curves = split(file, columns, keys, repeats);
        for curve in &curves {
            validate_curve(rig, curve)?;
        }
        if curves.iter().any(|c| c.repeat().is_some()) {
            validate_repeats(file, &curves)?;
        }
        Ok(MeasuredData { file: file.display().to_string(), curves, conversions })
    }

    /// Measured data built in code (synthetic measurements), checked as a
    /// file would be; `file` names it in messages and reports.
    pub fn from_curves(file: impl Into<String>, rig: RigKind, curves: Vec<Curve>) -> InputResult<MeasuredData> {
        let file = file.into();
        for (k, curve) in curves.iter().enumerate() {
            validate_curve(rig, curve)?;
            if curves[..k].iter().any(|c| same_key(c, curve) && c.repeat() == curve.repeat()) {
                return Err(InputError::new(
                    curve.source(),
                    "",
                    format!("two measured curves are both '{}'", curve.label()),
                ));
            }
        }
        Ok(MeasuredData { file, curves, conversions: Vec::new() })
    }

    pub fn file(&self) -> &str {
        &self.file
    }

    pub fn curves(&self) -> &[Curve] {
        &self.curves
    }

    /// The columns converted on reading.
    pub fn conversions(&self) -> &[Conversion] {
        &self.conversions
    }
}

/// The column that tells repeats of one test apart (dimensionless).
pub const REPEAT: &str = "repeat";

/// Checks a file's repeats: every curve repeated, as often as the others,
/// its repeats of equal length (the same test recorded alike).
fn validate_repeats(file: &Path, curves: &[Curve]) -> InputResult<()> {
    let mut groups: Vec<Vec<&Curve>> = Vec::new();
    for curve in curves {
        match groups.iter_mut().find(|g| same_key(g[0], curve)) {
            Some(group) => group.push(curve),
            None => groups.push(vec![curve]),
        }
    }
    let name = |group: &[&Curve]| {
        group[0].key().map_or_else(|| "the file's curve".to_string(), |k| format!("the curve {}", k.label()))
    };
    if groups.iter().all(|g| g.len() == 1) {
        let value = curves[0].repeat().unwrap_or_default();
        return Err(InputError::new(
            file,
            format!("column '{REPEAT}'"),
            format!(
                "every curve has one repeat (value {value}): a repeat column tells several repeats of a test \
                 apart, so it needs at least two; remove the column, or add the other repeats"
            ),
        ));
    }
    for group in &groups {
        if group.len() != groups[0].len() {
            return Err(InputError::new(
                file,
                format!("column '{REPEAT}'"),
                format!(
                    "{} has {} repeats, {} has {}: every curve needs the same number of repeats",
                    name(group),
                    group.len(),
                    name(&groups[0]),
                    groups[0].len()
                ),
            ));
        }
        if let Some(other) = group.iter().find(|c| c.len() != group[0].len()) {
            return Err(InputError::new(
                file,
                format!("column '{REPEAT}'"),
                format!(
                    "repeats of unequal length in {}: repeat {} has {} rows, repeat {} has {}; \
                     repeats of one test must be recorded alike (the same rows)",
                    name(group),
                    group[0].repeat().unwrap_or_default(),
                    group[0].len(),
                    other.repeat().unwrap_or_default(),
                    other.len()
                ),
            ));
        }
    }
    Ok(())
}

/// Whether two curves carry the same key (or both none).
pub(super) fn same_key(a: &Curve, b: &Curve) -> bool {
    match (a.key(), b.key()) {
        (Some(a), Some(b)) => a.matches(b),
        (None, None) => true,
        _ => false,
    }
}

/// Checks what every compared curve must satisfy: the rig's independent
/// variable and a main channel, finite values (whole cycles up to the
/// rig's [`MainSampling::WholeCycles`] bound), at least two rows and an
/// independent variable that advances and never decreases (rows at equal
/// abscissa are fine: a run holds still while it applies the normal load).
pub(super) fn validate_curve(rig: RigKind, curve: &Curve) -> InputResult<()> {
    let file = curve.source();
    let available: Vec<String> = curve.channels().map(Channel::column).collect();
    let independent = rig.independent();
    let Some(x) = curve.values(&independent) else {
        return Err(missing(file, rig, &[independent], &available));
    };
    let mains = rig.mains();
    if !mains.iter().any(|c| curve.values(c).is_some()) {
        return Err(missing(file, rig, &mains, &available));
    }
    for channel in curve.channels() {
        let values = curve.values(channel).expect("listed channel");
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(InputError::new(
                file,
                format!("data row {}, column '{}'", curve.row(k), channel.column()),
                format!("value {} is not a finite number", values[k]),
            ));
        }
    }
    let column = independent.column();
    if let MainSampling::WholeCycles { max, .. } = rig.main_sampling()
        && let Some(k) = x.iter().position(|&n| n > max)
    {
        return Err(InputError::new(
            file,
            format!("data row {}, column '{column}'", curve.row(k)),
            format!(
                "value {:?} is past the largest cycle compared, {:e}: the settlement is compared at every whole cycle",
                x[k], max
            ),
        ));
    }
    let in_curve =
        curve.key().map_or_else(String::new, |key| format!(" in the curve {} = {}", key.channel.column(), key.value));
    if curve.len() < 2 {
        return Err(InputError::new(
            file,
            format!("column '{column}'"),
            format!("{} value(s){in_curve}: a curve needs at least 2 rows", curve.len()),
        ));
    }
    if let Some(k) = (1..x.len()).find(|&k| x[k] < x[k - 1]) {
        return Err(InputError::new(
            file,
            format!("data row {}, column '{column}'", curve.row(k)),
            format!(
                "{} falls from {} (data row {}) to {}{in_curve}: the independent variable \
                 must not decrease within a curve (sort the rows, or tell curves apart \
                 with a curve column)",
                independent.name,
                x[k - 1],
                curve.row(k - 1),
                x[k],
            ),
        ));
    }
    if x[x.len() - 1] <= x[0] {
        return Err(InputError::new(
            file,
            format!("column '{column}'"),
            format!("{} stays at {}{in_curve}: the independent variable must advance", independent.name, x[0]),
        ));
    }
    Ok(())
}

/// The values of `wanted` in its own unit, converted when the file has the
/// channel in another unit of the same dimension; None when it is absent.
fn in_unit(
    file: &Path,
    series: &Series,
    wanted: &Channel,
    conversions: &mut Vec<Conversion>,
) -> InputResult<Option<Vec<Real>>> {
    let Some((found, values)) = series.channel(&wanted.name) else {
        return Ok(None);
    };
    if found.unit == wanted.unit {
        return Ok(Some(values.to_vec()));
    }
    let Some(factor) = unit_factor(&found.unit, &wanted.unit) else {
        let found_unit =
            if found.unit.is_empty() { "has no unit".to_string() } else { format!("is in {}", found.unit) };
        let wanted_unit = if wanted.unit.is_empty() {
            "is dimensionless".to_string()
        } else {
            format!("is compared in {}", wanted.unit)
        };
        return Err(InputError::new(
            file,
            format!("column '{}'", found.column()),
            format!(
                "channel '{}' {wanted_unit} (column '{}'), but this column {found_unit}, \
                 which does not convert to it",
                wanted.name,
                wanted.column()
            ),
        ));
    };
    conversions.push(Conversion { column: found.column(), into: wanted.column(), factor });
    Ok(Some(values.iter().map(|v| v * factor).collect()))
}

/// The error for a curve that lacks all of `wanted` (one channel, or the
/// alternatives of a main channel), listing what it has.
fn missing(file: impl AsRef<Path>, rig: RigKind, wanted: &[Channel], available: &[String]) -> InputError {
    let names: Vec<String> = wanted.iter().map(Channel::column).collect();
    let needs = if wanted.len() == 1 { "it" } else { "one of them" };
    // A known name with an unknown unit suffix reads as a dimensionless
    // channel of another name: say so rather than leave the user puzzled.
    let unknown_units: Vec<String> = available
        .iter()
        .filter(|column| wanted.iter().any(|c| column.starts_with(&format!("{}_", c.name))))
        .map(|column| format!(" ('{column}' has a unit that ballast does not know)"))
        .collect();
    InputError::new(
        file,
        format!("column {}", names.iter().map(|n| format!("'{n}'")).collect::<Vec<_>>().join(" or ")),
        format!(
            "missing: a {} curve needs {needs}; the file has columns {}{}",
            rig.title(),
            quoted(available),
            unknown_units.concat()
        ),
    )
}

fn quoted(columns: &[String]) -> String {
    columns.iter().map(|c| format!("'{c}'")).collect::<Vec<_>>().join(", ")
}

/// Splits rows into curves by their key value and repeat, in order of first
/// appearance (rows of a curve need not be adjacent); one curve without key
/// when there is no curve column and no repeat column.
fn split(
    file: &Path,
    columns: Vec<(Channel, Vec<Real>)>,
    keys: Option<(Channel, Vec<Real>)>,
    repeats: Option<Vec<Real>>,
) -> Vec<Curve> {
    let source = file.display().to_string();
    let rows = columns[0].1.len();
    let key_of = |k: usize| keys.as_ref().map(|(_, values)| values[k]);
    let repeat_of = |k: usize| repeats.as_ref().map(|values| values[k]);
    // (key, repeat) of each curve, with its rows.
    type Group = ((Option<Real>, Option<Real>), Vec<usize>);
    let mut groups: Vec<Group> = Vec::new();
    for k in 0..rows {
        let id = (key_of(k), repeat_of(k));
        match groups.iter_mut().find(|(g, _)| *g == id) {
            Some((_, indices)) => indices.push(k),
            None => groups.push((id, vec![k])),
        }
    }
    groups
        .into_iter()
        .map(|((value, repeat), indices)| {
            let picked = columns
                .iter()
                .map(|(channel, values)| (channel.clone(), indices.iter().map(|&k| values[k]).collect()))
                .collect();
            let key =
                value.zip(keys.as_ref()).map(|(value, (channel, _))| CurveKey { channel: channel.clone(), value });
            let rows = indices.iter().map(|k| k + 1).collect();
            Curve::from_rows(source.clone(), key, repeat, rows, picked)
        })
        .collect()
}
