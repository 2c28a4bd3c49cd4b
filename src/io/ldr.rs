//! 8- and 16-bit images (PNG, JPEG, TIFF) and Radiance .hdr, via the `image` crate; writes are
//! atomic.

use std::path::Path;

use image::{ImageEncoder, codecs::hdr::HdrEncoder, codecs::png::PngEncoder};

use super::atomic::write_atomically;

/// Why an image could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// Decoding or encoding failed.
    #[error("{file}: {message}")]
    Codec { file: String, message: String },
    /// Filesystem error.
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
}

impl From<std::io::Error> for ImageError {
    fn from(source: std::io::Error) -> Self {
        ImageError::Io {
            file: String::new(),
            source,
        }
    }
}

fn name_io(path: &Path, e: ImageError) -> ImageError {
    match e {
        ImageError::Io { source, .. } => ImageError::Io {
            file: path.display().to_string(),
            source,
        },
        other => other,
    }
}

/// Writes 8-bit RGB pixels (row-major) as PNG.
pub fn write_png_rgb8(
    path: &Path,
    width: usize,
    height: usize,
    rgb: &[u8],
) -> Result<(), ImageError> {
    let file = path.display().to_string();
    write_atomically(path, |w| {
        PngEncoder::new(w)
            .write_image(
                rgb,
                width as u32,
                height as u32,
                image::ExtendedColorType::Rgb8,
            )
            .map_err(|e| ImageError::Codec {
                file: file.clone(),
                message: e.to_string(),
            })
    })
    .map_err(|e| name_io(path, e))
}

/// Writes linear RGB (row-major) as Radiance RGBE (.hdr).
pub fn write_radiance_hdr(
    path: &Path,
    width: usize,
    height: usize,
    pixels: &[[f32; 3]],
) -> Result<(), ImageError> {
    let file = path.display().to_string();
    if pixels.len() != width * height {
        return Err(ImageError::Codec {
            file,
            message: format!("{} pixels for a {width}×{height} image", pixels.len()),
        });
    }
    let (w32, h32) = (width as u32, height as u32);
    write_atomically(path, |w| {
        // Encoded from the pixels in place (the raw-bytes path converts pixel by pixel),
        // so a 16384 × 8192 probe needs no second copy of itself.
        image::ImageEncoder::write_image(
            HdrEncoder::new(w),
            bytemuck::cast_slice(pixels),
            w32,
            h32,
            image::ExtendedColorType::Rgb32F,
        )
        .map_err(|e| ImageError::Codec {
            file: file.clone(),
            message: e.to_string(),
        })
    })
    .map_err(|e| name_io(path, e))
}

/// Reads and decodes an image file, its format guessed from its bytes (PNG, JPEG, TIFF,
/// Radiance .hdr), naming the file in errors; returns the image and the file's bytes (for
/// checks the decoder does not make, such as truncation).
pub fn decode_file(path: &Path) -> Result<(image::DynamicImage, Vec<u8>), ImageError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| ImageError::Io {
        file: file.clone(),
        source,
    })?;
    let img = image::ImageReader::new(std::io::Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(|source| ImageError::Io {
            file: file.clone(),
            source,
        })?
        .decode()
        .map_err(|e| ImageError::Codec {
            file: file.clone(),
            message: e.to_string(),
        })?;
    Ok((img, bytes))
}

/// Reads any supported image as f32 RGB: .hdr as radiance, 8/16-bit as raw code values / max.
pub fn read_rgb_f32(path: &Path) -> Result<(usize, usize, Vec<[f32; 3]>), ImageError> {
    let (img, _) = decode_file(path)?;
    let rgb = img.to_rgb32f();
    let (w, h) = rgb.dimensions();
    let pixels = rgb.pixels().map(|p| p.0).collect();
    Ok((w as usize, h as usize, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hdr_round_trip_within_rgbe_precision() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.hdr");
        let pixels = vec![[1.6e9, 2.0e4, 3.0], [0.25, 0.5, 1.0]];
        write_radiance_hdr(&path, 2, 1, &pixels).unwrap();
        let (w, h, back) = read_rgb_f32(&path).unwrap();
        assert_eq!((w, h), (2, 1));
        assert!((back[0][0] / 1.6e9 - 1.0).abs() < 0.01);
        assert!((back[1][2] - 1.0).abs() < 0.01);
    }

    #[test]
    fn hdr_run_length_rows_round_trip_and_a_short_buffer_is_refused() {
        // Width 64 takes the encoder's run-length path (8 to 32768 wide), which a large probe
        // uses; every channel comes back within RGBE's step, 1/128 of the pixel's largest
        // channel (the three share one exponent).
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rows.hdr");
        let (w, h) = (64, 3);
        let pixels: Vec<[f32; 3]> = (0..w * h)
            .map(|k| {
                let v = 1.0 + k as f32;
                [v * 1.0e3, v, 1.0 / v]
            })
            .collect();
        write_radiance_hdr(&path, w, h, &pixels).unwrap();
        let (bw, bh, back) = read_rgb_f32(&path).unwrap();
        assert_eq!((bw, bh), (w, h));
        for (a, b) in pixels.iter().zip(&back) {
            let step = a[0].max(a[1]).max(a[2]) / 128.0;
            for c in 0..3 {
                assert!((b[c] - a[c]).abs() <= step, "{a:?} vs {b:?}");
            }
        }
        let short = dir.path().join("short.hdr");
        let err = write_radiance_hdr(&short, w, h, &pixels[1..]).unwrap_err();
        assert!(err.to_string().contains("short.hdr"), "{err}");
        assert!(!short.exists());
    }

    #[test]
    fn png_writes_and_reads() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.png");
        write_png_rgb8(&path, 2, 1, &[255, 0, 0, 0, 128, 255]).unwrap();
        let (_, _, back) = read_rgb_f32(&path).unwrap();
        assert_eq!(back[0], [1.0, 0.0, 0.0]);
    }
}
