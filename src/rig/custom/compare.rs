//! The comparison a custom rig declares as data (`[compare]`), turned into
//! the same [`Comparable`] the built-in rigs declare in code. Its strings
//! are leaked once per distinct declaration: a global table keyed by the
//! declaration's serialised form hands out the one `&'static Comparable`,
//! so loading the same rig again (every variant of a diagnosis) leaks
//! nothing new.

use super::spec::{CustomSpec, ProbeSpec};
use crate::compare::rig::{Comparable, CurveKeySetting, Declared, LongFormat, MainSampling, Metric, Phase, Role};
use crate::error::{InputError, InputResult};
use crate::math::Real;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::{Mutex, OnceLock};

/// `[compare]`: probe names by role, and the comparison's phases and metrics.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareSpec {
    pub title: String,
    pub independent: String,
    pub main: Vec<String>,
    #[serde(default)]
    pub compared: Vec<String>,
    #[serde(default)]
    pub context: Vec<String>,
    #[serde(default)]
    pub secondary: Option<String>,
    #[serde(default)]
    pub curve_key: Option<CurveKeySpec>,
    #[serde(default)]
    pub main_sampling: SamplingSpec,
    pub phases: Vec<PhaseSpec>,
    #[serde(default)]
    pub metrics: Vec<MetricSpec>,
    /// The material of the walls that hold the specimen (the diagnosis's boundary friction).
    #[serde(default)]
    pub wall_material: Option<String>,
    /// How a long-format measured file is read (`crate::compare::long_format`).
    #[serde(default)]
    pub long_format: Option<LongFormatSpec>,
}

/// `[compare.long_format]`: the columns of a long-format file, the probe
/// each quantity value is, and each condition column's value at this
/// scenario (an expression of the parameters, in the column's unit).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LongFormatSpec {
    pub quantity: String,
    pub value: String,
    pub independent: String,
    pub quantities: std::collections::BTreeMap<String, String>,
    #[serde(default)]
    pub conditions: std::collections::BTreeMap<String, Real>,
}

/// One run per measured curve sets `parameter` (`--set rig.parameters.<name>`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveKeySpec {
    pub parameter: String,
    /// The column that tells a file's curves apart, and its unit.
    pub column: String,
    pub unit: String,
    /// The probe that must agree with the parameter in a file of one curve
    /// (none where lab files do not record it).
    #[serde(default)]
    pub measured: Option<String>,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SamplingSpec {
    #[default]
    AsSampled,
    WholeCycles {
        column: String,
        unit: String,
        max: Real,
    },
}

/// `compare::rig::Phase`, as data.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PhaseSpec {
    Stiffness { name: String, unit: String },
    Peak { name: String, unit: String },
    Residual { name: String, unit: String },
    SecondaryChange { name: String, unit: String },
    MeanBetween { name: String, unit: String, from: Option<Real>, to: Real },
    ValueBy { name: String, unit: String, at: Real, half_width: Real },
    LogSlope { name: String, unit: String },
}

/// `compare::rig::Metric`, as data.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MetricSpec {
    PeakNormalStress(String),
    Lrf35,
    CycleRanges,
}

fn intern(text: &str) -> &'static str {
    static STRINGS: OnceLock<Mutex<HashSet<&'static str>>> = OnceLock::new();
    let mut strings = STRINGS.get_or_init(Default::default).lock().unwrap_or_else(|p| p.into_inner());
    if let Some(s) = strings.get(text) {
        return s;
    }
    let leaked: &'static str = Box::leak(text.to_string().into_boxed_str());
    strings.insert(leaked);
    leaked
}

/// A string that lives as long as the program, leaked once per distinct text.
pub fn interned(text: &str) -> &'static str {
    intern(text)
}

impl CompareSpec {
    /// Every probe it names is a probe of the rig; the curve key's parameter is one.
    pub fn check(&self, file: &Path, spec: &CustomSpec) -> InputResult<()> {
        let probe = |key: &str, name: &str| -> InputResult<()> {
            if spec.probes.iter().any(|p| p.name == name) {
                return Ok(());
            }
            let names: Vec<&str> = spec.probes.iter().map(|p| p.name.as_str()).collect();
            Err(InputError::new(
                file,
                format!("compare.{key}"),
                format!("'{name}' is not a probe; probes: {}", names.join(", ")),
            ))
        };
        probe("independent", &self.independent)?;
        for (role, names) in [("main", &self.main), ("compared", &self.compared), ("context", &self.context)] {
            for name in names {
                probe(role, name)?;
            }
        }
        if self.main.is_empty() {
            return Err(InputError::new(file, "compare.main", "is empty; name the compared probe".to_string()));
        }
        if let Some(s) = &self.secondary {
            probe("secondary", s)?;
        }
        if let Some(key) = &self.curve_key {
            if let Some(measured) = &key.measured {
                probe("curve_key.measured", measured)?;
            }
            if !spec.parameters.contains_key(&key.parameter) {
                return Err(InputError::new(
                    file,
                    "compare.curve_key.parameter",
                    format!("'{}' is not a parameter", key.parameter),
                ));
            }
        }
        for m in &self.metrics {
            if let MetricSpec::PeakNormalStress(name) = m {
                probe("metrics.peak_normal_stress", name)?;
            }
        }
        if let Some(long) = &self.long_format {
            for (quantity, name) in &long.quantities {
                probe(&format!("long_format.quantities.{quantity}"), name)?;
                if !self.main.contains(name) && !self.compared.contains(name) {
                    return Err(InputError::new(
                        file,
                        format!("compare.long_format.quantities.{quantity}"),
                        format!("'{name}' is neither a main nor a compared probe of [compare]"),
                    ));
                }
            }
            if !long.quantities.values().any(|n| self.main.contains(n)) {
                return Err(InputError::new(
                    file,
                    "compare.long_format.quantities",
                    "names no main probe: a long-format file must hold the main curve".to_string(),
                ));
            }
        }
        if self.phases.is_empty() {
            return Err(InputError::new(file, "compare.phases", "is empty; name one phase or more".to_string()));
        }
        Ok(())
    }

