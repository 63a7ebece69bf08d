//! Rigid reactive pellets: parry shapes sampled into SPH particles, Newton-Euler motion, contacts and surface reaction (filled by a later issue).
