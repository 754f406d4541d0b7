//! What a rig declares for a comparison with measurements: its channels
//! with their roles, the loading a curve key sets, how its main curve is
//! taken, its phases and its own metrics. The rigs declare it
//! ([`crate::rig::RigContract::comparison`]); [`RigKind`] is the handle into
//! the rig registry that `compare` and `diagnose` read it through, so
//! neither knows any rig by name.

use super::curve::Curve;
use crate::curve::interpolate;
use crate::math::Real;
use crate::output::Channel;
use serde::{Serialize, Serializer};
use std::fmt;

/// What a channel is for in a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The abscissa the curves are aligned on; it must not decrease.
    Independent,
    /// The compared quantity; a curve needs one of the rig's main channels
    /// (the first one it has wins).
    Main,
    /// Compared point by point when both sides have it.
    Compared,
    /// Read (and converted) for a metric, not compared as a curve.
    Context,
}

/// A channel as a rig declares it: its name and the unit a comparison
/// works in (empty: dimensionless). Plain data, so a declaration is a
/// constant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Declared {
    pub name: &'static str,
    pub unit: &'static str,
}

impl Declared {
    pub const fn new(name: &'static str, unit: &'static str) -> Declared {
        Declared { name, unit }
    }

    pub fn channel(self) -> Channel {
        Channel::new(self.name, self.unit)
    }
}

/// The loading one run per measured curve takes from the curve's key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurveKeySetting {
    /// The column that tells a file's curves apart when none is named
    /// (`target_normal_stress_kPa`).
    pub column: Declared,
    /// The scenario setting a key sets (`rig.normal_stress_kpa`), and the unit it takes.
    pub setting: &'static str,
    pub unit: &'static str,
    /// The measured channel that must agree with the scenario's setting in
    /// a file of one curve without a key (`normal_stress_kPa`); None where
    /// a lab file records none (a cyclic cell's frequency).
    pub measured: Option<Declared>,
}

/// How the main curve is taken from a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MainSampling {
    /// As sampled.
    AsSampled,
    /// The main channel at each whole value N of the independent variable
    /// (a cycle count), named `column`, so that a trace sampled many times
    /// a cycle and a lab file of one row per cycle compare alike. `max`
    /// bounds N: the curve holds a point per whole cycle, so a cycle
    /// column of 1e308 would ask for more memory than there is.
    WholeCycles { column: Declared, max: Real },
}

/// A phase of a rig's main curve, measured alike on both curves with
/// windows the measured curve sets ([`super::phases`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// The least-squares slope from the start to where the smoothed
    /// measured curve reaches 30 % of its rise to its peak.
    Stiffness { name: &'static str, unit: &'static str },
    /// The peak of the smoothed curve.
    Peak { name: &'static str, unit: &'static str },
    /// The mean over the last [`super::phases::RESIDUAL_FRACTION`] of the
    /// range, when that lies past the measured peak (a residual).
    Residual { name: &'static str, unit: &'static str },
    /// The net change of the rig's secondary channel between the smoothed
    /// ends, relative to the smoothed measured range (the net value of a
    /// contract-then-dilate curve can be near zero).
    SecondaryChange { name: &'static str, unit: &'static str },
    /// The mean between two abscissae (`from` None: from the start, at 0
    /// or later), where the curves reach `to`.
    MeanBetween { name: &'static str, unit: &'static str, from: Option<Real>, to: Real },
    /// The smoothed value (half-width `half_width`) at the last sample at
    /// or before `at`, named with that sample's abscissa (`{name} 10`).
    ValueBy { name: &'static str, unit: &'static str, at: Real, half_width: Real },
    /// The slope against log10 of the abscissa over the later half of the
    /// range (from 1 up), where it has three samples or more.
    LogSlope { name: &'static str, unit: &'static str },
}

/// A metric of a rig's own, beside the phases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Metric {
    /// The normal stress at the main curve's peak, for the Mohr–Coulomb
    /// envelope: this channel there, or else the curve key when it is a stress.
    PeakNormalStress { channel: Declared },
    /// LRF3.5 of the main curves ([`crate::curve::lrf35`]).
    Lrf35,
    /// The main curve's error by cycle range ([`super::metrics::settlement_by_cycle_range`]).
    CycleRanges,
}

/// How the rig reads a long-format measured file (one row per quantity
/// and abscissa, [`super::long_format`]): which column names each row's
/// quantity, which holds its value (its unit from its suffix; none: a
/// fraction) and which the independent variable; the channel each quantity
/// value is; and the condition columns with the value the scenario runs at
/// (in the column's unit), which select the rows compared.
#[derive(Debug, PartialEq)]
pub struct LongFormat {
    pub quantity: &'static str,
    pub value: &'static str,
    pub independent: &'static str,
    pub quantities: &'static [(&'static str, Declared)],
    pub conditions: &'static [(&'static str, Real)],
}

/// Everything a rig declares for a comparison.
#[derive(Debug, PartialEq)]
pub struct Comparable {
    /// The rig in words, for messages (`direct shear`).
    pub title: &'static str,
    /// Every channel the rig compares or reads, with its role (one
    /// independent; main channels preferred first).
    pub channels: &'static [(Declared, Role)],
    /// A second curve read beside the main one, in the phases and the
    /// diagnosis's features (the direct shear's vertical displacement).
    pub secondary: Option<Declared>,
    pub curve_key: Option<CurveKeySetting>,
    pub main_sampling: MainSampling,
    /// In the order they are reported.
    pub phases: &'static [Phase],
    pub metrics: &'static [Metric],
    /// Whether (and how) it reads long-format measured files.
    pub long_format: Option<LongFormat>,
}

