//! Checkpoints: the whole simulation state in bincode behind a header that
//! names the format, the dimension, the payload length and a checksum, so a
//! truncated, corrupted or foreign file is refused with a clear reason.
//! Written atomically (temporary file, then rename).

use serde::{Deserialize, Serialize};
use sph_fluid::FluidSystem;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"PYROCKPT";
// 2: discrete phases' states (pellets) added.
// 3: scalar transports' states (the gas ledger) added.
// 4: the gas ledger's hand-over, initial and fixed terms, the bubbles'
//    from-continuum ledger and hand-over count.
// 5: the bubbles' fines.
// 6: the pellets at a fine in its bath sample.
// 7: the fluid's wall-guard count; [[wall]] blocks displace fluid (a
//    format-6 state of such a scene holds fluid inside its walls).
// 8: a tank's default wall is thinner (`TankSpec::layers_or_default`): the
//    particles rebuilt from a format-7 scene would not match its state
//    (pellets' particle ids shift with the wall count).
// 9: a bubble keeps the bath's half-step velocity sampled on its path,
//    that step's size and the bubbles' push on the liquid there (the
//    liquid's acceleration at it two-way); the bubbles' surface marks keep
//    how many markings since the last of all shares; the fluid keeps the
//    wall guard's deepest move.
const FORMAT: u32 = 9;
const HEADER: usize = 8 + 4 + 4 + 8 + 8;

/// Where the run's output schedule stood.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// Simulated time of the next particle frame, s.
    pub next_frame: f64,
    /// Number of the next frame file (`particles_NNNNN.vtu`).
    pub frame_index: u64,
    /// Simulated time of the next diagnostics row, s.
    pub next_diagnostics: f64,
    /// Simulated time of the next checkpoint, s.
    pub next_checkpoint: f64,
    /// Wall-clock time spent before this checkpoint, s.
    pub wall_seconds: f64,
    /// The step of the last diagnostics row (none yet: `None`).
    #[serde(default)]
    pub last_row_step: Option<u64>,
}

/// The contents of `checkpoint.bin`: the whole state of a run in `D` dimensions.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint<const D: usize> {
    /// Version of the `pyro` that wrote it.
    pub pyro_version: String,
    /// The scene file's text, validated again on resume.
    pub scene_source: String,
    /// The scene file's path, for messages.
    pub scene_path: PathBuf,
    /// The particles and the fluid state.
    pub fluid: FluidSystem<D>,
    /// Each discrete phase's `save_state`, by name.
    pub phases: Vec<(String, Vec<u8>)>,
    /// Each scalar transport's `save_state`, by field name.
    #[serde(default)]
    pub transports: Vec<(String, Vec<u8>)>,
    /// Where the output schedule stood.
    pub schedule: Schedule,
}

/// Why a checkpoint cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file cannot be read (e.g. it is missing).
    #[error("cannot read checkpoint {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file does not start with the checkpoint magic bytes.
    #[error("{path} is not a pyro checkpoint (bad magic bytes)")]
    Foreign {
        /// The file.
        path: PathBuf,
    },
    /// The file is of a checkpoint format this build does not read.
    #[error("{path}: checkpoint format {found} is not supported (this pyro reads format {FORMAT})")]
    Format {
        /// The file.
        path: PathBuf,
        /// The format number in the file's header.
        found: u32,
    },
    /// The file is shorter or longer than its header says, or shorter than the header.
    #[error("{path} is truncated: header promises {expected} payload bytes, file has {found}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Payload length the header promises (or the header's own length), bytes.
        expected: u64,
        /// Length the file has after the header (or in all), bytes.
        found: u64,
    },
    /// The payload does not match the header's checksum.
    #[error("{path} is corrupt: checksum mismatch")]
    Corrupt {
        /// The file.
        path: PathBuf,
    },
    /// The stored state has another dimension than the one asked for, or not 2 or 3.
    #[error("{path} holds a {found}D state, expected {expected}D")]
    Dimension {
        /// The file.
        path: PathBuf,
        /// Dimension of the stored state.
        found: u32,
        /// Dimension asked for.
        expected: u32,
    },
    /// The payload passes the header checks but cannot be decoded, or a model cannot restore
    /// its saved state.
    #[error("{path}: cannot decode the state: {reason}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

/// FNV-1a 64: a checksum against accidental damage, not an adversary.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    })
}

/// The bytes of a checkpoint file: the header, then the bincode payload.
pub fn encode<const D: usize>(c: &Checkpoint<D>) -> Vec<u8> {
    let payload = bincode::serde::encode_to_vec(c, bincode::config::standard())
        .expect("checkpoint state serialises");
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(&(D as u32).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// Writes atomically: a crash mid-write leaves the previous checkpoint intact.
pub fn write<const D: usize>(path: &Path, c: &Checkpoint<D>) -> std::io::Result<()> {
    let tmp = path.with_extension("bin.tmp");
    std::fs::write(&tmp, encode(c))?;
    std::fs::rename(&tmp, path)
}

/// Checks the header and returns the dimension of the stored state.
pub fn dimension(path: &Path, bytes: &[u8]) -> Result<u32, CheckpointError> {
    let p = || path.to_owned();
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(CheckpointError::Foreign { path: p() });
    }
    if bytes.len() < HEADER {
        return Err(CheckpointError::Truncated {
            path: p(),
            expected: HEADER as u64,
            found: bytes.len() as u64,
        });
    }
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
    let format = u32_at(8);
    if format != FORMAT {
        return Err(CheckpointError::Format {
            path: p(),
            found: format,
        });
    }
    let len = u64_at(16);
    let found = (bytes.len() - HEADER) as u64;
    if found != len {
        return Err(CheckpointError::Truncated {
            path: p(),
            expected: len,
            found,
        });
    }
    if fnv1a(&bytes[HEADER..]) != u64_at(24) {
        return Err(CheckpointError::Corrupt { path: p() });
    }
    Ok(u32_at(12))
}

/// Checks the header of a checkpoint file's `bytes` and decodes its `D`-dimensional state;
/// `path` is only used in errors.
pub fn decode<const D: usize>(path: &Path, bytes: &[u8]) -> Result<Checkpoint<D>, CheckpointError> {
    let dim = dimension(path, bytes)?;
    if dim != D as u32 {
        return Err(CheckpointError::Dimension {
            path: path.to_owned(),
            found: dim,
            expected: D as u32,
        });
    }
    let (c, used): (Checkpoint<D>, usize) =
        bincode::serde::decode_from_slice(&bytes[HEADER..], bincode::config::standard()).map_err(
            |e| CheckpointError::Decode {
                path: path.to_owned(),
                reason: e.to_string(),
            },
        )?;
    if used != bytes.len() - HEADER {
        return Err(CheckpointError::Decode {
            path: path.to_owned(),
            reason: "trailing bytes after the state".into(),
        });
    }
    Ok(c)
}

/// Reads a checkpoint file's bytes, unchecked.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>, CheckpointError> {
    std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_owned(),
        source,
    })
}
