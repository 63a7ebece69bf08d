//! The heavy entry points (assembly, `initialise`, `step`) compiled once,
//! in this crate, for 2 and 3 dimensions. Rust shares no generic
//! instantiations between crates in an optimised build, so a crate that
//! calls `assemble::scheme::<2>` or `Scheme::<2>::step` itself (the
//! validation cases, the driver's tests) compiles the whole scheme, every
//! model's step included, a second time. Called through these it links to
//! this crate's copy: the same machine code, one call per step through a
//! non-inlined function, and a shorter build of the README's test command
//! (docs/performance.md, "Build time").

use crate::assemble;
use crate::scene::{LoadedScene, SceneError};
use sph_fluid::{Scheme, SchemeError};
use std::any::Any;

/// Builds a scene's scheme (`assemble::scheme`), from this crate's copy.
pub fn scheme<const D: usize>(s: &LoadedScene) -> Result<Scheme<D>, SceneError> {
    if s.scene.dimension != D {
        return Err(s.invalid(
            "dimension",
            format!(
                "the scene is {}-dimensional, built here as {D}-dimensional",
                s.scene.dimension
            ),
        ));
    }
    let mut out: Option<Result<Scheme<D>, SceneError>> = None;
    let slot = &mut out as &mut dyn Any;
    if let Some(o) = slot.downcast_mut::<Option<Result<Scheme<2>, SceneError>>>() {
        *o = Some(scheme_2d(s));
    } else if let Some(o) = slot.downcast_mut::<Option<Result<Scheme<3>, SceneError>>>() {
        *o = Some(scheme_3d(s));
    }
    out.unwrap_or_else(|| Err(s.invalid("dimension", "must be 2 or 3")))
}

/// `Scheme::initialise`, from this crate's copy.
pub fn initialise<const D: usize>(sim: &mut Scheme<D>) -> Result<(), SchemeError> {
    let any = sim as &mut dyn Any;
    if let Some(s) = any.downcast_mut::<Scheme<2>>() {
        return initialise_2d(s);
    }
    match any.downcast_mut::<Scheme<3>>() {
        Some(s) => initialise_3d(s),
        // Another dimension (built by hand from the physics crates) calls
        // `Scheme::initialise` itself: a generic fallback here would be
        // compiled into every caller, the cost this module saves.
        None => Err(not_2_or_3(D)),
    }
}

/// `Scheme::step`, from this crate's copy.
pub fn step<const D: usize>(sim: &mut Scheme<D>) -> Result<(), SchemeError> {
    let any = sim as &mut dyn Any;
    if let Some(s) = any.downcast_mut::<Scheme<2>>() {
        return step_2d(s);
    }
    match any.downcast_mut::<Scheme<3>>() {
        Some(s) => step_3d(s),
        None => Err(not_2_or_3(D)),
    }
}

#[inline(never)]
fn scheme_2d(s: &LoadedScene) -> Result<Scheme<2>, SceneError> {
    assemble::scheme::<2>(s)
}

#[inline(never)]
fn scheme_3d(s: &LoadedScene) -> Result<Scheme<3>, SceneError> {
    assemble::scheme::<3>(s)
}

#[inline(never)]
fn initialise_2d(s: &mut Scheme<2>) -> Result<(), SchemeError> {
    s.initialise()
}

#[inline(never)]
fn initialise_3d(s: &mut Scheme<3>) -> Result<(), SchemeError> {
    s.initialise()
}

#[inline(never)]
fn step_2d(s: &mut Scheme<2>) -> Result<(), SchemeError> {
    s.step()
}

#[inline(never)]
fn step_3d(s: &mut Scheme<3>) -> Result<(), SchemeError> {
    s.step()
}

fn not_2_or_3(d: usize) -> SchemeError {
    SchemeError::Fluid(sph_fluid::FluidError::Setup(format!(
        "pyro_driver::compiled steps 2- and 3-dimensional schemes, not {d}-dimensional ones: call Scheme::step"
    )))
}
