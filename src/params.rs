//! Model parameters: the problem file's physical sections, grouped as in the
//! TOML schema (`[wing]`, `[hinge]`, `[thorax]`, `[drive]`, `[air]`,
//! `[numerics]`). SI units; the unit is part of every field name.
//!
//! [`Params::validate`] is the one place that checks ranges; every error names
//! the field, the value and the allowed range.

use serde::{Deserialize, Serialize};

/// All physical and numerical parameters of one simulation (docs/model.md §1–§6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Params {
    /// `[wing]`: the plate.
    pub wing: Wing,
    /// `[hinge]`: the wing-root pitch spring.
    pub hinge: Hinge,
    /// `[thorax]`: how the driver connects to the wing.
    pub thorax: Thorax,
    /// `[drive]`: the prescribed driver motion.
    pub drive: Drive,
    /// `[air]`: the fluid.
    pub air: Air,
    /// `[numerics]`: discretisation and solver settings.
    #[serde(default)]
    pub numerics: Numerics,
}

/// The flat rectangular plate wing (docs/model.md §1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Wing {
    /// Span R.
    pub span_m: f64,
    /// Chord c.
    pub chord_m: f64,
    /// Plate thickness h.
    pub thickness_m: f64,
    /// Plate density ρ_w.
    pub density_kg_m3: f64,
    /// Young's modulus E.
    pub youngs_modulus_pa: f64,
    /// Poisson ratio ν.
    pub poisson_ratio: f64,
    /// Distance r_0 of the wing root from the flapping axis.
    #[serde(default)]
    pub root_offset_m: f64,
    /// Structural damping ratio ζ_s of the lowest elastic mode (Rayleigh
    /// stiffness-proportional, docs/model.md §5.1; 0, the default, is the
    /// paper's lossless plate).
    #[serde(default)]
    pub structural_damping_ratio: f64,
}

/// The wing-root pitch spring (docs/model.md §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Hinge {
    /// Pitch stiffness k_α of the root spring.
    pub k_alpha_nm_per_rad: f64,
}

/// How the thorax connects the driver to the wing (docs/model.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ThoraxModel {
    /// φ_w ≡ φ ("ignoring TM"): the rigid limit k_φ → ∞.
    Rigid,
    /// Series spring k_φ between driver and wing ("considering TM").
    Compliant,
}

/// The thorax between driver and wing (docs/model.md §5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Thorax {
    /// Rigid or compliant (series spring k_φ).
    pub model: ThoraxModel,
    /// Series thorax stiffness k_φ (used by the compliant model only).
    pub k_phi_nm_per_rad: f64,
    /// Thorax driving mass m_r.
    #[serde(default)]
    pub driver_mass_kg: f64,
    /// Lever l of the driving mass.
    #[serde(default)]
    pub lever_m: f64,
}

/// Driver waveform φ(t) (docs/model.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Waveform {
    /// φ = φ_m sin(2πft).
    Harmonic,
    /// φ = φ_m arcsin(K sin 2πft) / arcsin K.
    SmoothedTriangle,
}

/// The prescribed driver angle φ(t) (docs/model.md §5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Drive {
    /// Flapping frequency f.
    pub frequency_hz: f64,
    /// Half-stroke amplitude φ_m of the driver.
    pub amplitude_deg: f64,
    /// Harmonic or smoothed triangle.
    pub waveform: Waveform,
    /// Smoothing K of the triangle waveform, in (0, 1).
    #[serde(default = "default_triangle_k")]
    pub triangle_k: f64,
}

fn default_triangle_k() -> f64 {
    0.9
}

/// The surrounding fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Air {
    /// Fluid density ρ_f (0 switches the aerodynamics off).
    pub density_kg_m3: f64,
}

/// How the periodic steady state is found (docs/model.md §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Acceleration {
    /// Plain cycle-after-cycle marching from rest.
    None,
    /// Anderson mixing of the cycle-start states (solves the periodic state).
    Anderson,
    /// Newton shooting on the cycle map with the monodromy matrix, falling
    /// back to Anderson mixing when Newton stalls (docs/numerics.md).
    Shooting,
    /// Newton shooting on the half-period map first (a symmetric orbit,
    /// half the steps per Newton iteration), then as `shooting` where that
    /// finds no stable symmetric orbit (docs/numerics.md).
    HalfPeriod,
}

