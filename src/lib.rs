//! Velum: sky and virtual light-probe generation and lighting.
//!
//! Given a site, a date and hour and a weather, Velum computes the sun's position, renders a
//! physically based HDR sky in absolute units (cd/m²), and lights 3D scenes with it. Every stage
//! is a library module first; the `velum` binary and the studio call the same code.
//! Conventions (world frame, panorama mapping, units, SH basis) are those of DESIGN.md.

pub mod cli;
pub mod io;
pub mod site;
pub mod sun;
pub mod time;
