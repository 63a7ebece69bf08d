//! The gas ledger across every form it takes in a run: made (reactions,
//! fixed sources, injected bubbles, what the bath held at the start) =
//! dissolved + continuum + in bubbles + vented (by the continuum at the
//! free surface and by bursting bubbles). Each term is the owning model's
//! own: totals of its state now, or sums it accumulated as it went, never
//! one inferred from another, so the error is the round-off of every
//! hand-over between the forms (a reaction's split, growth and
//! dissolution, nucleation, the continuum-to-discrete hand-over).
//! Bookkeeping only: the physics is in the models.

use crate::SceneDim;
use sph_fluid::{Real, Scheme};
use sph_kernels::Space;

/// The terms of the ledger, mol (per metre of depth in 2D).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GasAcrossForms {
    /// Made by reactions and sources, and in the bath at the start.
    pub made: Real,
    /// Dissolved in the bath now.
    pub dissolved: Real,
    /// In the continuum gas now.
    pub continuum: Real,
    /// In the bubbles now.
    pub bubbles: Real,
    /// Vented so far by the continuum and by bursting bubbles.
    pub vented: Real,
}

impl GasAcrossForms {
    /// made - dissolved - continuum - bubbles - vented.
    pub fn error(&self) -> Real {
        self.made - self.dissolved - self.continuum - self.bubbles - self.vented
    }
}

/// The ledger of a run with at least two forms of gas (None with one or
/// none: each model's own ledger covers it).
#[allow(unused_mut, unused_variables)]
pub fn gas_across_forms<const D: usize>(scheme: &Scheme<D>) -> Option<GasAcrossForms>
where
    Space<D>: SceneDim<D>,
{
    let mut l = GasAcrossForms::default();
    let mut forms = 0;
    let p = &scheme.fluid.particles;
    #[cfg(feature = "gas")]
    {
        if let Some(g) = scheme.get::<gas_continuum::GasTransport<D>>() {
            forms += 1;
            let n = p.scalar(sph_fluid::GAS_MOLES_FIELD).unwrap_or(&[]);
            l.continuum = gas_continuum::GasTransport::<D>::in_bath(p, n);
            l.made += g.ledger.initial + g.ledger.fixed;
            l.vented += g.ledger.vented;
        }
        if let Some(d) = scheme.get::<gas_continuum::DissolvedGas>() {
            forms += 1;
            l.dissolved = gas_continuum::DissolvedGas::total(p);
            l.made += d.ledger.initial;
        }
    }
    #[cfg(feature = "bubbles")]
    if let Some(b) = scheme.get::<bubbles_dem::BubblePhase<D>>() {
        forms += 1;
        l.bubbles = b.in_bubbles();
        l.made += b.ledger().injected;
        l.vented += b.ledger().vented;
    }
    // A reaction's gas: the share it dissolves (`dissolved_fraction`) where
    // the bath carries dissolved gas, the rest where it carries the
    // continuum's (the pellets place each only where its field exists; a
    // share with no field to go to is not made into any form here).
    #[cfg(feature = "pellets")]
    if let Some(ph) = scheme.get::<rigid_pellets::PelletPhase<D>>()
        && let Some(r) = ph.reaction.as_ref()
    {
        let total: Real = r.gas_generated.iter().sum();
        let f = ph.dissolved_fraction;
        let dissolves = f > 0.0 && p.scalar(sph_fluid::fields::DISSOLVED_GAS).is_some();
        let releases = p.scalar(sph_fluid::GAS_MOLES_FIELD).is_some();
        let share = match (dissolves, releases) {
            (true, true) => 1.0,
            (true, false) => f,
            (false, true) => 1.0,
            (false, false) => 0.0,
        };
        l.made += share * total;
    }
    // Every term is this process's: combined over the domain by the
    // scheme's reduction, like the models' own ledgers.
    let r = scheme.reduction();
    for term in [
        &mut l.made,
        &mut l.dissolved,
        &mut l.continuum,
        &mut l.bubbles,
        &mut l.vented,
    ] {
        *term = r.sum(&[*term]);
    }
    (forms >= 2).then_some(l)
}

/// The ledger's columns for diagnostics.csv (none with fewer than two forms).
pub fn columns<const D: usize>(scheme: &Scheme<D>) -> Vec<(String, Real)>
where
    Space<D>: SceneDim<D>,
{
    match gas_across_forms(scheme) {
        Some(l) => vec![
            ("gas_made [mol]".into(), l.made),
            ("gas_all_forms_error [mol]".into(), l.error()),
        ],
        None => Vec::new(),
    }
}
