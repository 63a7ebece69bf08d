//! Heat transfer with latent heat (paper eq 7-8): enthalpy per unit mass is
//! evolved, temperature and solid fraction are recovered from it.

pub mod buoyancy;
pub mod conduction;
pub mod config;
pub mod enthalpy;

pub use buoyancy::ThermalBuoyancy;
pub use conduction::{
    ConductionEq7, ENTHALPY, SOLID_FRACTION, TEMPERATURE, WALL_HEAT_FLUX, thermal_density,
    thermal_mass,
};
pub use config::{
    BlockHeatKeys, DEFAULT_SOLID_VISCOSITY_RATIO, HeatConfig, InitialTemperatureKeys,
    MaterialHeatKeys, Property, WallHeatKeys,
};
pub use enthalpy::{EnthalpyCurve, ThermalMaterial};