impl Acceleration {
    /// The name in problem files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Acceleration::None => "none",
            Acceleration::Anderson => "anderson",
            Acceleration::Shooting => "shooting",
            Acceleration::HalfPeriod => "half-period",
        }
    }
}

/// How the aerodynamic span integral of docs/model.md §4 is taken over the
/// `numerics.strips` stations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpanRule {
    /// Equal-width strips evaluated at their midpoints (the paper's blade
    /// elements; 50 strips in its cases).
    Midpoint,
    /// Gauss–Legendre points and weights along the span, like the plate
    /// integrals (docs/numerics.md, *The span integral*).
    Gauss,
}

impl SpanRule {
    /// The name in problem files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            SpanRule::Midpoint => "midpoint",
            SpanRule::Gauss => "gauss",
        }
    }
}

/// Discretisation and solver settings (`Default`: the documented defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Numerics {
    /// Aerodynamic blade-element stations N along the span (points of the
    /// Gauss rule, 16 by default; strips of the midpoint rule, 50 in the
    /// paper).
    pub strips: usize,
    /// The rule of the aerodynamic span integral.
    #[serde(default = "default_span_rule")]
    pub span_rule: SpanRule,
    /// Newmark steps per flapping cycle.
    pub steps_per_cycle: usize,
    /// Give up when no periodic state is found within this many cycles.
    pub max_cycles: usize,
    /// Periodicity tolerance on the scaled cycle-start state.
    pub periodic_tol: f64,
    /// Gauss–Legendre points along the span for the plate's mass and strain energy.
    #[serde(default = "default_quadrature_points")]
    pub quadrature_points: usize,
    /// Periodic-state solver.
    #[serde(default = "default_acceleration")]
    pub acceleration: Acceleration,
    /// Report a result that fails one of its self-checks (energy balance,
    /// finite values, range of validity) flagged `suspect` instead of as an
    /// error.
    #[serde(default)]
    pub allow_suspect: bool,
}

fn default_quadrature_points() -> usize {
    8
}
fn default_span_rule() -> SpanRule {
    SpanRule::Gauss
}
fn default_acceleration() -> Acceleration {
    Acceleration::HalfPeriod
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            strips: 16,
            span_rule: default_span_rule(),
            steps_per_cycle: 400,
            max_cycles: 200,
            periodic_tol: 1e-7,
            quadrature_points: default_quadrature_points(),
            acceleration: default_acceleration(),
            allow_suspect: false,
        }
    }
}

/// A parameter outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {allowed}")]
#[non_exhaustive]
pub struct ParamError {
    /// Dotted field name, e.g. `wing.span_m`.
    pub field: String,
    /// The offending value as typed.
    pub value: String,
    /// The allowed range, in words.
    pub allowed: String,
}

