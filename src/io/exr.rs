//! OpenEXR in and out: scene-linear RGB as f32 (absolute-unit probes overflow half floats at
//! 65504), with Velum's metadata as `velum:<key>` header attributes, written atomically.
//! Optional half-float output must be scaled; the scale is recorded in `velum:scale`.
//! Environment maps (probes) are ZIP-compressed (16-line blocks, lossless; smaller than RLE on
//! smooth f32 skies, BENCHMARKS.md); other images (lightmaps, cube faces) keep the faster RLE.

use std::path::Path;

use exr::meta::attribute::{AttributeValue, EnvironmentMap, Text};
use exr::prelude::{
    Encoding, Image, Layer, LayerAttributes, ReadChannels, ReadLayers, SpecificChannels, Vec2,
    WritableImage, f16, read,
};

use super::atomic::write_atomically;
use super::metadata::{MetaValue, Metadata};

/// Why an EXR could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ExrError {
    /// The exr crate failed.
    #[error("{file}: {message}")]
    Format { file: String, message: String },
    /// Filesystem error.
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// A pixel is NaN or infinite.
    #[error("{file}: pixel ({x}, {y}) channel {channel} is {value}: expected a finite value")]
    NonFinite {
        file: String,
        x: usize,
        y: usize,
        channel: &'static str,
        value: f32,
    },
}

impl From<std::io::Error> for ExrError {
    fn from(source: std::io::Error) -> Self {
        ExrError::Io {
            file: String::new(),
            source,
        }
    }
}

/// Sample precision of an EXR file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExrPrecision {
    /// 32-bit float: absolute units as they are.
    F32,
    /// 16-bit float after multiplying by `scale`; the file records `velum:scale`.
    F16 { scale: f32 },
}

/// Largest finite half float.
pub const F16_MAX: f32 = 65504.0;

/// The scale for half-float output of `pixels`: the largest power of two that keeps the
/// brightest finite sample at or below [`F16_MAX`], so a 1.6·10⁹ cd/m² sun is scaled down
/// instead of clipped (and a dim image scaled up, away from the subnormals); a power of two
/// makes the scaling itself exact. 1 for an all-black image.
pub fn f16_scale_for(pixels: &[[f32; 3]]) -> f32 {
    let max = pixels
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0f32, |m, v| m.max(v.abs()));
    if max <= 0.0 {
        return 1.0;
    }
    let exponent = (f64::from(F16_MAX) / f64::from(max)).log2().floor();
    2f64.powf(exponent.clamp(-126.0, 126.0)) as f32
}

/// An RGB image read from EXR, with its Velum metadata.
#[derive(Debug, Clone)]
pub struct ExrImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Row-major linear RGB (divided by the file's `velum:scale` if it has one).
    pub pixels: Vec<[f32; 3]>,
    /// `velum:` attributes found in the header (prefix removed).
    pub metadata: Metadata,
}

fn attributes(metadata: &Metadata, latlong: bool, name: &str) -> LayerAttributes {
    let mut attrs = LayerAttributes::named(name);
    attrs.software_name = Some(Text::from(
        format!("Velum {}", env!("CARGO_PKG_VERSION")).as_str(),
    ));
    if latlong {
        attrs.environment_map = Some(EnvironmentMap::LatitudeLongitude);
    }
    for (key, value) in metadata.entries() {
        let value = match value {
            MetaValue::Text(t) => AttributeValue::Text(
                Text::new_or_none(t.as_str()).unwrap_or_else(|| Text::from("?")),
            ),
            MetaValue::Number(x) => AttributeValue::F64(*x),
        };
        attrs
            .other
            .insert(Text::from(format!("velum:{key}").as_str()), value);
    }
    attrs
}

/// Writes linear RGB pixels (row-major) as an EXR. `latlong` marks an equirect environment map
/// (written with ZIP compression; RLE otherwise).
pub fn write_rgb(
    path: &Path,
    width: usize,
    height: usize,
    pixels: &[[f32; 3]],
    metadata: &Metadata,
    precision: ExrPrecision,
    latlong: bool,
) -> Result<(), ExrError> {
    let file = path.display().to_string();
    let mut meta = metadata.clone();
    let encoding = if latlong {
        Encoding::SMALL_LOSSLESS
    } else {
        Encoding::FAST_LOSSLESS
    };
    let fail = |e: exr::error::Error| ExrError::Format {
        file: file.clone(),
        message: e.to_string(),
    };
    let result = match precision {
        ExrPrecision::F32 => {
            let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
                let px = pixels[p.y() * width + p.x()];
                (px[0], px[1], px[2])
            });
            let layer = Layer::new(
                (width, height),
                attributes(&meta, latlong, "probe"),
                encoding,
                channels,
            );
            let image = Image::from_layer(layer);
            write_atomically(path, |w| image.write().to_buffered(w).map_err(fail))
        }
        ExrPrecision::F16 { scale } => {
            meta.number("scale", f64::from(scale));
            let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
                let px = pixels[p.y() * width + p.x()];
                let h = |v: f32| f16::from_f32((v * scale).clamp(-65504.0, 65504.0));
                (h(px[0]), h(px[1]), h(px[2]))
            });
            let layer = Layer::new(
                (width, height),
                attributes(&meta, latlong, "probe"),
                encoding,
                channels,
            );
            let image = Image::from_layer(layer);
            write_atomically(path, |w| image.write().to_buffered(w).map_err(fail))
        }
    };
    result.map_err(|e| match e {
        ExrError::Io { source, .. } => ExrError::Io {
            file: file.clone(),
            source,
        },
        other => other,
    })
}

