//! The validation cases. Each file is one reference solution.

pub mod bookkeeping;
pub mod channel;
pub mod dam_break;
pub mod hydrostatic;
pub mod momentum;
pub mod taylor_green;

use crate::harness::Case;

/// Every case, in report order.
pub fn all() -> Vec<Case> {
    vec![
        hydrostatic::CASE_2D,
        hydrostatic::CASE_3D,
        channel::POISEUILLE,
        channel::POISEUILLE_CLEARY_XI,
        channel::POISEUILLE_CONTINUUM_XI,
        channel::COUETTE,
        taylor_green::CASE,
        taylor_green::CASE_CLEARY,
        dam_break::CASE,
        dam_break::CASE_3D,
        bookkeeping::CASE,
        momentum::CASE,
    ]
}
