//! Specimen preparation with other laws than the test's: the stones slide on
//! a low friction while they are deposited and compacted, so that the
//! specimen packs densely whatever the sliding friction under test (as a lab
//! specimen compacted to a density). The rig puts the scenario's laws back
//! when its test begins.

use crate::contact::law::{PairLaw, PairTable, RollingChoice};
use crate::material::Material;
use crate::math::Real;
use crate::scenario::LoadedScenario;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// How the preparation's laws differ from the test's.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub enum Preparation {
    /// Between stone materials: sliding friction `friction` and no
    /// cohesion; their rolling resistance is kept if `keep_rolling` (where
    /// it stands in for shape, as a stone's shape acts while it is
    /// deposited) and off otherwise (where it is a law under test);
    /// stone–wall laws as written (direct shear, cyclic box).
    StoneFriction { friction: Real, keep_rolling: bool },
    /// Every pair's sliding friction capped at `friction`, walls and
    /// sleeper included, all else as written (push test: no crib stones
    /// wedged between sleeper and bay walls holding the sleeper up).
    CappedFriction { friction: Real },
}

/// The test's laws, held back while the rig prepares its specimen with the
/// preparation's (checkpointed with the rig).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HeldLaws {
    test: PairTable,
    preparation: Preparation,
}

impl HeldLaws {
    /// Puts the preparation's laws into `world` and holds its laws back.
    pub fn hold(loaded: &LoadedScenario, world: &mut World, preparation: Preparation) -> Self {
        let laws = match preparation {
            Preparation::StoneFriction { friction, keep_rolling } => {
                stone_friction_laws(loaded, &world.materials, friction, keep_rolling)
            }
            Preparation::CappedFriction { friction } => capped_friction(world.laws(), friction),
        };
        HeldLaws { test: world.replace_laws(laws), preparation }
    }

    /// The test begins: its laws go back into `world`.
    pub fn release(self, world: &mut World) {
        world.replace_laws(self.test);
    }

    /// A run resumed during the preparation has just given `world` the
    /// scenario's laws: they become the test's (a what-if may change them),
    /// and the preparation goes on with its own.
    pub fn resume(&mut self, loaded: &LoadedScenario, world: &mut World) {
        *self = Self::hold(loaded, world, self.preparation);
    }
}

/// The scenario's contact laws with `mu` as the sliding friction between
/// stone materials and no cohesion between them, their rolling resistance
/// kept if `keep_rolling`; stone–wall laws as written.
fn stone_friction_laws(loaded: &LoadedScenario, materials: &[Material], mu: Real, keep_rolling: bool) -> PairTable {
    let s = &loaded.scenario;
    let stones: Vec<&str> = s.fills.iter().map(|f| f.material.as_str()).collect();
    let index = |name: &str| s.materials.iter().position(|m| m.name == name).expect("validated material name");
    let mut laws = PairTable::new(materials.len());
    for row in &s.interactions {
        let mut law = row.law.clone();
        if row.materials.iter().all(|m| stones.contains(&m.as_str())) {
            law.friction = mu;
            if !keep_rolling {
                law.rolling = RollingChoice::None;
            }
            law.cohesion_energy_density = 0.0;
        }
        let (a, b) = (index(&row.materials[0]), index(&row.materials[1]));
        laws.set(a, b, law.law(&materials[a], &materials[b]));
    }
    laws
}

/// `laws` with every pair's sliding friction capped at `mu`.
fn capped_friction(laws: &PairTable, mu: Real) -> PairTable {
    let n = laws.material_count();
    let mut out = PairTable::new(n);
    for a in 0..n {
        for b in a..n {
            if let Some(law) = laws.get(a as u16, b as u16) {
                out.set(a, b, PairLaw { friction: law.friction.min(mu), ..*law });
            }
        }
    }
    out
}