impl ParamError {
    /// The error for `field` = `value`, with the `allowed` range in words.
    pub fn new(field: &str, value: impl ToString, allowed: &str) -> Self {
        ParamError {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

/// A value for an error message: as Rust prints it, in exponent form when
/// the digits would run long (below 1e-6 or from 1e15: `1e308`, not 309
/// digits).
pub fn shown(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

fn positive(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, shown(v), "must be finite and > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, shown(v), "must be finite and >= 0"))
    }
}

/// The whole-number fields of `[numerics]` and their allowed ranges: checked
/// by [`Params::validate`] and quoted by a problem file's type error (e.g.
/// `strips = 1e3`, a float, or `-5`).
pub const INTEGER_FIELDS: [(&str, usize, usize); 4] = [
    ("numerics.strips", 4, 100_000),
    ("numerics.steps_per_cycle", MIN_STEPS_PER_CYCLE, MAX_STEPS_PER_CYCLE),
    ("numerics.max_cycles", 1, 1_000_000),
    ("numerics.quadrature_points", 2, 64),
];

/// The allowed range of a whole-number field of [`INTEGER_FIELDS`].
pub fn integer_range(field: &str) -> Option<(usize, usize)> {
    INTEGER_FIELDS
        .iter()
        .find(|(name, ..)| *name == field)
        .map(|&(_, min, max)| (min, max))
}

/// `v` lies in the range [`INTEGER_FIELDS`] gives `field`.
fn in_range(field: &str, v: usize) -> Result<(), ParamError> {
    let (min, max) = integer_range(field).unwrap_or((0, usize::MAX));
    if (min..=max).contains(&v) {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            v,
            &format!("must be an integer in [{min}, {max}]"),
        ))
    }
}

/// Most points of the Gauss–Legendre span rule ([`SpanRule::Gauss`]).
pub const MAX_GAUSS_POINTS: usize = 64;
/// Fewest Newmark steps per cycle (the drive's first harmonics resolved).
pub const MIN_STEPS_PER_CYCLE: usize = 20;
/// Most Newmark steps per cycle: the stored final cycle of the 4× retry
/// stays near 150 MB.
pub const MAX_STEPS_PER_CYCLE: usize = 100_000;
/// Bytes stored per step of the final cycle: the state (t, w, ẇ, ẅ: 22
/// numbers) plus the 18 recorded histories, 8 bytes each (measured by
/// `size_of` in `tests/validation.rs`).
pub const STORED_BYTES_PER_STEP: usize = 8 * (22 + 18);
/// Largest structural damping ratio ζ_s (docs/model.md §5.1): critical
/// damping of the lowest elastic mode; measured material damping of wings
/// and polymer films is a few per cent.
pub const MAX_DAMPING_RATIO: f64 = 1.0;
/// Speed of sound in air at 20 °C (m/s).
pub const SPEED_OF_SOUND_M_S: f64 = 343.0;
/// Highest tip Mach number: the quasi-steady aerodynamics of docs/model.md §4 is
/// incompressible, and 0.3 is the usual limit of incompressible flow
/// (density changes below ~5 %).
pub const MAX_TIP_MACH: f64 = 0.3;

impl Drive {
    /// Peak driver rate max |φ̇| (rad/s): 2πf φ_m for the harmonic drive,
    /// 2πf φ_m K / arcsin K (at mid-stroke) for the smoothed triangle.
    pub fn peak_rate(&self) -> f64 {
        let base = 2.0 * std::f64::consts::PI * self.frequency_hz * self.amplitude_deg.to_radians();
        match self.waveform {
            Waveform::Harmonic => base,
            Waveform::SmoothedTriangle => base * self.triangle_k / self.triangle_k.asin(),
        }
    }
}

impl Params {
    /// The driver's peak tip speed (r_0 + R) max|φ̇| must stay below
    /// Mach [`MAX_TIP_MACH`].
    fn check_tip_speed(&self) -> Result<(), ParamError> {
        let radius = self.wing.root_offset_m + self.wing.span_m;
        let speed = self.drive.peak_rate() * radius;
        let limit = MAX_TIP_MACH * SPEED_OF_SOUND_M_S;
        if speed <= limit {
            return Ok(());
        }
        let f_max = self.drive.frequency_hz * limit / speed;
        Err(ParamError::new(
            "drive.frequency_hz",
            shown(self.drive.frequency_hz),
            &format!(
                "must be <= {f_max:.4} Hz at this amplitude and span: the driver's peak tip \
                 speed would be {speed:.3e} m/s, above Mach {MAX_TIP_MACH} ({limit:.0} m/s), where \
                 the incompressible quasi-steady aerodynamics (docs/model.md §4) no longer holds"
            ),
        ))
    }

