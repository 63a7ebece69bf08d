//! The one place the driver turns a scene's run-time dimension into the
//! compile-time `D` every physics crate is generic over.

/// `dispatch!(dim, D => expr)`: evaluates `expr` with the const `D` = 2 or 3
/// (a validated scene's dimension is one of the two).
macro_rules! dispatch {
    ($dim:expr, $d:ident => $body:expr) => {
        match $dim {
            2 => {
                const $d: usize = 2;
                $body
            }
            _ => {
                const $d: usize = 3;
                $body
            }
        }
    };
}

pub(crate) use dispatch;