/// Reads the first RGB(A) layer of an EXR as f32 RGB, refusing NaN or infinite pixels.
pub fn read_rgb(path: &Path) -> Result<ExrImage, ExrError> {
    let file = path.display().to_string();
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |resolution, _| {
                (
                    resolution.width(),
                    vec![[0.0f32; 3]; resolution.width() * resolution.height()],
                )
            },
            |(w, pixels): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                pixels[pos.y() * *w + pos.x()] = [r, g, b];
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| ExrError::Format {
            file: file.clone(),
            message: e.to_string(),
        })?;
    let size = image.layer_data.size;
    let mut metadata = Metadata::default();
    for (key, value) in &image.layer_data.attributes.other {
        let key = key.to_string();
        if let Some(k) = key.strip_prefix("velum:") {
            match value {
                AttributeValue::Text(t) => {
                    metadata.text(k, t.to_string());
                }
                AttributeValue::F64(x) => {
                    metadata.number(k, *x);
                }
                AttributeValue::F32(x) => {
                    metadata.number(k, f64::from(*x));
                }
                _ => {}
            }
        }
    }
    let (_, mut pixels) = image.layer_data.channel_data.pixels;
    for (n, p) in pixels.iter().enumerate() {
        for (c, name) in ["R", "G", "B"].iter().enumerate() {
            if !p[c].is_finite() {
                return Err(ExrError::NonFinite {
                    file,
                    x: n % size.width(),
                    y: n / size.width(),
                    channel: name,
                    value: p[c],
                });
            }
        }
    }
    if let Some(MetaValue::Number(scale)) = metadata.get("scale")
        && *scale > 0.0
    {
        let inv = (1.0 / scale) as f32;
        for p in &mut pixels {
            for c in p.iter_mut() {
                *c *= inv;
            }
        }
    }
    Ok(ExrImage {
        width: size.width(),
        height: size.height(),
        pixels,
        metadata,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f32_round_trip_keeps_sun_values_and_metadata() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.exr");
        let pixels = vec![
            [1.6e9, 2.0, 3.0],
            [0.0, 1e-6, 65504.0 * 4.0],
            [1.0; 3],
            [5.0; 3],
            [0.5; 3],
            [7.0; 3],
            [8.0; 3],
            [9.0; 3],
        ];
        let mut meta = Metadata::velum();
        meta.text("site", "aspendos")
            .number("sun_elevation_deg", 42.5);
        write_rgb(&path, 4, 2, &pixels, &meta, ExrPrecision::F32, true).unwrap();
        let back = read_rgb(&path).unwrap();
        assert_eq!((back.width, back.height), (4, 2));
        assert_eq!(back.pixels, pixels);
        assert_eq!(
            back.metadata.get("site"),
            Some(&MetaValue::Text("aspendos".into()))
        );
        assert_eq!(
            back.metadata.get("sun_elevation_deg"),
            Some(&MetaValue::Number(42.5))
        );
    }

    #[test]
    fn probes_are_zip_compressed_losslessly_and_smaller_than_rle() {
        // A smooth f32 sky (a physical-model panorama's kind of gradient): the environment map
        // is written with ZIP, the same pixels as a plain image with RLE; both read back exactly.
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (256usize, 128usize);
        let pixels: Vec<[f32; 3]> = (0..w * h)
            .map(|n| {
                let (i, j) = ((n % w) as f32, (n / w) as f32);
                let y = 4000.0 + 3000.0 * (j / h as f32).powi(2) + 500.0 * (i / w as f32);
                [0.6 * y, y, 1.6 * y]
            })
            .collect();
        let meta = Metadata::velum();
        let (zip, rle) = (dir.path().join("zip.exr"), dir.path().join("rle.exr"));
        write_rgb(&zip, w, h, &pixels, &meta, ExrPrecision::F32, true).unwrap();
        write_rgb(&rle, w, h, &pixels, &meta, ExrPrecision::F32, false).unwrap();
        for path in [&zip, &rle] {
            assert_eq!(read_rgb(path).unwrap().pixels, pixels);
        }
        let size = |p: &std::path::Path| std::fs::metadata(p).unwrap().len();
        let (z, r) = (size(&zip), size(&rle));
        println!("ZIP {z} bytes, RLE {r} bytes, raw {}", w * h * 12);
        assert!(z < r, "ZIP {z} vs RLE {r}");
    }

    #[test]
    fn f16_output_is_scaled_and_records_its_scale() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h.exr");
        let pixels = vec![[1.6e9, 1e4, 1.0], [2.0, 3.0, 4.0]];
        let scale = 65504.0 / 1.6e9 / 2.0;
        write_rgb(
            &path,
            2,
            1,
            &pixels,
            &Metadata::velum(),
            ExrPrecision::F16 { scale },
            false,
        )
        .unwrap();
        let back = read_rgb(&path).unwrap();
        assert!(
            (back.pixels[0][0] / 1.6e9 - 1.0).abs() < 1e-3,
            "{:?}",
            back.pixels
        );
        assert!((back.pixels[0][1] / 1e4 - 1.0).abs() < 2e-2);
    }

    #[test]
    fn nan_pixels_are_refused_with_position() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("n.exr");
        let pixels = vec![[0.0; 3], [f32::NAN, 0.0, 0.0]];
        write_rgb(
            &path,
            2,
            1,
            &pixels,
            &Metadata::velum(),
            ExrPrecision::F32,
            false,
        )
        .unwrap();
        let err = read_rgb(&path).unwrap_err().to_string();
        assert!(err.contains("(1, 0)") && err.contains("NaN"), "{err}");
        let garbage = dir.path().join("g.exr");
        std::fs::write(&garbage, b"not an exr").unwrap();
        assert!(
            read_rgb(&garbage)
                .unwrap_err()
                .to_string()
                .contains("g.exr")
        );
    }
}
