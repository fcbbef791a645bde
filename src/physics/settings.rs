//! The `[physics]` settings of a scenario: the step, the UAV bodies and the flight controller.

use super::Airframe;
use serde::{Deserialize, Serialize};

crate::names::closed_set! {
    /// How UAV bodies are simulated (`physics.model`, `[[uav]] model`).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
    pub enum PhysicsModel {
        /// A ball with locked rotations pushed by one force (translation only).
        #[default]
        Point = "point",
        /// A rigid quadrotor: free rotation, four rotor thrusts, a cascaded controller.
        Quadrotor = "quadrotor",
    }
}

crate::names::closed_set! {
    /// A shipped airframe, by name (`physics.airframe`, `[[uav]] airframe`).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
    pub enum AirframeName {
        /// A Bitcraze Crazyflie 2.x (27 g), gym-pybullet-drones' `cf2x`.
        #[default]
        Cf2x = "cf2x",
        /// A 1.5 kg, 450 mm-class quadrotor.
        F450 = "f450",
    }
}

impl AirframeName {
    /// Its constants.
    pub fn airframe(self) -> Airframe {
        match self {
            AirframeName::Cf2x => Airframe::cf2x(),
            AirframeName::F450 => Airframe::f450(),
        }
    }
}

crate::names::closed_set! {
    /// `physics.level_of_detail`: whether UAVs that nothing can reach within the next control
    /// period fly outside Rapier's pipeline (docs/physics-detail.md).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
    pub enum LevelOfDetail {
        /// Every UAV is a dynamic Rapier body at every step (the default).
        #[default]
        Off = "off",
        /// A UAV that no other UAV, the ground, the base, an obstacle or a sensor can reach within
        /// the next control period is advanced by covey's integrator outside Rapier, and re-enters
        /// Rapier as soon as its neighbourhood meets anything's.
        Auto = "auto",
    }
}

impl LevelOfDetail {
    /// Whether it is `Off` (left out of the files that write the settings, so that a scenario
    /// that does not set it writes what it wrote before level of detail existed).
    pub fn is_off(&self) -> bool {
        *self == LevelOfDetail::Off
    }
}

/// `[physics]`: Rapier's fixed step, the default UAV body and the flight-controller limits.
/// `[[uav]]` entries may override `model`, `airframe`, `radius_m`, `mass_kg` and
/// `velocity_gain` per UAV.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsSettings {
    /// The fixed physics step, seconds (default 1/240).
    pub dt_s: f64,
    /// `"point"` (the default) or `"quadrotor"`: the body model of every UAV that names none.
    pub model: PhysicsModel,
    /// The airframe of a quadrotor that names none (default `"cf2x"`): a shipped airframe's
    /// name (a table of constants belongs to a `[[uav]]`'s `airframe`).
    #[serde(deserialize_with = "airframe_name")]
    pub airframe: AirframeName,
    /// Gravity, m/s², pointing down (−z); the controller compensates it.
    pub gravity_mps2: f64,
    /// UAV collider: a ball of this radius, metres.
    pub uav_radius_m: f64,
    /// UAV mass, kg.
    pub uav_mass_kg: f64,
    /// Largest acceleration the thrust may command, m/s² (on top of hovering).
    pub max_accel_mps2: f64,
    /// Largest climb or descent rate, m/s.
    pub max_climb_mps: f64,
    /// Outer loop: commanded velocity per metre of position error, 1/s.
    pub position_gain: f64,
    /// Inner loop: commanded acceleration per m/s of velocity error, 1/s.
    pub velocity_gain: f64,
    /// Rate of the flight controller, Hz: thrust is recomputed every `round(1 / (dt · rate))`
    /// physics steps and held in between (a zero-order hold, as an autopilot's position loop).
    pub control_hz: f64,
    /// Rapier's solver iterations per step.
    pub solver_iterations: u32,
    /// Continuous collision detection on the UAV bodies (off: at 240 Hz and ≤ 30 m/s a body
    /// moves at most 0.125 m a step, well under a 0.5 m radius).
    pub ccd: bool,
    /// `"off"` (the default) or `"auto"`: see [`LevelOfDetail`].
    #[serde(skip_serializing_if = "LevelOfDetail::is_off")]
    pub level_of_detail: LevelOfDetail,
}

impl Default for PhysicsSettings {
    fn default() -> Self {
        PhysicsSettings {
            dt_s: 1.0 / 240.0,
            model: PhysicsModel::Point,
            airframe: AirframeName::Cf2x,
            gravity_mps2: 9.81,
            uav_radius_m: 0.5,
            uav_mass_kg: 1.5,
            max_accel_mps2: 6.0,
            max_climb_mps: 4.0,
            position_gain: 0.8,
            velocity_gain: 3.0,
            control_hz: 60.0,
            solver_iterations: 4,
            ccd: false,
            level_of_detail: LevelOfDetail::Off,
        }
    }
}