    /// Check every field against its allowed range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let w = &self.wing;
        positive("wing.span_m", w.span_m)?;
        positive("wing.chord_m", w.chord_m)?;
        positive("wing.thickness_m", w.thickness_m)?;
        positive("wing.density_kg_m3", w.density_kg_m3)?;
        positive("wing.youngs_modulus_pa", w.youngs_modulus_pa)?;
        if !(w.poisson_ratio > -1.0 && w.poisson_ratio < 0.5) {
            return Err(ParamError::new(
                "wing.poisson_ratio",
                shown(w.poisson_ratio),
                "must lie in (-1, 0.5)",
            ));
        }
        non_negative("wing.root_offset_m", w.root_offset_m)?;
        if !(0.0..=MAX_DAMPING_RATIO).contains(&w.structural_damping_ratio) {
            return Err(ParamError::new(
                "wing.structural_damping_ratio",
                shown(w.structural_damping_ratio),
                &format!(
                    "must lie in [0, {MAX_DAMPING_RATIO}] (the damping ratio of the lowest elastic \
                     mode; 1 is critical damping)"
                ),
            ));
        }
        non_negative("hinge.k_alpha_nm_per_rad", self.hinge.k_alpha_nm_per_rad)?;
        let t = &self.thorax;
        non_negative("thorax.k_phi_nm_per_rad", t.k_phi_nm_per_rad)?;
        if t.model == ThoraxModel::Compliant && t.k_phi_nm_per_rad <= 0.0 {
            return Err(ParamError::new(
                "thorax.k_phi_nm_per_rad",
                shown(t.k_phi_nm_per_rad),
                "must be > 0 for the compliant thorax (use model = \"rigid\" for the stiff limit)",
            ));
        }
        non_negative("thorax.driver_mass_kg", t.driver_mass_kg)?;
        non_negative("thorax.lever_m", t.lever_m)?;
        let d = &self.drive;
        positive("drive.frequency_hz", d.frequency_hz)?;
        if !(d.amplitude_deg > 0.0 && d.amplitude_deg <= 180.0) {
            return Err(ParamError::new(
                "drive.amplitude_deg",
                shown(d.amplitude_deg),
                "must lie in (0, 180]",
            ));
        }
        if d.waveform == Waveform::SmoothedTriangle && !(d.triangle_k > 0.0 && d.triangle_k < 1.0) {
            return Err(ParamError::new(
                "drive.triangle_k",
                shown(d.triangle_k),
                "must lie in (0, 1)",
            ));
        }
        non_negative("air.density_kg_m3", self.air.density_kg_m3)?;
        self.check_tip_speed()?;
        let n = &self.numerics;
        in_range("numerics.strips", n.strips)?;
        if n.span_rule == SpanRule::Gauss && n.strips > MAX_GAUSS_POINTS {
            return Err(ParamError::new(
                "numerics.strips",
                n.strips,
                &format!(
                    "must be an integer in [4, {MAX_GAUSS_POINTS}] with span_rule = \"gauss\" \
                     (the points of one Gauss–Legendre rule; use \"midpoint\" for more strips)"
                ),
            ));
        }
        if !(MIN_STEPS_PER_CYCLE..=MAX_STEPS_PER_CYCLE).contains(&n.steps_per_cycle) {
            return Err(ParamError::new(
                "numerics.steps_per_cycle",
                n.steps_per_cycle,
                &format!(
                    "must be an integer in [{MIN_STEPS_PER_CYCLE}, {MAX_STEPS_PER_CYCLE}] (the final \
                     cycle is stored, ~{STORED_BYTES_PER_STEP} bytes a step, and a failed step is \
                     retried at 4x the steps: {MAX_STEPS_PER_CYCLE} caps that at ~{} MB)",
                    4 * MAX_STEPS_PER_CYCLE * STORED_BYTES_PER_STEP / 1_000_000
                ),
            ));
        }
        in_range("numerics.max_cycles", n.max_cycles)?;
        in_range("numerics.quadrature_points", n.quadrature_points)?;
        if !(n.periodic_tol.is_finite() && n.periodic_tol > 0.0 && n.periodic_tol < 1.0) {
            return Err(ParamError::new(
                "numerics.periodic_tol",
                shown(n.periodic_tol),
                "must lie in (0, 1)",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::drive::Drive as Waveforms;

    /// An error message shows a huge or tiny value in exponent form, and
    /// the ordinary ones as typed; the message stays one short line.
    #[test]
    fn error_values_are_shown_compactly() {
        for (v, text) in [(1e308, "1e308"), (-2.5e-7, "-2.5e-7"), (60.0, "60"), (0.3, "0.3"), (0.0, "0")] {
            assert_eq!(shown(v), text);
        }
        let mut p = crate::test_models::hawkmoth();
        p.drive.amplitude_deg = 1e308;
        let e = p.validate().unwrap_err().to_string();
        assert_eq!(e, "drive.amplitude_deg = 1e308: must lie in (0, 180]");
    }

    /// The analytic peak rate is the sampled maximum of the drive's φ̇.
    #[test]
    fn peak_rate_is_the_largest_driver_rate() {
        for waveform in [Waveform::Harmonic, Waveform::SmoothedTriangle] {
            let d = Drive {
                frequency_hz: 25.0,
                amplitude_deg: 60.0,
                waveform,
                triangle_k: 0.9,
            };
            let w = Waveforms {
                amplitude: d.amplitude_deg.to_radians(),
                frequency: d.frequency_hz,
                waveform,
                k: d.triangle_k,
            };
            let sampled = (0..10_000)
                .map(|i| w.state(i as f64 / 10_000.0 / d.frequency_hz).1.abs())
                .fold(0.0, f64::max);
            assert!((sampled / d.peak_rate() - 1.0).abs() < 1e-9, "{waveform:?}");
        }
    }
}
