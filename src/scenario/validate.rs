//! Checks every value of a scenario and reports the first problem with its
//! key path, the value and what is allowed.

use super::LoadedScenario;
use super::spec::*;
use crate::error::{InputError, InputResult};
use crate::math::Real;
use std::collections::BTreeSet;

pub fn validate(loaded: &LoadedScenario) -> InputResult<()> {
    let s = &loaded.scenario;
    let fail = |key: String, message: String| Err(InputError::new(&loaded.path, key, message));

    let sim = &s.simulation;
    positive("simulation.duration", sim.duration, "s").or_else(|(k, m)| fail(k, m))?;
    if let Some(dt) = sim.dt {
        positive("simulation.dt", dt, "s").or_else(|(k, m)| fail(k, m))?;
    }
    if !(sim.rayleigh_fraction > 0.0 && sim.rayleigh_fraction <= 1.0) {
        return fail(
            "simulation.rayleigh_fraction".into(),
            format!("is {}; allowed: 0 < f <= 1 (0.2 is usual)", sim.rayleigh_fraction),
        );
    }
    for (key, value) in [
        ("simulation.skin", sim.skin),
        ("simulation.sample_interval", sim.sample_interval),
        ("simulation.snapshot_interval", sim.snapshot_interval),
        ("simulation.impact_speed", sim.impact_speed),
    ] {
        if let Some(v) = value {
            positive(key, v, "").or_else(|(k, m)| fail(k, m))?;
        }
    }
    if sim.gravity.iter().any(|g| !g.is_finite()) {
        return fail(
            "simulation.gravity".into(),
            format!("is {:?}; allowed: three finite numbers, m/s^2", sim.gravity),
        );
    }

    let mut names = BTreeSet::new();
    for (k, m) in s.materials.iter().enumerate() {
        let key = |field: &str| format!("material[{k}].{field}");
        if !names.insert(m.name.as_str()) {
            return fail(key("name"), format!("'{}' is defined twice; material names must be unique", m.name));
        }
        match (m.youngs_modulus, m.shear_modulus, m.rigid) {
            (_, _, true) => {}
            (Some(e), None, false) => positive(&key("youngs_modulus"), e, "Pa").or_else(|(k, m)| fail(k, m))?,
            (None, Some(g), false) => positive(&key("shear_modulus"), g, "Pa").or_else(|(k, m)| fail(k, m))?,
            (Some(_), Some(_), false) => {
                return fail(
                    key("youngs_modulus"),
                    "and shear_modulus are both given; give one (G = E / (2 (1 + nu)))".into(),
                );
            }
            (None, None, false) => {
                return fail(
                    key("youngs_modulus"),
                    "is missing; give youngs_modulus or shear_modulus in Pa, or rigid = true".into(),
                );
            }
        }
        if !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) {
            return fail(key("poisson_ratio"), format!("is {}; allowed: -1 < nu < 0.5", m.poisson_ratio));
        }
        positive(&key("density"), m.density, "kg/m^3").or_else(|(k, m)| fail(k, m))?;
    }

    let mut pairs = BTreeSet::new();
    for (k, row) in s.interactions.iter().enumerate() {
        for name in &row.materials {
            if !names.contains(name.as_str()) {
                return fail(
                    format!("interaction[{k}].materials"),
                    format!("names '{name}', which is not a material; materials: {}", list(&names)),
                );
            }
        }
        let pair = ordered(&row.materials[0], &row.materials[1]);
        if !pairs.insert(pair.clone()) {
            return fail(format!("interaction[{k}].materials"), format!("{pair:?} is given twice"));
        }
        if let Some((field, message)) = row.law.problems().into_iter().next() {
            return fail(format!("interaction[{k}].{field}"), message);
        }
    }

    let mut shapes = BTreeSet::new();
    for (k, shape) in s.shapes.iter().enumerate() {
        let key = |field: &str| format!("shape[{k}].{field}");
        if !shapes.insert(shape.name()) {
            return fail(key("name"), format!("'{}' is defined twice; shape names must be unique", shape.name()));
        }
        match shape {
            ShapeSpec::Sphere { radius, .. } => positive(&key("radius"), *radius, "m").or_else(|(k, m)| fail(k, m))?,
            ShapeSpec::Clump { template, spheres, scale, .. } => {
                positive(&key("scale"), *scale, "").or_else(|(k, m)| fail(k, m))?;
                match (template, spheres) {
                    (Some(_), None) => {}
                    (None, Some(list)) => {
                        if list.is_empty() {
                            return fail(
                                key("spheres"),
                                "is empty; a clump needs at least one sphere [x, y, z, r]".into(),
                            );
                        }
                        for (j, sphere) in list.iter().enumerate() {
                            if sphere.iter().any(|v| !v.is_finite()) {
                                return fail(
                                    format!("shape[{k}].spheres[{j}]"),
                                    format!("is {sphere:?}; allowed: finite numbers"),
                                );
                            }
                            positive(&format!("shape[{k}].spheres[{j}] radius"), sphere[3], "m")
                                .or_else(|(k, m)| fail(k, m))?;
                        }
                    }
                    _ => {
                        return fail(
                            key("template"),
                            "give either template = \"file\" or spheres = [[x, y, z, r], ...], not both or neither"
                                .into(),
                        );
                    }
                }
            }
            ShapeSpec::Scanned { spheres, scale, .. } => {
                if *spheres == 0 {
                    return fail(key("spheres"), "is 0; allowed: at least 1 (15 is typical)".into());
                }
                positive(&key("scale"), *scale, "").or_else(|(k, m)| fail(k, m))?;
            }
        }
        if let Some(b) = shape.bonds() {
            check_bonds(&key, b).or_else(|(k, m)| fail(k, m))?;
        }
    }

    if let Some(c) = &s.container {
        for (axis, size) in ["x", "y", "z"].iter().zip(c.size) {
            positive(&format!("container.size {axis}"), size, "m").or_else(|(k, m)| fail(k, m))?;
        }
        if !names.contains(c.material.as_str()) {
            return fail(
                "container.material".into(),
                format!("is '{}', which is not a material; materials: {}", c.material, list(&names)),
            );
        }
    }

    let mut stone_materials = BTreeSet::new();
    let mut in_turn_fills = 0;
    for (k, fill) in s.fills.iter().enumerate() {
        let key = |field: &str| format!("fill[{k}].{field}");
        if !names.contains(fill.material.as_str()) {
            return fail(
                key("material"),
                format!("is '{}', which is not a material; materials: {}", fill.material, list(&names)),
            );
        }
        stone_materials.insert(fill.material.clone());
        if fill.shapes.is_empty() {
            return fail(
                key("shapes"),
                "is empty; name at least one shape with a relative number, e.g. { ball = 1 }".into(),
            );
        }
        for (name, weight) in &fill.shapes {
            if !shapes.contains(name.as_str()) {
                return fail(key("shapes"), format!("names '{name}', which is not a shape; shapes: {}", list(&shapes)));
            }
            positive(&format!("fill[{k}].shapes.{name}"), *weight, "").or_else(|(k, m)| fail(k, m))?;
        }
        if fill.layers == 0 || fill.layers > fill.count.max(1) {
            return fail(key("layers"), format!("is {}; allowed: 1 ..= count ({})", fill.layers, fill.count));
        }
        if fill.release == Release::InTurn {
            if fill.layers < 2 {
                return fail(key("layers"), format!("is {}; release = \"in_turn\" needs 2 or more", fill.layers));
            }
            if s.rig.name() != "custom" {
                return fail(
                    key("release"),
                    format!(
                        "is \"in_turn\" under [rig] kind = \"{}\"; allowed only with kind = \"custom\" (its stages wait for the layers; the built-in rigs deposit at once)",
                        s.rig.name()
                    ),
                );
            }
            if in_turn_fills > 0 {
                return fail(key("release"), "is \"in_turn\" for a second fill; allowed for one fill only".into());
            }
            in_turn_fills += 1;
        }
        if !(fill.release_ratio > 0.0 && fill.release_ratio < 1.0) {
            return fail(key("release_ratio"), format!("is {}; allowed: between 0 and 1", fill.release_ratio));
        }
        super::build::fill_grading(loaded, k, fill)?;
        if let Some([lo, hi]) = fill.region {
            if (0..3).any(|i| lo[i] >= hi[i] || !lo[i].is_finite() || !hi[i].is_finite()) {
                return fail(key("region"), format!("is {lo:?} .. {hi:?}; every minimum must be below its maximum"));
            }
        } else if s.container.is_none() {
            return fail(
                key("region"),
                "is missing and there is no container to fill; give region = [[x0, y0, z0], [x1, y1, z1]]".into(),
            );
        }
    }

    // Every pair that can meet needs a law.
    let mut meeting: Vec<(String, String)> = Vec::new();
    for a in &stone_materials {
        for b in &stone_materials {
            meeting.push((a.clone(), b.clone()));
        }
        if let Some(c) = &s.container {
            meeting.push((a.clone(), c.material.clone()));
        }
    }
    for (a, b) in meeting {
        if !pairs.contains(&ordered(&a, &b)) {
            return fail(
                "interaction".into(),
                format!("no [[interaction]] for materials [\"{a}\", \"{b}\"], which meet in this scenario"),
            );
        }
    }

    s.rig.check(loaded)?;
    Ok(())
}

