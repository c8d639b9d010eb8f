//! Drilling-fluid forces on a segment: Darcy–Weisbach axial drag from the pipe and annular
//! flow (Eronini 1978; thesis eq 3.12–3.14) and viscous resistance to rotation (eq 3.19–3.20).

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// Mud properties and flow-loss coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FluidConfig {
    /// mud density [kg/m³] (docs/MODEL.md §3.4: 1198; Appx C 1200)
    #[serde(deserialize_with = "quantity::de::density")]
    pub mud_density: f64,
    /// Weisbach friction factor inside the pipe [-] (Appx C 0.017)
    pub friction_factor_inner: f64,
    /// Weisbach friction factor in the annulus [-] (Appx C 0.017)
    pub friction_factor_outer: f64,
    /// equivalent viscosity for the fluid resistance to rotation [Pa·s] (Appx C 0.03)
    #[serde(deserialize_with = "quantity::de::viscosity")]
    pub rotational_viscosity: f64,
    /// buoyancy factor [-]; `None` computes 1 − ρ_mud/ρ_steel per section. Appx C fixes 0.85.
    pub buoyancy_factor: Option<f64>,
}

impl Default for FluidConfig {
    fn default() -> Self {
        FluidConfig {
            mud_density: 1198.0,
            friction_factor_inner: 0.017,
            friction_factor_outer: 0.017,
            rotational_viscosity: 0.03,
            buoyancy_factor: Some(0.85),
        }
    }
}

impl FluidConfig {
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        // The coefficients' ranges are the parameter table's; the buoyancy factor is not a
        // parameter (None: computed from the densities).
        if let Some(bf) = self.buoyancy_factor {
            if !(bf.is_finite() && (0.0..=1.0).contains(&bf)) {
                return Err(ConfigError::Field {
                    field: "fluid.buoyancy_factor",
                    value: bf,
                    why: "must be in [0, 1]",
                });
            }
        }
        Ok(())
    }
}

/// Per-segment hydraulic coefficients, fixed by geometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentHydraulics {
    /// 1 / (π r_i²): pipe flow velocity per unit flow rate [1/m²] (0 for a solid body)
    pub pipe_velocity_per_flow: f64,
    /// 1 / (π (r_w² − r_o²)): annular velocity per unit flow rate [1/m²]
    pub annulus_velocity_per_flow: f64,
    /// α_p ρ_m π r_i Δx / 4 [kg/m] (eq 3.14)
    pub pipe_drag: f64,
    /// α_a ρ_m π (r_w + r_o) Δx / 4 [kg/m] (eq 3.13)
    pub annulus_drag: f64,
    /// R_viscous·Δx = 2π μ_e r_o³ / (r_w − r_o)·Δx [N·m·s/rad] (eq 3.19–3.20)
    pub rotational_damping: f64,
}

impl SegmentHydraulics {
    pub fn new(fluid: &FluidConfig, r_o: f64, r_i: f64, r_w: f64, dx: f64) -> Self {
        use std::f64::consts::PI;
        let pipe_velocity_per_flow = if r_i > 0.0 {
            1.0 / (PI * r_i * r_i)
        } else {
            0.0
        };
        SegmentHydraulics {
            pipe_velocity_per_flow,
            annulus_velocity_per_flow: 1.0 / (PI * (r_w * r_w - r_o * r_o)),
            pipe_drag: fluid.friction_factor_inner * fluid.mud_density * PI * r_i * dx / 4.0,
            // Eq 3.13 uses r_w + r_o: the whole annular pressure loss ΔP·π(r_w² − r_o²) of
            // eq 3.12 is taken by the moving pipe, as in Eronini's model.
            annulus_drag: fluid.friction_factor_outer * fluid.mud_density * PI * (r_w + r_o) * dx
                / 4.0,
            rotational_damping: 2.0 * PI * fluid.rotational_viscosity * r_o.powi(3) / (r_w - r_o)
                * dx,
        }
    }

    /// Net axial fluid force on the segment, positive downhole [N], for flow rate `q` [m³/s]
    /// (down the pipe, up the annulus) and segment velocity `v` (downhole +) [m/s].
    /// Eq 3.15/4.8: F_p − F_A, inner flow drags the pipe down, annular flow drags it up.
    #[inline]
    pub fn axial_force(&self, q: f64, v: f64) -> f64 {
        let v_pipe = q * self.pipe_velocity_per_flow - v; // fluid relative to the pipe, down +
        let v_annulus = q * self.annulus_velocity_per_flow + v; // fluid relative to the pipe, up +
        self.pipe_drag * v_pipe * v_pipe.abs() - self.annulus_drag * v_annulus * v_annulus.abs()
    }

    /// Fluid torque resisting rotation at speed `omega` [N·m] (eq 3.19).
    #[inline]
    pub fn torque(&self, omega: f64) -> f64 {
        self.rotational_damping * omega
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pipe_flow_drags_down_annular_flow_drags_up() {
        let fluid = FluidConfig::default();
        let h = SegmentHydraulics::new(&fluid, 0.0505, 0.041, 0.10, 100.0);
        let q = 0.022;
        let v_p = q / (std::f64::consts::PI * 0.041f64.powi(2));
        let v_a = q / (std::f64::consts::PI * (0.01 - 0.0505f64.powi(2)));
        let down = 0.017 * 1198.0 * std::f64::consts::PI * 0.041 * 100.0 / 4.0 * v_p * v_p;
        let up = 0.017 * 1198.0 * std::f64::consts::PI * (0.1 + 0.0505) * 100.0 / 4.0 * v_a * v_a;
        let f = h.axial_force(q, 0.0);
        assert!(
            (f - (down - up)).abs() < 1e-9 * down,
            "{f} vs {}",
            down - up
        );
        // a pipe moving down faster than the inner flow feels the inner fluid holding it back
        assert!(h.axial_force(0.0, 1.0) < 0.0);
        assert_eq!(h.axial_force(0.0, 0.0), 0.0);
        // eq 3.20 for DP: 2π·0.03·0.0505³/(0.1 − 0.0505)·100 m
        let r = 2.0 * std::f64::consts::PI * 0.03 * 0.0505f64.powi(3) / 0.0495 * 100.0;
        assert!((h.torque(2.0) - 2.0 * r).abs() < 1e-12);
    }
}
