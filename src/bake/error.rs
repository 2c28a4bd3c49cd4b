//! Why a bake fails: its atlas, its ray caster, a bad option, or the caller's cancel flag.

use super::atlas::AtlasError;
use crate::accel::AccelError;

/// Why a bake failed.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// Atlas.
    #[error(transparent)]
    Atlas(#[from] AtlasError),
    /// Ray casting.
    #[error(transparent)]
    Accel(#[from] AccelError),
    /// A bad option.
    #[error("{0}")]
    Options(String),
    /// The caller's cancel flag was set ([`crate::control::Control`]); nothing was produced.
    #[error("bake cancelled")]
    Cancelled,
}
