//! The continuum gas model of the paper (eq 9-12; docs/references.md,
//! "Model notes"): every bath particle carries gas as moles (`GAS_MOLES_FIELD`); its
//! volume fraction eps follows from the ideal gas at the particle's
//! temperature and pressure (`ideal_gas`). The gas moves relative to the
//! liquid with the slip velocity of a drag closure (`closure`: eq 11 by
//! default), by pairwise upwind fluxes that conserve it to round-off
//! (`transport`), and leaves the bath at the free surface (`surface`).
//!
//! Buoyancy (eq 12 in its mixture form: docs/references.md) and swelling (eq 10) need no
//! force of their own here: the fluid core's equation of state acts on the
//! liquid's density rho/(1 - eps) (`sph_fluid::GAS_FRACTION_FIELD`), so a
//! gassy particle expands to hold its gas, the bath level rises by the gas
//! volume, and the SPH momentum equation with the mixture density
//! rho = (1 - eps) rho_l is exactly
//! (1 - eps) rho_l Dv/Dt = (1 - eps) rho_l g - grad P + div tau.
//! A separate -eps g force on top would count the buoyancy twice.

pub mod closure;
pub mod config;
pub mod dissolved;
pub mod dissolved_config;
pub mod ideal_gas;
pub mod source;
pub mod surface;
pub mod transport;

pub use closure::{ConstantSlip, DragClosure, LinearDrag};
pub use config::{BlockGasKeys, GasConfig, GasSourceConfig, PressureGradientKind, SlipClosureKind};
pub use dissolved::{DissolvedGas, Solubility, SolubilityLaw, Solute, SoluteTable};
pub use dissolved_config::{DissolvedGasConfig, MaterialSoluteKeys};
pub use source::FixedSource;
pub use transport::{GasLedger, GasTransport};
