//! Problems with known answers, shared by tests, benches and examples.

use crate::params::*;

/// The hawkmoth-like benchmark of MODEL.md §6 (compliant thorax), with the
/// readings of the doubtful printed values used by the shipped problem file.
pub fn hawkmoth() -> Params {
    Params {
        wing: Wing {
            span_m: 0.06,
            chord_m: 0.02,
            thickness_m: 0.001,
            density_kg_m3: 50.0,
            youngs_modulus_pa: 1e9,
            poisson_ratio: 0.3,
            root_offset_m: 0.0,
        },
        hinge: Hinge {
            k_alpha_nm_per_rad: 5e-4,
        },
        thorax: Thorax {
            model: ThoraxModel::Compliant,
            k_phi_nm_per_rad: 3e-2,
            driver_mass_kg: 0.0,
            lever_m: 0.0,
        },
        drive: Drive {
            frequency_hz: 25.0,
            amplitude_deg: 60.0,
            waveform: Waveform::Harmonic,
            triangle_k: 0.9,
        },
        air: Air {
            density_kg_m3: 1.225,
        },
        numerics: Numerics::default(),
    }
}