    /// The declaration, one per distinct text.
    pub fn comparable(&self, probes: &[ProbeSpec]) -> &'static Comparable {
        static DECLARED: OnceLock<Mutex<HashMap<String, &'static Comparable>>> = OnceLock::new();
        let declared = |name: &str| {
            let unit =
                probes.iter().find(|p| p.name == name).map_or("", |p| p.unit.as_deref().unwrap_or(p.kind.si_unit()));
            Declared::new(intern(name), intern(unit))
        };
        let key = format!(
            "{}\n{:?}",
            toml::to_string(self).unwrap_or_default(),
            probes.iter().map(|p| declared(&p.name)).collect::<Vec<_>>()
        );
        let mut table = DECLARED.get_or_init(Default::default).lock().unwrap_or_else(|p| p.into_inner());
        if let Some(c) = table.get(&key) {
            return c;
        }
        let mut channels = vec![(declared(&self.independent), Role::Independent)];
        for (role, names) in
            [(Role::Main, &self.main), (Role::Compared, &self.compared), (Role::Context, &self.context)]
        {
            channels.extend(names.iter().map(|n| (declared(n), role)));
        }
        let phases: Vec<Phase> = self
            .phases
            .iter()
            .map(|p| match p {
                PhaseSpec::Stiffness { name, unit } => Phase::Stiffness { name: intern(name), unit: intern(unit) },
                PhaseSpec::Peak { name, unit } => Phase::Peak { name: intern(name), unit: intern(unit) },
                PhaseSpec::Residual { name, unit } => Phase::Residual { name: intern(name), unit: intern(unit) },
                PhaseSpec::SecondaryChange { name, unit } => {
                    Phase::SecondaryChange { name: intern(name), unit: intern(unit) }
                }
                PhaseSpec::MeanBetween { name, unit, from, to } => {
                    Phase::MeanBetween { name: intern(name), unit: intern(unit), from: *from, to: *to }
                }
                PhaseSpec::ValueBy { name, unit, at, half_width } => {
                    Phase::ValueBy { name: intern(name), unit: intern(unit), at: *at, half_width: *half_width }
                }
                PhaseSpec::LogSlope { name, unit } => Phase::LogSlope { name: intern(name), unit: intern(unit) },
            })
            .collect();
        let metrics: Vec<Metric> = self
            .metrics
            .iter()
            .map(|m| match m {
                MetricSpec::PeakNormalStress(name) => Metric::PeakNormalStress { channel: declared(name) },
                MetricSpec::Lrf35 => Metric::Lrf35,
                MetricSpec::CycleRanges => Metric::CycleRanges,
            })
            .collect();
        let comparable: &'static Comparable = Box::leak(Box::new(Comparable {
            title: intern(&self.title),
            channels: Box::leak(channels.into_boxed_slice()),
            secondary: self.secondary.as_deref().map(declared),
            curve_key: self.curve_key.as_ref().map(|k| CurveKeySetting {
                column: Declared::new(intern(&k.column), intern(&k.unit)),
                setting: intern(&format!("rig.parameters.{}", k.parameter)),
                unit: intern(&k.unit),
                measured: k.measured.as_deref().map(declared),
            }),
            main_sampling: match &self.main_sampling {
                SamplingSpec::AsSampled => MainSampling::AsSampled,
                SamplingSpec::WholeCycles { column, unit, max } => {
                    MainSampling::WholeCycles { column: Declared::new(intern(column), intern(unit)), max: *max }
                }
            },
            phases: Box::leak(phases.into_boxed_slice()),
            metrics: Box::leak(metrics.into_boxed_slice()),
            long_format: self.long_format.as_ref().map(|l| LongFormat {
                quantity: intern(&l.quantity),
                value: intern(&l.value),
                independent: intern(&l.independent),
                quantities: Box::leak(
                    l.quantities.iter().map(|(q, n)| (intern(q), declared(n))).collect::<Vec<_>>().into_boxed_slice(),
                ),
                conditions: Box::leak(
                    l.conditions.iter().map(|(c, v)| (intern(c), *v)).collect::<Vec<_>>().into_boxed_slice(),
                ),
            }),
        }));
        table.insert(key, comparable);
        comparable
    }
}