impl PhysicsSettings {
    /// Every out-of-range setting as `(key, expected)`, in declaration order.
    pub fn check(&self) -> Vec<(&'static str, &'static str)> {
        let mut errs = Vec::new();
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(self.dt_s) && self.dt_s <= 0.1) {
            errs.push(("dt_s", "a step in (0, 0.1] seconds"));
        }
        // Physical bounds (issue 28, case 7; issue 44, case 8): gains of 1e308 passed and the
        // fleet was disabled by non-finite controller outputs; a controller rate of 1e-12 Hz
        // held the first thrust for ever and the UAVs accelerated without end.
        if !(self.gravity_mps2.is_finite()
            && (0.0..=GRAVITY_MPS2_MOST).contains(&self.gravity_mps2))
        {
            errs.push((
                "gravity_mps2",
                "a gravity in [0, 100] m/s² (Earth's is 9.81, Jupiter's 24.8)",
            ));
        }
        if !positive(self.uav_radius_m) {
            errs.push(("uav_radius_m", "a finite number > 0"));
        }
        for (key, x, b) in [
            ("uav_mass_kg", self.uav_mass_kg, MASS_KG_BOUNDS),
            ("max_accel_mps2", self.max_accel_mps2, MAX_ACCEL_MPS2_BOUNDS),
            ("max_climb_mps", self.max_climb_mps, MAX_CLIMB_MPS_BOUNDS),
            ("position_gain", self.position_gain, POSITION_GAIN_BOUNDS),
            ("velocity_gain", self.velocity_gain, VELOCITY_GAIN_BOUNDS),
        ] {
            if !b.admits(x) {
                errs.push((key, b.expected));
            }
        }
        if !(self.control_hz.is_finite()
            && self.control_hz >= CONTROL_HZ_LEAST
            && self.control_hz * self.dt_s <= 1.0 + 1e-9)
        {
            errs.push((
                "control_hz",
                "a rate of at least 1 Hz (autopilot position loops run at 10–400 Hz) and at most \
                 the physics rate 1 / dt_s",
            ));
        }
        if !(1..=64).contains(&self.solver_iterations) {
            errs.push(("solver_iterations", "an integer in 1..=64"));
        }
        errs
    }
}

/// A physical bound of a point-model constant (issue 28, case 7).
#[derive(Clone, Copy, Debug)]
pub struct Bound {
    /// The least value (exclusive when 0).
    pub least: f64,
    /// The largest value.
    pub most: f64,
    /// The form, for messages.
    pub expected: &'static str,
}

impl Bound {
    /// Whether `x` is finite, positive and within the bound.
    pub fn admits(&self, x: f64) -> bool {
        x.is_finite() && x > 0.0 && x >= self.least && x <= self.most
    }
}

/// `physics.uav_mass_kg` and a `[[uav]]`'s `mass_kg`: from a 1 g nano UAV to a 1 t heavy lifter.
pub const MASS_KG_BOUNDS: Bound = Bound {
    least: 1e-3,
    most: 1e3,
    expected: "a mass in [0.001, 1000] kg",
};
/// `physics.max_accel_mps2`: the thrust beyond hover the controller may command, from a
/// sluggish 1 % of g to a racing quadrotor's 10 g.
pub const MAX_ACCEL_MPS2_BOUNDS: Bound = Bound {
    least: 0.1,
    most: 100.0,
    expected: "an acceleration in [0.1, 100] m/s² (1 % of g to 10 g)",
};
/// `physics.max_climb_mps`: real multirotors climb at 1–25 m/s.
pub const MAX_CLIMB_MPS_BOUNDS: Bound = Bound {
    least: 0.1,
    most: 50.0,
    expected: "a climb rate in [0.1, 50] m/s",
};
/// The largest `physics.gravity_mps2`, m/s² (Jupiter's surface gravity is 24.8).
pub const GRAVITY_MPS2_MOST: f64 = 100.0;
/// The slowest `physics.control_hz`, Hz: a controller slower than this holds one thrust for
/// seconds, and at 10⁻¹² Hz for ever.
pub const CONTROL_HZ_LEAST: f64 = 1.0;
/// `physics.position_gain`.
pub const POSITION_GAIN_BOUNDS: Bound = Bound {
    least: 0.0,
    most: 50.0,
    expected: "a gain in (0, 50] 1/s",
};
/// `physics.velocity_gain` and a `[[uav]]`'s `velocity_gain`.
pub const VELOCITY_GAIN_BOUNDS: Bound = Bound {
    least: 0.0,
    most: 100.0,
    expected: "a gain in (0, 100] 1/s",
};

impl PhysicsSettings {
    /// Physics steps per controller update.
    pub fn control_every(&self) -> u64 {
        (1.0 / (self.dt_s * self.control_hz)).round().max(1.0) as u64
    }
}

/// `physics.airframe`: a shipped airframe's name. A table gets a message saying where a table
/// of constants goes, not serde's "wanted exactly 1 element" (issue 28, case 9).
fn airframe_name<'de, D: serde::Deserializer<'de>>(d: D) -> Result<AirframeName, D::Error> {
    struct V;
    impl<'de> serde::de::Visitor<'de> for V {
        type Value = AirframeName;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str(
                "a shipped airframe's name, \"cf2x\" or \"f450\" (a table of airframe constants \
                 goes in a [[uav]]'s airframe = { … })",
            )
        }
        fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<AirframeName, E> {
            AirframeName::deserialize(serde::de::value::StrDeserializer::<E>::new(s))
        }
    }
    d.deserialize_any(V)
}
