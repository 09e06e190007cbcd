//! Numbers for people: three significant figures and a unit
//! (`k_α 3.79e-4 N·m/rad`, `amplitude 43.4°`, `L̄ 0.0238 N`).

use crate::design::DesignVariable;

/// `v` to three significant figures: fixed notation for 0.01 ≤ |v| < 10⁴,
/// otherwise scientific (`3.79e-4`).
pub fn sig3(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let mag = v.abs().log10().floor();
    if (-2.0..4.0).contains(&mag) {
        let decimals = (2.0 - mag).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

/// `v unit` with [`sig3`].
pub fn qty(v: f64, unit: &str) -> String {
    format!("{} {unit}", sig3(v))
}

/// An angle in degrees to 0.1°.
pub fn deg(v: f64) -> String {
    format!("{v:.1}°")
}

/// The symbol and unit of a design variable, for text output.
pub fn variable_label(var: DesignVariable) -> (&'static str, &'static str) {
    match var {
        DesignVariable::KAlpha => ("k_α", "N·m/rad"),
        DesignVariable::KPhi => ("k_φ", "N·m/rad"),
        DesignVariable::Amplitude => ("amplitude", "°"),
        DesignVariable::Frequency => ("frequency", "Hz"),
    }
}

/// `k_α 3.79e-4 N·m/rad`, `amplitude 43.4°`.
pub fn variable(var: DesignVariable, value: f64) -> String {
    match variable_label(var) {
        (name, "°") => format!("{name} {}", deg(value)),
        (name, unit) => format!("{name} {}", qty(value, unit)),
    }
}

/// [`variable`] for a variable named by its key (`k_alpha_nm_per_rad`); the
/// key and a plain number for an unknown one.
pub fn variable_by_key(key: &str, value: f64) -> String {
    [
        DesignVariable::KAlpha,
        DesignVariable::KPhi,
        DesignVariable::Amplitude,
        DesignVariable::Frequency,
    ]
    .into_iter()
    .find(|v| v.key() == key)
    .map_or_else(|| format!("{key} {}", sig3(value)), |v| variable(v, value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_significant_figures() {
        assert_eq!(sig3(3.7912e-4), "3.79e-4");
        assert_eq!(sig3(0.023812), "0.0238");
        assert_eq!(sig3(0.13701), "0.137");
        assert_eq!(sig3(43.36), "43.4");
        assert_eq!(sig3(1234.5), "1234");
        assert_eq!(sig3(-0.5), "-0.500");
        assert_eq!(sig3(2.5e5), "2.50e5");
        assert_eq!(sig3(0.0), "0");
    }

    #[test]
    fn variables_with_units() {
        assert_eq!(
            variable(DesignVariable::Amplitude, 43.36),
            "amplitude 43.4°"
        );
        assert_eq!(
            variable(DesignVariable::KAlpha, 3.7912e-4),
            "k_α 3.79e-4 N·m/rad"
        );
        assert_eq!(
            variable_by_key("k_phi_nm_per_rad", 0.03),
            "k_φ 0.0300 N·m/rad"
        );
        assert_eq!(variable_by_key("frequency_hz", 25.0), "frequency 25.0 Hz");
    }
}
