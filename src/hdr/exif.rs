//! Camera settings from EXIF (JPEG, TIFF, PNG `eXIf`): ExposureTime, FNumber and ISO
//! (PhotographicSensitivity), read with `kamadak-exif`; and the minimal EXIF block Velum writes
//! into the JPEGs it makes so that they carry their own exposure.

use std::path::Path;

use exif::{In, Tag, Value};

/// What a file's EXIF says about its exposure. Missing or unreadable fields are `None`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CameraSettings {
    /// Shutter time, seconds.
    pub exposure_time_s: Option<f64>,
    /// Aperture f-number.
    pub f_number: Option<f64>,
    /// ISO speed (photographic sensitivity).
    pub iso: Option<f64>,
}

impl CameraSettings {
    /// EV100 of these settings, when all three are known.
    pub fn ev100(&self) -> Option<f64> {
        Some(super::exposure::ev100_from_camera(
            self.f_number?,
            self.exposure_time_s?,
            self.iso?,
        ))
    }
}

fn number(field: Option<&exif::Field>) -> Option<f64> {
    let v = match &field?.value {
        Value::Rational(r) => r.first().map(|r| r.to_f64()),
        Value::SRational(r) => r.first().map(|r| r.to_f64()),
        Value::Short(s) => s.first().map(|s| f64::from(*s)),
        Value::Long(s) => s.first().map(|s| f64::from(*s)),
        Value::Float(s) => s.first().map(|s| f64::from(*s)),
        Value::Double(s) => s.first().copied(),
        _ => None,
    }?;
    (v.is_finite() && v > 0.0).then_some(v)
}

/// Reads ExposureTime, FNumber and ISO from a file's EXIF; a file without EXIF (or one that
/// cannot be read) gives all `None`. See [`read_exif`] to tell those apart.
pub fn read_camera_settings(path: &Path) -> CameraSettings {
    read_exif(path).ok().flatten().unwrap_or_default()
}

/// Why a photo's EXIF could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ExifError {
    /// The file could not be opened or read (the OS error is in the message, not chained
    /// as a source, so that it is not printed twice).
    #[error("cannot read {file}: {error}")]
    Io { file: String, error: std::io::Error },
}

/// Reads ExposureTime, FNumber and ISO from a file's EXIF: an error when the file cannot be
/// opened or read, `None` when it holds no (readable) EXIF block.
pub fn read_exif(path: &Path) -> Result<Option<CameraSettings>, ExifError> {
    let io = |error| ExifError::Io {
        file: path.display().to_string(),
        error,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if file.metadata().map_err(io)?.is_dir() {
        return Err(io(std::io::Error::other(
            "is a directory, expected a photo",
        )));
    }
    let mut reader = std::io::BufReader::new(file);
    let exif = match exif::Reader::new().read_from_container(&mut reader) {
        Ok(exif) => exif,
        Err(exif::Error::Io(error)) if error.kind() != std::io::ErrorKind::UnexpectedEof => {
            return Err(io(error));
        }
        Err(_) => return Ok(None),
    };
    let get = |tag| number(exif.get_field(tag, In::PRIMARY));
    Ok(Some(CameraSettings {
        exposure_time_s: get(Tag::ExposureTime),
        f_number: get(Tag::FNumber),
        iso: get(Tag::PhotographicSensitivity).or_else(|| get(Tag::ISOSpeed)),
    }))
}

fn rational(x: f64) -> exif::Rational {
    // Shutter times are written as 1/n when they are, like cameras do; otherwise with the
    // largest denominator that keeps about six significant digits within u32.
    if x > 0.0 && x < 1.0 && (1.0 / x - (1.0 / x).round()).abs() < 1e-6 && 1.0 / x < 4e9 {
        return exif::Rational {
            num: 1,
            denom: (1.0 / x).round() as u32,
        };
    }
    if x >= 1.0 {
        return exif::Rational {
            num: (x * 1000.0).round().min(f64::from(u32::MAX)) as u32,
            denom: 1000,
        };
    }
    let denom = (1e6 / x).round().min(f64::from(u32::MAX));
    exif::Rational {
        num: (x * denom).round().max(1.0) as u32,
        denom: denom as u32,
    }
}

/// A JPEG APP1 segment (marker, length, `Exif\0\0`, TIFF) holding the three settings.
pub fn exif_app1_segment(settings: &CameraSettings) -> Result<Vec<u8>, exif::Error> {
    let mut fields = Vec::new();
    if let Some(t) = settings.exposure_time_s {
        fields.push(exif::Field {
            tag: Tag::ExposureTime,
            ifd_num: In::PRIMARY,
            value: Value::Rational(vec![rational(t)]),
        });
    }
    if let Some(n) = settings.f_number {
        fields.push(exif::Field {
            tag: Tag::FNumber,
            ifd_num: In::PRIMARY,
            value: Value::Rational(vec![rational(n)]),
        });
    }
    if let Some(iso) = settings.iso {
        fields.push(exif::Field {
            tag: Tag::PhotographicSensitivity,
            ifd_num: In::PRIMARY,
            value: Value::Short(vec![iso.round().clamp(1.0, 65535.0) as u16]),
        });
    }
    let mut writer = exif::experimental::Writer::new();
    for f in &fields {
        writer.push_field(f);
    }
    let mut tiff = std::io::Cursor::new(Vec::new());
    writer.write(&mut tiff, false)?;
    let tiff = tiff.into_inner();
    let mut seg = vec![0xFF, 0xE1];
    let len = (tiff.len() + 8) as u16;
    seg.extend_from_slice(&len.to_be_bytes());
    seg.extend_from_slice(b"Exif\0\0");
    seg.extend_from_slice(&tiff);
    Ok(seg)
}

/// Inserts an EXIF APP1 segment right after a JPEG's SOI marker.
pub fn insert_exif_into_jpeg(
    jpeg: &[u8],
    settings: &CameraSettings,
) -> Result<Vec<u8>, exif::Error> {
    let seg = exif_app1_segment(settings)?;
    let mut out = Vec::with_capacity(jpeg.len() + seg.len());
    out.extend_from_slice(&jpeg[..2.min(jpeg.len())]);
    out.extend_from_slice(&seg);
    out.extend_from_slice(&jpeg[2.min(jpeg.len())..]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jpeg_exif_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.jpg");
        let mut jpeg = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
            .encode(&[128u8; 4 * 4 * 3], 4, 4, image::ExtendedColorType::Rgb8)
            .unwrap();
        let want = CameraSettings {
            exposure_time_s: Some(1.0 / 250.0),
            f_number: Some(8.0),
            iso: Some(200.0),
        };
        std::fs::write(&path, insert_exif_into_jpeg(&jpeg, &want).unwrap()).unwrap();
        let got = read_camera_settings(&path);
        assert!((got.exposure_time_s.unwrap() * 250.0 - 1.0).abs() < 1e-9);
        assert_eq!(got.f_number, Some(8.0));
        assert_eq!(got.iso, Some(200.0));
        assert!((got.ev100().unwrap() - (64.0f64 * 250.0 * 0.5).log2()).abs() < 1e-9);
        for t in [1.0 / 3.0, 2.5, 1.5e-8, 0.0123] {
            let r = rational(t);
            assert!((r.to_f64() / t - 1.0).abs() < 1e-2, "{t}: {r:?}");
        }
        // Still a valid JPEG.
        assert!(image::open(&path).is_ok());
    }
}
