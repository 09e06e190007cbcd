//! What a `[vehicle]` needs to know about its optimised wing: springs,
//! lift against weight, power, what the actuator must supply, hover time.
//! Every wing of the vehicle is the simulated wing (identical, symmetric).

use std::fmt::Write as _;

use serde::Serialize;

use crate::format::{deg, qty, sig3};
use crate::design::{DriverPeaks, PowerMeasure, Vehicle};
use crate::params::{Params, ThoraxModel};
use crate::simulate::SimResult;

/// `summary.json` → `vehicle`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VehicleReport {
    pub mass_kg: f64,
    pub wings: u32,
    pub weight_n: f64,
    pub lift_margin: f64,
    /// Whether the design meets every `[optimize]` constraint.
    pub feasible: bool,
    /// The chosen design.
    pub k_alpha_nm_per_rad: f64,
    /// Absent for the rigid thorax.
    pub k_phi_nm_per_rad: Option<f64>,
    pub amplitude_deg: f64,
    pub frequency_hz: f64,
    pub lift_per_wing_n: f64,
    pub total_lift_n: f64,
    /// Total lift / weight.
    pub lift_to_weight: f64,
    /// Which mean power the powers below are (the problem's `power`).
    pub power_measure: PowerMeasure,
    pub power_per_wing_w: f64,
    pub total_power_w: f64,
    /// Total power / mass.
    pub specific_power_w_per_kg: f64,
    /// max |Q_φ(t)| of one wing's driver over the cycle.
    pub peak_driver_torque_nm: f64,
    /// max P(t) of one wing's driver over the cycle.
    pub peak_driver_power_w: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub battery_wh: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drivetrain_efficiency: Option<f64>,
    /// battery_wh · 3600 · drivetrain_efficiency / total_power_w, when both are given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hover_time_s: Option<f64>,
}

impl VehicleReport {
    /// The report of `vehicle` flying the wing `params` whose simulation
    /// (with its final cycle) is `r`; `None` when `r` has no final cycle.
    pub fn new(
        vehicle: &Vehicle,
        params: &Params,
        r: &SimResult,
        power_measure: PowerMeasure,
        feasible: bool,
    ) -> Option<VehicleReport> {
        let peaks = DriverPeaks::of(&r.final_cycle)?;
        let wings = f64::from(vehicle.wings);
        let power = match power_measure {
            PowerMeasure::Net => r.mean_power_w,
            PowerMeasure::Positive => r.mean_positive_power_w,
        };
        let total_lift = wings * r.mean_lift_n;
        let total_power = wings * power;
        Some(VehicleReport {
            mass_kg: vehicle.mass_kg,
            wings: vehicle.wings,
            weight_n: vehicle.weight_n(),
            lift_margin: vehicle.lift_margin,
            feasible,
            k_alpha_nm_per_rad: params.hinge.k_alpha_nm_per_rad,
            k_phi_nm_per_rad: (params.thorax.model == ThoraxModel::Compliant)
                .then_some(params.thorax.k_phi_nm_per_rad),
            amplitude_deg: params.drive.amplitude_deg,
            frequency_hz: params.drive.frequency_hz,
            lift_per_wing_n: r.mean_lift_n,
            total_lift_n: total_lift,
            lift_to_weight: total_lift / vehicle.weight_n(),
            power_measure,
            power_per_wing_w: power,
            total_power_w: total_power,
            specific_power_w_per_kg: total_power / vehicle.mass_kg,
            peak_driver_torque_nm: peaks.torque_nm,
            peak_driver_power_w: peaks.power_w,
            battery_wh: vehicle.battery_wh,
            drivetrain_efficiency: vehicle.drivetrain_efficiency,
            hover_time_s: vehicle.hover_time_s(total_power),
        })
    }
}

/// A duration in s, or min from a minute on.
fn duration(s: f64) -> String {
    if s.abs() >= 60.0 {
        qty(s / 60.0, "min")
    } else {
        qty(s, "s")
    }
}

