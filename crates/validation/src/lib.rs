//! Validation: each case runs a scene through the driver's library at a
//! ladder of resolutions, compares with an analytic solution or published
//! data, and reports error against wall time (the work-precision plot).

pub mod cases;
pub mod harness;
pub mod report;
pub mod util;

pub use harness::{Case, Workers, run_cases};
pub use report::Row;
