//! Files of the library's results as `velum` and the studio write them, each a set written
//! whole or not at all: [`probe`] (a light probe's EXR, PNG preview, HDR, cube faces and JSON
//! side-car). A consumer of the stages (it joins `sky` and `hdr`, which must not import each
//! other: docs/ARCHITECTURE.md, "Module map").

pub mod probe;
