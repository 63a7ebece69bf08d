//! Continuum gas on the SPH particles: slip from the drag balance (paper eq 9-12), buoyancy and venting (filled by a later issue).
