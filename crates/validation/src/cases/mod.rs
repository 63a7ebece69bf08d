//! The validation cases. Each file is one reference solution.

pub mod bookkeeping;
pub mod bubble_breakup;
pub mod bubble_growth;
pub mod bubble_nucleation;
pub mod bubbles;
pub mod channel;
pub mod dam_break;
pub mod dissolved_gas;
pub mod extremes;
pub mod flotation;
pub mod frozen_shell;
pub mod frozen_shell_moving;
pub mod gas_handover;
pub mod gas_reaction;
pub mod gas_transport;
pub mod heat_energy;
pub mod heat_flux;
pub mod heat_held_walls;
pub mod heat_slabs;
pub mod heat_uniform;
pub mod hydrostatic;
pub mod inclined_film;
pub mod momentum;
pub mod natural_convection;
pub mod pellet_float;
pub mod pellet_free;
pub mod pellet_neutral;
pub mod pellet_pile;
pub mod pellet_rise_3d;
pub mod pellet_spin;
pub mod pellet_torque;
pub mod shrinking_core;
pub mod stefan;
pub mod still_bath;
pub mod taylor_green;
pub mod viscous_heating;

use crate::harness::Case;

/// Every case, in report order.
pub fn all() -> Vec<Case> {
    vec![
        hydrostatic::CASE_2D,
        hydrostatic::CASE_3D,
        still_bath::CASE,
        channel::POISEUILLE,
        channel::COUETTE,
        channel::POISEUILLE_ISOTROPIC,
        channel::POISEUILLE_FREE_SLIP_LID,
        inclined_film::CASE,
        taylor_green::CASE,
        taylor_green::CASE_CLEARY,
        dam_break::CASE,
        dam_break::CASE_3D,
        bookkeeping::CASE,
        momentum::CASE,
        heat_slabs::CASE_K10,
        heat_slabs::CASE_K1000,
        heat_uniform::CASE,
        heat_uniform::CASE_ETA,
        stefan::CASE_ST01,
        stefan::CASE_ST1,
        heat_energy::CASE,
        dissolved_gas::CASE,
        bubble_growth::CASE,
        bubble_nucleation::CASE,
        bubble_breakup::CASE,
        heat_flux::CASE,
        heat_held_walls::CASE,
        frozen_shell::CASE,
        frozen_shell_moving::CASE,
        viscous_heating::CASE,
        natural_convection::CASE,
        natural_convection::OPEN,
        pellet_free::CASE,
        pellet_neutral::CASE,
        pellet_neutral::CASE_3D,
        pellet_neutral::CASE_MOMENTUM,
        pellet_float::CASE_FLOAT,
        pellet_float::CASE_RISE,
        pellet_rise_3d::CASE,
        pellet_pile::CASE,
        pellet_torque::CASE,
        pellet_torque::CASE_3D,
        gas_transport::CASE_CLOSED,
        gas_transport::CASE_KYNCH,
        gas_transport::CASE_LEVEL,
        gas_handover::CASE,
        gas_handover::CASE_FLOOR,
        gas_reaction::CASE_FIRST_ORDER,
        shrinking_core::CASE,
        shrinking_core::CASE_CONVERGENCE,
        gas_reaction::CASE_PLUME,
        pellet_spin::CASE,
        bubbles::CASE_RISE,
        bubbles::CASE_RISE_TWO_WAY,
        bubbles::CASE_COLLISION,
        bubbles::CASE_EVENTS,
        bubbles::CASE_FOAM,
        bubbles::CASE_MOMENTUM,
        bubbles::CASE_UNDER_PLATE,
        bubbles::CASE_COLUMN,
        bubbles::CASE_LIFT,
        flotation::CASE,
        extremes::CASE,
    ]
}
