//! Long-format measured files: one row per quantity and abscissa, as the
//! digitized lab series are published (`quantity,confining_pressure_kPa,
//! ...,load_cycles,strain`). A rig that declares a [`LongFormat`] reads
//! such a file as it is:
//!
//! - each row's `quantity` names the channel its value is (the rig's
//!   mapping; an unknown quantity is an error listing those it reads);
//! - the value column's unit is its suffix (`strain`: none, a fraction),
//!   converted to the channel's unit;
//! - condition columns select the rows of the scenario's conditions (its
//!   frequency, confining pressure ...): other rows are left out, and a
//!   file with none at them is an error naming the values it has;
//! - or one condition column, named as the curve column, splits the rows
//!   into one curve per value (the 5 Hz and 20 Hz curves of one file), each
//!   keyed by it, for a rig whose curve key is that column: each curve is
//!   then run at its own value;
//! - the main quantity's rows make the curve; every other quantity is read
//!   at the main quantity's abscissae by linear interpolation in log10 of
//!   the abscissa (the series are digitized on log-spaced cycle grids), and
//!   must cover them.
//!
//! Errors name the file, the line, the column and the value.

use super::curve::Curve;
use super::measured::Conversion;
use super::rig::{LongFormat, RigKind};
use crate::error::{InputError, InputResult};
use crate::math::Real;
use crate::output::{Channel, unit_factor};
use std::path::Path;

/// The lines of a CSV with their numbers, blank and `#` lines skipped.
fn lines(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.trim_start_matches('\u{feff}')
        .lines()
        .enumerate()
        .map(|(k, line)| (k + 1, line.trim()))
        .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'))
        .map(|(k, line)| (k, line.split(',').map(|f| f.trim().trim_matches('"')).collect()))
}

/// Whether the file at `path` is in the rig's long format: its header has
/// the quantity column.
pub fn is_long_format(path: &Path, format: &LongFormat) -> bool {
    let Ok(text) = std::fs::read_to_string(path) else { return false };
    lines(&text).next().is_some_and(|(_, header)| header.contains(&format.quantity))
}

struct Row {
    line: usize,
    quantity: usize,
    x: Real,
    value: Real,
    /// The curve column's value, where the rows are split by one.
    key: Option<Real>,
}