/// The human summary of a vehicle report (indented lines).
pub fn vehicle_text(v: &VehicleReport) -> String {
    let mut t = String::new();
    // Writing into a String cannot fail.
    let _ = writeln!(
        t,
        "  vehicle: {}, {} wings, weight {} (lift margin {}){}",
        if v.mass_kg < 1e-3 {
            qty(v.mass_kg * 1e6, "mg")
        } else {
            qty(v.mass_kg * 1e3, "g")
        },
        v.wings,
        qty(v.weight_n, "N"),
        sig3(v.lift_margin),
        if v.feasible {
            ""
        } else {
            "; this design does NOT meet the constraints"
        }
    );
    let k_phi = v.k_phi_nm_per_rad.map_or("rigid thorax".to_string(), |k| {
        format!("k_φ {}", qty(k, "N·m/rad"))
    });
    let _ = writeln!(
        t,
        "    use: k_α {}, {k_phi}, amplitude {} at {}",
        qty(v.k_alpha_nm_per_rad, "N·m/rad"),
        deg(v.amplitude_deg),
        qty(v.frequency_hz, "Hz")
    );
    let _ = writeln!(
        t,
        "    lift: {} per wing, {} total = {} × weight",
        qty(v.lift_per_wing_n, "N"),
        qty(v.total_lift_n, "N"),
        sig3(v.lift_to_weight)
    );
    let measure = match v.power_measure {
        PowerMeasure::Net => "net P̄",
        PowerMeasure::Positive => "positive P̄₊",
    };
    let _ = writeln!(
        t,
        "    mechanical power ({measure}): {} per wing, {} total; specific power {}",
        qty(v.power_per_wing_w, "W"),
        qty(v.total_power_w, "W"),
        qty(v.specific_power_w_per_kg, "W/kg")
    );
    let _ = writeln!(
        t,
        "    each wing's driver must supply: peak torque {}, peak power {}",
        qty(v.peak_driver_torque_nm, "N·m"),
        qty(v.peak_driver_power_w, "W")
    );
    match (v.hover_time_s, v.battery_wh, v.drivetrain_efficiency) {
        (Some(h), Some(b), Some(e)) => {
            let _ = writeln!(
                t,
                "    hover time: {} on {} at drivetrain efficiency {}",
                duration(h),
                qty(b, "W·h"),
                sig3(e)
            );
        }
        _ => {
            let _ = writeln!(
                t,
                "    hover time: not computed (needs vehicle.battery_wh and vehicle.drivetrain_efficiency)"
            );
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::tests::sample_result;
    use crate::problem::HAWKMOTH_BENCHMARK;

    #[test]
    fn totals_follow_from_one_wing() {
        let p = crate::problem::ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[])
            .unwrap()
            .params;
        let v = Vehicle {
            mass_kg: 0.004,
            wings: 2,
            lift_margin: 1.0,
            battery_wh: Some(0.1),
            drivetrain_efficiency: Some(0.5),
        };
        // sample: L̄ 0.021 N, P̄ 0.05 W, P̄₊ 0.07 W, torque and power 0..3.
        let r = VehicleReport::new(&v, &p, &sample_result(), PowerMeasure::Positive, true).unwrap();
        assert!((r.total_lift_n - 0.042).abs() < 1e-15);
        assert!((r.lift_to_weight - 0.042 / (0.004 * 9.81)).abs() < 1e-12);
        assert!((r.total_power_w - 0.14).abs() < 1e-15);
        assert!((r.specific_power_w_per_kg - 35.0).abs() < 1e-9);
        // 0.1 W·h · 3600 · 0.5 / 0.14 W.
        assert!((r.hover_time_s.unwrap() - 180.0 / 0.14).abs() < 1e-9);
        assert_eq!((r.peak_driver_torque_nm, r.peak_driver_power_w), (3.0, 3.0));
        assert_eq!(r.k_phi_nm_per_rad, Some(3e-2));
        let text = vehicle_text(&r);
        assert!(
            text.contains("lift: 0.0210 N per wing, 0.0420 N total"),
            "{text}"
        );
        assert!(text.contains("hover time: 21.4 min on 0.100 W·h"), "{text}");
        let mut empty = sample_result();
        empty.final_cycle = Default::default();
        assert!(VehicleReport::new(&v, &p, &empty, PowerMeasure::Net, true).is_none());
    }
}
