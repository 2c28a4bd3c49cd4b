//! LDR bracket images as integer code values: 8- or 16-bit RGB read from PNG, JPEG or TIFF
//! without conversion to float (the response curve is a function of the code), grey and alpha
//! images folded to RGB, and the camera settings found in the file's EXIF.

use std::path::Path;

use super::exif::{CameraSettings, read_camera_settings};
use crate::io::ldr::{ImageError, decode_file};

/// Integer code values of one image, interleaved RGB, row-major.
#[derive(Debug, Clone, PartialEq)]
pub enum Codes {
    /// 8-bit codes 0–255.
    U8(Vec<u8>),
    /// 16-bit codes 0–65535.
    U16(Vec<u16>),
}

/// One bracket: its codes, size, source and camera settings.
#[derive(Debug, Clone)]
pub struct LdrImage {
    /// Where it came from (for messages).
    pub source: String,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Interleaved RGB code values.
    pub codes: Codes,
    /// Channels in the file (1 grey, 2 grey + alpha, 3 RGB, 4 RGBA); alpha is dropped.
    pub channels: u8,
    /// EXIF exposure time, f-number and ISO, where the file has them.
    pub camera: CameraSettings,
}

/// Why a bracket image could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LdrError {
    /// Filesystem error.
    #[error("{file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// Decoding failed (corrupt or unsupported file).
    #[error("{file}: cannot decode image: {message}")]
    Decode { file: String, message: String },
    /// The file ends before its image does (a JPEG without its end-of-image marker after the
    /// last scan, a PNG without its IEND chunk): decoders fill the rest in silently.
    #[error("{file}: the {format} file is truncated: {what}")]
    Truncated {
        file: String,
        format: &'static str,
        what: &'static str,
    },
    /// The file holds floating-point data: not a bracket.
    #[error(
        "{file}: holds {kind} samples; a bracket must be 8- or 16-bit integer codes (PNG, JPEG, TIFF)"
    )]
    NotIntegral { file: String, kind: String },
}

impl LdrImage {
    /// 8-bit image from interleaved RGB codes.
    pub fn from_u8(source: &str, width: usize, height: usize, rgb: Vec<u8>) -> LdrImage {
        LdrImage {
            source: source.into(),
            width,
            height,
            codes: Codes::U8(rgb),
            channels: 3,
            camera: CameraSettings::default(),
        }
    }

    /// Bits per sample (8 or 16).
    pub fn bits(&self) -> u32 {
        match self.codes {
            Codes::U8(_) => 8,
            Codes::U16(_) => 16,
        }
    }

    /// The codes reduced to 8 bits (16-bit values rounded to the nearest of 256 levels), as
    /// response recovery works on 256 knots.
    pub fn codes_u8(&self) -> std::borrow::Cow<'_, [u8]> {
        match &self.codes {
            Codes::U8(v) => std::borrow::Cow::Borrowed(v),
            Codes::U16(v) => std::borrow::Cow::Owned(
                v.iter()
                    .map(|&x| ((u32::from(x) + 128) / 257) as u8)
                    .collect(),
            ),
        }
    }

    /// Reads a PNG, JPEG or TIFF bracket, keeping its integer codes and its EXIF settings.
    pub fn read(path: &Path) -> Result<LdrImage, LdrError> {
        let file = path.display().to_string();
        let (img, bytes) = decode_file(path).map_err(|e| match e {
            ImageError::Io { source, .. } => LdrError::Io {
                file: file.clone(),
                source,
            },
            ImageError::Codec { message, .. } => LdrError::Decode {
                file: file.clone(),
                message,
            },
        })?;
        if let Some((format, what)) = truncation(&bytes) {
            return Err(LdrError::Truncated { file, format, what });
        }
        use image::DynamicImage as D;
        let (width, height) = (img.width() as usize, img.height() as usize);
        let channels = img.color().channel_count();
        let codes = match img {
            D::ImageLuma8(_) | D::ImageLumaA8(_) | D::ImageRgb8(_) | D::ImageRgba8(_) => {
                Codes::U8(img.to_rgb8().into_raw())
            }
            D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_) => {
                Codes::U16(img.to_rgb16().into_raw())
            }
            other => {
                return Err(LdrError::NotIntegral {
                    file,
                    kind: format!("{:?}", other.color()),
                });
            }
        };
        let camera = read_camera_settings(path);
        Ok(LdrImage {
            source: file,
            width,
            height,
            codes,
            channels,
            camera,
        })
    }
}

/// Whether a JPEG or PNG ends before its image does: (format, what is missing).
fn truncation(bytes: &[u8]) -> Option<(&'static str, &'static str)> {
    if bytes.starts_with(&[0xFF, 0xD8]) {
        // In entropy-coded data 0xFF is always followed by 0x00 or a restart marker, so the
        // last start-of-scan marker is the last scan's, and its end-of-image must follow.
        let sos = bytes.windows(2).rposition(|w| w == [0xFF, 0xDA])?;
        let ended = bytes[sos..].windows(2).any(|w| w == [0xFF, 0xD9]);
        return (!ended).then_some(("JPEG", "no end-of-image marker after the last scan"));
    }
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        let ended = bytes.len() >= 12 && bytes[bytes.len() - 12..].windows(4).any(|w| w == b"IEND");
        return (!ended).then_some(("PNG", "no IEND chunk at the end"));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::truncation;

    #[test]
    fn a_cut_jpeg_or_png_is_truncated_and_a_whole_one_is_not() {
        let mut jpeg = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
            .encode(&[100u8; 8 * 8 * 3], 8, 8, image::ExtendedColorType::Rgb8)
            .unwrap();
        assert_eq!(truncation(&jpeg), None);
        assert!(truncation(&jpeg[..jpeg.len() - 2]).is_some());
        let mut png = Vec::new();
        image::ImageEncoder::write_image(
            image::codecs::png::PngEncoder::new(&mut png),
            &[100u8; 8 * 8 * 3],
            8,
            8,
            image::ExtendedColorType::Rgb8,
        )
        .unwrap();
        assert_eq!(truncation(&png), None);
        assert!(truncation(&png[..png.len() - 8]).is_some());
    }
}
