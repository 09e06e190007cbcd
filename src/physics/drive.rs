//! The prescribed driver angle φ(t) (docs/model.md §5), written once for any
//! scalar type so that φ̇ and φ̈ come exactly from second-order duals.

use num_dual::{second_derivative, DualNum};

use crate::params::Waveform;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Half-stroke amplitude φ_m (rad); 0 holds the driver still.
    pub amplitude: f64,
    /// Flapping frequency f (Hz).
    pub frequency: f64,
    pub waveform: Waveform,
    /// Triangle smoothing K.
    pub k: f64,
}

impl Drive {
    /// φ(t): φ_m sin(2πft), or φ_m arcsin(K sin 2πft)/arcsin K.
    pub fn angle<D: DualNum<Primitive = f64>>(&self, t: D) -> D {
        let s = (t * (2.0 * std::f64::consts::PI * self.frequency)).sin();
        match self.waveform {
            Waveform::Harmonic => s * self.amplitude,
            Waveform::SmoothedTriangle => (s * self.k).asin() * (self.amplitude / self.k.asin()),
        }
    }

    /// (φ, φ̇, φ̈) at time t.
    pub fn state(&self, t: f64) -> (f64, f64, f64) {
        second_derivative(|x| self.angle(x), t)
    }

    pub fn period(&self) -> f64 {
        1.0 / self.frequency
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_derivatives_are_exact() {
        let d = Drive {
            amplitude: 1.0,
            frequency: 25.0,
            waveform: Waveform::Harmonic,
            k: 0.9,
        };
        let w = 2.0 * std::f64::consts::PI * 25.0;
        let t = 0.0123;
        let (p, pd, pdd) = d.state(t);
        assert!((p - (w * t).sin()).abs() < 1e-15);
        assert!((pd - w * (w * t).cos()).abs() < 1e-11);
        assert!((pdd + w * w * (w * t).sin()).abs() < 1e-8);
    }

    /// The smoothed triangle peaks at ±φ_m and tends to a triangle as K → 1.
    #[test]
    fn triangle_reaches_amplitude() {
        let d = Drive {
            amplitude: 1.6,
            frequency: 40.5,
            waveform: Waveform::SmoothedTriangle,
            k: 0.9,
        };
        let (p, pd, _) = d.state(0.25 / 40.5);
        assert!((p - 1.6).abs() < 1e-12 && pd.abs() < 1e-9);
    }
}
