//! High dynamic range: exposure (the physical camera's EV100), tone mapping to displayable
//! 8-bit images, and (in later files) merging LDR brackets into radiance maps.
//!
//! Works on plain linear-RGB pixel slices; knows nothing of skies or meshes.

pub mod exposure;
pub mod tonemap;