/// A rig whose runs can be compared with measurements: its name in the
/// registry (the scenario's `kind`) and its declaration. Serialised as the
/// name.
#[derive(Clone, Copy)]
pub struct RigKind {
    name: &'static str,
    declared: &'static Comparable,
}

/// A rig's main curve: the main channel against the independent variable.
#[derive(Debug, Clone, PartialEq)]
pub struct MainCurve {
    /// The column compared (`shear_stress_kPa`, `permanent_settlement_mm`).
    pub column: String,
    pub x: Vec<Real>,
    pub y: Vec<Real>,
}

impl RigKind {
    pub(crate) fn new(name: &'static str, declared: &'static Comparable) -> RigKind {
        RigKind { name, declared }
    }

    /// The rig for a scenario's rig name (`direct_shear`), if it can be compared.
    pub fn from_name(name: &str) -> Option<RigKind> {
        RigKind::all().into_iter().find(|rig| rig.name() == name)
    }

    /// Every rig whose comparison is fixed in code, in registry order (a
    /// custom rig declares its own in its `[compare]`).
    pub fn all() -> Vec<RigKind> {
        crate::rig::registry::comparable_rigs()
    }

    pub fn name(self) -> &'static str {
        self.name
    }

    /// The rig in words, for messages.
    pub fn title(self) -> &'static str {
        self.declared.title
    }

    /// Every channel the rig knows, with its role and comparison unit.
    pub fn channels(self) -> Vec<(Channel, Role)> {
        self.declared.channels.iter().map(|(declared, role)| (declared.channel(), *role)).collect()
    }

    pub fn independent(self) -> Channel {
        self.with_role(Role::Independent).next().expect("every rig has an independent variable")
    }

    /// The main channels, preferred first.
    pub fn mains(self) -> Vec<Channel> {
        self.with_role(Role::Main).collect()
    }

    pub fn compared(self) -> Vec<Channel> {
        self.with_role(Role::Compared).collect()
    }

    /// The second curve read beside the main one, if the rig has one.
    pub fn secondary(self) -> Option<Channel> {
        self.declared.secondary.map(Declared::channel)
    }

    pub fn phases(self) -> &'static [Phase] {
        self.declared.phases
    }

    pub fn metrics(self) -> &'static [Metric] {
        self.declared.metrics
    }

    pub fn long_format(self) -> Option<&'static LongFormat> {
        self.declared.long_format.as_ref()
    }

    pub fn main_sampling(self) -> MainSampling {
        self.declared.main_sampling
    }

    /// The loading a curve key sets, if the rig takes one.
    pub fn curve_key(self) -> Option<CurveKeySetting> {
        self.declared.curve_key
    }

    /// The column that tells a file's curves apart when none is named.
    pub fn default_curve_column(self) -> Option<Channel> {
        self.declared.curve_key.map(|key| key.column.channel())
    }

    /// The scenario setting that a curve key of `channel` sets, with the
    /// unit it takes. None for a column the rig cannot set.
    pub fn curve_key_setting(self, channel: &Channel) -> Option<(&'static str, &'static str)> {
        let key = self.declared.curve_key?;
        (channel.name == key.column.name && crate::output::unit_factor(&channel.unit, key.column.unit).is_some())
            .then_some((key.setting, key.unit))
    }

    /// The curve the headline compares (see [`MainSampling`]).
    pub fn main_curve(self, curve: &Curve) -> Option<MainCurve> {
        let x = curve.values(&self.independent())?;
        let (channel, y) = self.mains().into_iter().find_map(|channel| {
            let y = curve.values(&channel)?;
            Some((channel, y))
        })?;
        let MainSampling::WholeCycles { column, .. } = self.main_sampling() else {
            return Some(MainCurve { column: channel.column(), x: x.to_vec(), y: y.to_vec() });
        };
        let first = x.first()?.max(0.0).ceil() as i64;
        let last = x.last()?.floor() as i64;
        let (cycles, values): (Vec<Real>, Vec<Real>) = (first..=last)
            .filter_map(|n| {
                let n = n as Real;
                interpolate(x, y, n).map(|s| (n, s))
            })
            .unzip();
        Some(MainCurve { column: column.channel().column(), x: cycles, y: values })
    }

    fn with_role(self, role: Role) -> impl Iterator<Item = Channel> {
        self.declared.channels.iter().filter(move |(_, r)| *r == role).map(|(declared, _)| declared.channel())
    }
}

/// One rig and one declaration: two custom rigs share the name `custom`.
impl PartialEq for RigKind {
    fn eq(&self, other: &RigKind) -> bool {
        self.name == other.name && std::ptr::eq(self.declared, other.declared)
    }
}

impl Eq for RigKind {}

impl fmt::Debug for RigKind {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name)
    }
}

impl Serialize for RigKind {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigs_are_found_by_their_scenario_name() {
        let names: Vec<&str> = RigKind::all().into_iter().map(RigKind::name).collect();
        assert_eq!(names, ["direct_shear", "push_test", "cyclic_box"]);
        for rig in RigKind::all() {
            assert_eq!(RigKind::from_name(rig.name()), Some(rig));
            assert_eq!(serde_json::to_value(rig).unwrap(), rig.name());
        }
        assert_eq!(RigKind::from_name("repose"), None);
    }
}
