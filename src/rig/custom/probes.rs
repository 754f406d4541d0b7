//! Probes: what a custom rig measures, in SI, each a channel of
//! series.csv in its own unit. A probe reads the world through the parts'
//! structures; `zero` subtracts its value at a stage's start.

use super::membranes;
use super::spec::{CustomSpec, MembraneShare, ProbeKind, ProbeSpec};
use super::{derived, regions};
use crate::math::{Real, Vec3};
use crate::output::channel::Channel;
use crate::output::unit_factor;
use crate::sense::region;
use crate::world::World;

/// What a probe needs besides the world.
pub struct Context<'a> {
    pub spec: &'a CustomSpec,
    /// Structure of each part, in `spec.parts` order.
    pub structures: &'a [usize],
    /// Seconds since the present stage began, and whether a drive runs in it.
    pub stage_time: Real,
    pub drive_active: &'a dyn Fn(&str) -> bool,
    /// Another probe's value (SI, zeroed) by name: a region's moving top.
    pub probe: &'a dyn Fn(&str) -> Real,
}

impl Context<'_> {
    pub fn structure(&self, part: &str) -> usize {
        let k = self.spec.parts.iter().position(|p| p.name == part).expect("checked part name");
        self.structures[k]
    }
}

fn unit(v: [Real; 3]) -> Vec3 {
    Vec3::from_array(v).normalize()
}

/// The probe's value now, SI, before zeroing.
pub fn raw(probe: &ProbeSpec, world: &World, cx: &Context) -> Real {
    let list = &world.structures.list;
    let force = |parts: &[String]| parts.iter().fold(Vec3::ZERO, |sum, p| sum + list[cx.structure(p)].contact_force);
    match &probe.kind {
        ProbeKind::Force { parts, along } => match along {
            Some(a) => force(parts).dot(unit(*a)),
            None => force(parts).length(),
        },
        ProbeKind::Moment { part, about } => list[cx.structure(part)].contact_torque.dot(unit(*about)),
        ProbeKind::Displacement { part, along, at } => {
            let body = world.structures.body(cx.structure(part));
            (body.position().translation + Vec3::from_array(*at)).dot(unit(*along))
        }
        ProbeKind::Velocity { part, along } => {
            let v = world.structures.body(cx.structure(part)).linvel();
            along.map_or(v.length(), |a| v.dot(unit(a)))
        }
        ProbeKind::Rotation { part, about } => {
            world.structures.body(cx.structure(part)).position().rotation.to_scaled_axis().dot(unit(*about))
        }
        ProbeKind::Stress { parts, normal, area } => -force(parts).dot(unit(*normal)) / area,
        ProbeKind::Gap { parts, along } => {
            let axis = along.iter().position(|&c| c != 0.0).expect("checked axis");
            let sign = along[axis].signum();
            let extent = |part: &str, lowest: bool| {
                let s = &list[cx.structure(part)];
                let surfaces = &world.structures.surfaces[s.first_surface..s.first_surface + s.surface_count];
                surfaces
                    .iter()
                    .map(|surface| {
                        let aabb = world.structures.physics.colliders[surface.collider].compute_aabb();
                        let (lo, hi) = (sign * aabb.mins[axis], sign * aabb.maxs[axis]);
                        if lowest { lo.min(hi) } else { lo.max(hi) }
                    })
                    .fold(if lowest { Real::INFINITY } else { Real::NEG_INFINITY }, |m, v| {
                        if lowest { m.min(v) } else { m.max(v) }
                    })
            };
            extent(&parts[1], true) - extent(&parts[0], false)
        }
        ProbeKind::Cycle { drive } => {
            let d = cx.spec.drives.iter().find(|d| &d.name == drive).expect("checked drive name");
            let load = d.velocity.as_ref().or(d.displacement.as_ref()).or(d.force.as_ref()).or(d.moment.as_ref());
            match load {
                Some(load) if (cx.drive_active)(drive) => load.cycles_at(cx.stage_time),
                _ => 0.0,
            }
        }
        ProbeKind::Time => cx.stage_time,
        ProbeKind::BrokenBonds => world.broken_bonds() as Real,
        ProbeKind::Parameter { parameter } => cx.spec.parameters[parameter],
        ProbeKind::Porosity { region: r, top } => region::porosity(world, &regions::now(r, top, cx.probe)),
        ProbeKind::CoordinationNumber { region: r, top } => {
            region::coordination_number(world, &regions::now(r, top, cx.probe))
        }
        ProbeKind::RegionStress { region: r, top, component, along } => {
            regions::stress(world, &regions::now(r, top, cx.probe), *component, *along)
        }
        ProbeKind::Formula { value, .. } => derived::formula(value, &cx.spec.parameters, cx.probe),
        ProbeKind::PrismVolume { faces, height } => {
            let radii: Vec<Real> = faces.iter().map(|f| (cx.probe)(f)).collect();
            derived::polygon_area(&radii) * (cx.probe)(height)
        }
        ProbeKind::EnclosedVolume { part } => membranes::find(world, part).enclosed_volume(),
        ProbeKind::VolumetricStrain { part } => membranes::volumetric_strain(membranes::find(world, part)),
        ProbeKind::MembraneHoopStrain { part } => membranes::find(world, part).mean_strains().0,
        ProbeKind::MembraneHoopStress { part } => membranes::find(world, part).hoop_stress(),
        ProbeKind::MembraneRadialShare { part, share } => {
            let (elastic, ends) = membranes::find(world, part).radial_shares();
            match share {
                MembraneShare::Elastic => elastic,
                MembraneShare::Ends => ends,
            }
        }
    }
}

/// The probe's value: raw minus its zero, the magnitude if `absolute`.
pub fn value(probe: &ProbeSpec, raw: Real, zero: Real) -> Real {
    let v = raw - zero;
    if probe.absolute { v.abs() } else { v }
}

pub fn unit_of(probe: &ProbeSpec) -> &str {
    probe.unit.as_deref().unwrap_or(probe.kind.si_unit())
}

pub fn channel(probe: &ProbeSpec) -> Channel {
    Channel::new(probe.name.clone(), unit_of(probe))
}

/// The factor from SI to the probe's unit.
pub fn factor(probe: &ProbeSpec) -> Real {
    let si = probe.kind.si_unit();
    if si.is_empty() || matches!(probe.kind, ProbeKind::Parameter { .. }) {
        1.0
    } else {
        unit_factor(si, unit_of(probe)).expect("checked unit")
    }
}
