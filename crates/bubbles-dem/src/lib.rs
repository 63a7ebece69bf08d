//! Discrete DEM bubbles coupled to the SPH bath: drag, contacts, coalescence, foam (filled by a later issue).
