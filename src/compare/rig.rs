//! What each rig's curves hold: the independent variable, the main channel
//! that the headline compares point by point, and the channels compared or
//! used beside it, each in the unit a comparison works in.

use super::curve::Curve;
use crate::curve::interpolate;
use crate::math::Real;
use crate::output::Channel;
use serde::Serialize;

/// The rigs whose runs can be compared with measurements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RigKind {
    DirectShear,
    PushTest,
    CyclicBox,
}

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

/// The direct shear normal stress, read at the peak for the Mohr–Coulomb line.
pub fn normal_stress() -> Channel {
    Channel::new("normal_stress", "kPa")
}

/// The direct shear vertical displacement (dilation positive up).
pub fn vertical_displacement() -> Channel {
    Channel::new("vertical_displacement", "mm")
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
    /// The rig for a scenario's rig name (`direct_shear`, `push_test`, `cyclic_box`).
    pub fn from_name(name: &str) -> Option<RigKind> {
        [RigKind::DirectShear, RigKind::PushTest, RigKind::CyclicBox].into_iter().find(|rig| rig.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            RigKind::DirectShear => "direct_shear",
            RigKind::PushTest => "push_test",
            RigKind::CyclicBox => "cyclic_box",
        }
    }

    /// The rig in words, for messages.
    pub fn title(self) -> &'static str {
        match self {
            RigKind::DirectShear => "direct shear",
            RigKind::PushTest => "push test",
            RigKind::CyclicBox => "cyclic box",
        }
    }

    /// Every channel the rig knows, with its role and comparison unit.
    pub fn channels(self) -> Vec<(Channel, Role)> {
        match self {
            RigKind::DirectShear => vec![
                (Channel::new("shear_displacement", "mm"), Role::Independent),
                (Channel::new("shear_stress", "kPa"), Role::Main),
                (normal_stress(), Role::Context),
                (vertical_displacement(), Role::Compared),
                (Channel::dimensionless("coordination_number"), Role::Compared),
                (Channel::dimensionless("porosity"), Role::Compared),
            ],
            RigKind::PushTest => vec![
                (Channel::new("lateral_displacement", "mm"), Role::Independent),
                (Channel::new("lateral_force", "kN"), Role::Main),
            ],
            RigKind::CyclicBox => vec![
                (Channel::dimensionless("cycle"), Role::Independent),
                // A per-cycle column is what box tests report; the raw trace
                // gives the same per-cycle values at cycle ends.
                (Channel::new("permanent_settlement", "mm"), Role::Main),
                (Channel::new("settlement", "mm"), Role::Main),
                (Channel::new("load", "kN"), Role::Compared),
                (Channel::new("time", "s"), Role::Context),
            ],
        }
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

    /// The column that tells a file's curves apart when none is named: one
    /// direct shear run per target normal stress.
    pub fn default_curve_column(self) -> Option<Channel> {
        (self == RigKind::DirectShear).then(|| Channel::new("target_normal_stress", "kPa"))
    }

    /// The scenario setting that a curve key of `channel` sets, with the
    /// unit it takes: one direct shear run per target normal stress. None
    /// for a column the rig cannot set.
    pub fn curve_key_setting(self, channel: &Channel) -> Option<(&'static str, &'static str)> {
        let target = self.default_curve_column()?;
        (channel.name == target.name && crate::output::unit_factor(&channel.unit, &target.unit).is_some())
            .then_some(("rig.normal_stress_kpa", "kPa"))
    }

    /// The largest cycle number a cyclic box curve may reach: its main curve
    /// holds a point per whole cycle, so a cycle column of 1e308 would ask
    /// for more memory than there is. Ten million is past any lab test
    /// (they stop at a few million) and any run.
    pub const MAX_CYCLE: Real = 1e7;

    /// The curve the headline compares. For the cyclic box that is the
    /// permanent settlement at each whole cycle N (the value at cycle = N, the
    /// end of the cycle's unloading), so a trace sampled many times a cycle
    /// and a lab file of one row per cycle compare alike.
    pub fn main_curve(self, curve: &Curve) -> Option<MainCurve> {
        let x = curve.values(&self.independent())?;
        let (channel, y) = self.mains().into_iter().find_map(|channel| {
            let y = curve.values(&channel)?;
            Some((channel, y))
        })?;
        if self != RigKind::CyclicBox {
            return Some(MainCurve { column: channel.column(), x: x.to_vec(), y: y.to_vec() });
        }
        let first = x.first()?.max(0.0).ceil() as i64;
        let last = x.last()?.floor() as i64;
        let (cycles, settlement): (Vec<Real>, Vec<Real>) = (first..=last)
            .filter_map(|n| {
                let n = n as Real;
                interpolate(x, y, n).map(|s| (n, s))
            })
            .unzip();
        Some(MainCurve { column: Channel::new("permanent_settlement", "mm").column(), x: cycles, y: settlement })
    }

    fn with_role(self, role: Role) -> impl Iterator<Item = Channel> {
        self.channels().into_iter().filter(move |(_, r)| *r == role).map(|(channel, _)| channel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigs_are_found_by_their_scenario_name() {
        for rig in [RigKind::DirectShear, RigKind::PushTest, RigKind::CyclicBox] {
            assert_eq!(RigKind::from_name(rig.name()), Some(rig));
            assert_eq!(serde_json::to_value(rig).unwrap(), rig.name());
        }
        assert_eq!(RigKind::from_name("repose"), None);
    }
}