/// `Ok` when `value` is finite and > 0, else (key, message).
fn positive(key: &str, value: Real, unit: &str) -> Result<(), (String, String)> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        Err((key.to_string(), format!("is {value}; allowed: a finite value > 0{unit}")))
    }
}

/// A breakable shape's bond parameters, `Ok` or (key, message).
fn check_bonds(key: &dyn Fn(&str) -> String, b: &BondSpec) -> Result<(), (String, String)> {
    for (field, value, unit) in [
        ("bonds.tensile_strength", b.tensile_strength, "Pa"),
        ("bonds.shear_strength", b.shear_strength, "Pa"),
        ("bonds.stiffness_ratio", b.stiffness_ratio, ""),
        ("bonds.modulus", b.modulus.unwrap_or(1.0), "Pa"),
    ] {
        positive(&key(field), value, unit)?;
    }
    if !(b.radius_ratio > 0.0 && b.radius_ratio <= 1.0) {
        return Err((key("bonds.radius_ratio"), format!("is {}; allowed: 0 < lambda <= 1", b.radius_ratio)));
    }
    if !(0.0..=1.0).contains(&b.damping_ratio) {
        return Err((key("bonds.damping_ratio"), format!("is {}; allowed: 0 <= zeta <= 1", b.damping_ratio)));
    }
    Ok(())
}

fn ordered(a: &str, b: &str) -> (String, String) {
    if a <= b { (a.to_string(), b.to_string()) } else { (b.to_string(), a.to_string()) }
}

fn list(names: &BTreeSet<&str>) -> String {
    names.iter().copied().collect::<Vec<_>>().join(", ")
}