/// Reads the curve of the scenario's conditions from a long-format file;
/// with `curve_column` (one of its condition columns), one curve per value
/// of that column, at the scenario's other conditions.
pub fn read(
    path: &Path,
    rig: RigKind,
    format: &LongFormat,
    curve_column: Option<&str>,
) -> InputResult<(Vec<Curve>, Vec<Conversion>)> {
    let text = std::fs::read_to_string(path).map_err(|e| InputError::new(path, "", format!("cannot read: {e}")))?;
    let mut lines = lines(&text);
    let Some((header_line, header)) = lines.next() else {
        return Err(InputError::new(path, "line 1", "the file is empty: expected a header line"));
    };
    let column = |name: &str| -> InputResult<usize> {
        header.iter().position(|c| *c == name).ok_or_else(|| {
            InputError::new(
                path,
                format!("line {header_line}, column '{name}'"),
                format!(
                    "missing: the {} rig reads a long-format file with columns '{}' (quantity), '{}' (value), '{}' \
                     (independent) and the conditions {}; the file has {}",
                    rig.title(),
                    format.quantity,
                    format.value,
                    format.independent,
                    format.conditions.iter().map(|(c, _)| format!("'{c}'")).collect::<Vec<_>>().join(", "),
                    header.iter().map(|c| format!("'{c}'")).collect::<Vec<_>>().join(", ")
                ),
            )
        })
    };
    let (q_col, v_col, x_col) = (column(format.quantity)?, column(format.value)?, column(format.independent)?);
    if let Some(name) = curve_column
        && !format.conditions.iter().any(|(c, _)| *c == name)
    {
        return Err(InputError::new(
            path,
            format!("column '{name}'"),
            format!(
                "is named as the curve column, but a long-format file's curves are split by one of its condition \
                 columns: {}",
                format.conditions.iter().map(|(c, _)| format!("'{c}'")).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    let key_col = curve_column.map(column).transpose()?;
    let conditions: Vec<(usize, &str, Real)> = format
        .conditions
        .iter()
        .filter(|(c, _)| Some(*c) != curve_column)
        .map(|(c, v)| Ok((column(c)?, *c, *v)))
        .collect::<InputResult<_>>()?;
    // The value column's unit, converted into each quantity's channel.
    let value_unit = Channel::parse_column(format.value).unit;
    let mut conversions = Vec::new();
    let mut factors = Vec::new();
    for (name, declared) in format.quantities {
        let Some(f) = unit_factor(&value_unit, declared.unit) else {
            return Err(InputError::new(
                path,
                format!("line {header_line}, column '{}'", format.value),
                format!(
                    "its unit '{value_unit}' does not convert to {}'s unit '{}' (the quantity '{name}')",
                    declared.name, declared.unit
                ),
            ));
        };
        if f != 1.0 {
            conversions.push(Conversion {
                column: format!("{} ({name})", format.value),
                into: declared.channel().column(),
                factor: f,
            });
        }
        factors.push(f);
    }
    let number = |line: usize, fields: &[&str], k: usize| -> InputResult<Real> {
        fields[k].parse::<Real>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
            InputError::new(
                path,
                format!("line {line}, column '{}'", header[k]),
                format!("value '{}' is not a finite number", fields[k]),
            )
        })
    };
    let mut rows = Vec::new();
    // Each condition's values that no selected row had, for the message.
    let mut seen: Vec<Vec<Real>> = vec![Vec::new(); conditions.len()];
    for (line, fields) in lines {
        if fields.len() != header.len() {
            return Err(InputError::new(
                path,
                format!("line {line}"),
                format!("{} values, but the header (line {header_line}) has {} columns", fields.len(), header.len()),
            ));
        }
        let quantity = format.quantities.iter().position(|(q, _)| *q == fields[q_col]).ok_or_else(|| {
            InputError::new(
                path,
                format!("line {line}, column '{}'", format.quantity),
                format!(
                    "value '{}' is not a quantity the {} rig reads; allowed: {}",
                    fields[q_col],
                    rig.title(),
                    format.quantities.iter().map(|(q, _)| format!("'{q}'")).collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
        let x = number(line, &fields, x_col)?;
        let value = number(line, &fields, v_col)? * factors[quantity];
        let mut selected = true;
        for (k, (c, _, wanted)) in conditions.iter().enumerate() {
            let v = number(line, &fields, *c)?;
            if !seen[k].contains(&v) {
                seen[k].push(v);
            }
            selected &= (v - wanted).abs() <= 1e-9 * wanted.abs().max(v.abs()).max(1.0);
        }
        if selected {
            let key = key_col.map(|k| number(line, &fields, k)).transpose()?;
            rows.push(Row { line, quantity, x, value, key });
        }
    }
    if rows.is_empty() {
        let conditions: Vec<String> = conditions
            .iter()
            .zip(&seen)
            .map(|((_, name, wanted), had)| {
                format!(
                    "{name} = {wanted} (the file has {})",
                    had.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ")
                )
            })
            .collect();
        return Err(InputError::new(
            path,
            format!("column '{}'", format.quantity),
            format!("no row is at the scenario's conditions: {}", conditions.join("; ")),
        ));
    }
    let mut keys: Vec<Option<Real>> = Vec::new();
    for r in &rows {
        if !keys.contains(&r.key) {
            keys.push(r.key);
        }
    }
    let key_channel = curve_column.map(Channel::parse_column);
    let curves = keys
        .into_iter()
        .map(|key| {
            let own: Vec<&Row> = rows.iter().filter(|r| r.key == key).collect();
            let curve = curve_of(path, rig, format, header_line, &own)?;
            Ok(match (&key_channel, key) {
                (Some(channel), Some(value)) => curve.with_key(channel.clone(), value),
                _ => curve,
            })
        })
        .collect::<InputResult<Vec<Curve>>>()?;
    Ok((curves, conversions))
}

/// One curve from its rows: the main quantity's rows, and every other
/// quantity read at their abscissae.
fn curve_of(path: &Path, rig: RigKind, format: &LongFormat, header_line: usize, rows: &[&Row]) -> InputResult<Curve> {
    let channel = |q: usize| format.quantities[q].1.channel();
    let mains = rig.mains();
    let Some(main) =
        (0..format.quantities.len()).find(|&q| mains.contains(&channel(q)) && rows.iter().any(|r| r.quantity == q))
    else {
        return Err(InputError::new(
            path,
            format!("column '{}'", format.quantity),
            format!(
                "no row of a main quantity at the scenario's conditions: the {} rig's main channel is {}",
                rig.title(),
                mains.iter().map(Channel::column).collect::<Vec<_>>().join(" or ")
            ),
        ));
    };
    let of = |q: usize| rows.iter().copied().filter(move |r| r.quantity == q);
    let x: Vec<Real> = of(main).map(|r| r.x).collect();
    let mut columns = vec![(rig.independent(), x.clone()), (channel(main), of(main).map(|r| r.value).collect())];
    for q in (0..format.quantities.len()).filter(|&q| q != main) {
        let own: Vec<&Row> = of(q).collect();
        if own.is_empty() {
            continue;
        }
        columns.push((channel(q), at_main_abscissae(path, format, &own, &of(main).collect::<Vec<_>>())?));
    }
    let data_rows = of(main).map(|r| r.line - header_line).collect();
    Ok(Curve::from_rows(path.display().to_string(), None, None, data_rows, columns))
}

/// A quantity's values at the main rows' abscissae, linear in log10 x.
fn at_main_abscissae(path: &Path, format: &LongFormat, own: &[&Row], main: &[&Row]) -> InputResult<Vec<Real>> {
    let at = |r: &Row| format!("line {}, column '{}'", r.line, format.independent);
    for (k, r) in own.iter().enumerate() {
        if r.x <= 0.0 {
            return Err(InputError::new(
                path,
                at(r),
                format!("value {} is not > 0: the quantities are read at each other's abscissae in log10", r.x),
            ));
        }
        if k > 0 && r.x < own[k - 1].x {
            return Err(InputError::new(
                path,
                at(r),
                format!(
                    "value {} falls from {} (line {}): sort each quantity's rows",
                    r.x,
                    own[k - 1].x,
                    own[k - 1].line
                ),
            ));
        }
    }
    let (lo, hi) = (own[0].x, own[own.len() - 1].x);
    main.iter()
        .map(|m| {
            if m.x < lo || m.x > hi {
                return Err(InputError::new(
                    path,
                    at(m),
                    format!(
                        "value {} lies outside {lo} to {hi}, where '{}' has values: every quantity must cover the \
                         main quantity's abscissae",
                        m.x, format.quantity
                    ),
                ));
            }
            let j = own.partition_point(|r| r.x < m.x).max(1).min(own.len() - 1);
            let (a, b) = (own[j - 1], own[j]);
            if b.x == a.x {
                return Ok(b.value);
            }
            let s = (m.x.log10() - a.x.log10()) / (b.x.log10() - a.x.log10());
            Ok(a.value + s * (b.value - a.value))
        })
        .collect()
}
