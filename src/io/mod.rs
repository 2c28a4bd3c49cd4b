//! Files in and out: atomic writes shared by every exporter, and the tabular formats.
//!
//! Nothing here knows what the bytes mean beyond the format; stages hand over finished data.

pub mod atomic;
pub mod sun_batch;
