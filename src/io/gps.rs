//! The GPS fix in a photo's EXIF (the GPS IFD): latitude and longitude
//! (degrees, minutes, seconds and a hemisphere letter), altitude (with its
//! above/below sea level reference) and the horizontal positioning error.
//!
//! A photo without GPS tags has no fix; a photo whose GPS tags are malformed
//! (a missing hemisphere, a zero denominator, 95° of latitude, a receiver
//! that said "void") has no fix either, and the reason is reported, so that
//! a bad tag never refuses a photo that is otherwise fine.

use exif::{Exif, In, Tag, Value};

use crate::engine::geometry::geo::GpsFix;

/// The GPS fix of `exif`: `Ok(None)` when it has no position tags,
/// `Err(why)` when they are there but unusable.
pub fn gps_fix(exif: &Exif) -> Result<Option<GpsFix>, String> {
    let field = |tag: Tag| exif.get_field(tag, In::PRIMARY);
    let (lat, lon) = (field(Tag::GPSLatitude), field(Tag::GPSLongitude));
    if lat.is_none() && lon.is_none() {
        return Ok(None);
    }
    // "V" (void): the receiver had no fix when the photo was taken.
    if let Some(status) = field(Tag::GPSStatus).and_then(|f| ascii_letter(&f.value))
        && status == b'V'
    {
        return Err("GPSStatus says the measurement is void".into());
    }
    let lat = lat.ok_or("GPSLongitude without GPSLatitude")?;
    let lon = lon.ok_or("GPSLatitude without GPSLongitude")?;
    let lat_abs = degrees(&lat.value).map_err(|e| format!("GPSLatitude: {e}"))?;
    let lon_abs = degrees(&lon.value).map_err(|e| format!("GPSLongitude: {e}"))?;
    if lat_abs > 90.0 {
        return Err(format!("GPSLatitude: {lat_abs}° is beyond a pole"));
    }
    if lon_abs > 180.0 {
        return Err(format!("GPSLongitude: {lon_abs}° is more than 180°"));
    }
    let hemisphere = |tag: Tag, plus: u8, minus: u8| -> Result<f64, String> {
        let letter = field(tag)
            .and_then(|f| ascii_letter(&f.value))
            .ok_or_else(|| format!("{tag} is missing: the hemisphere is unknown"))?;
        match letter.to_ascii_uppercase() {
            l if l == plus => Ok(1.0),
            l if l == minus => Ok(-1.0),
            other => Err(format!(
                "{tag} is {:?}, expected {} or {}",
                other as char, plus as char, minus as char
            )),
        }
    };
    let latitude_deg = lat_abs * hemisphere(Tag::GPSLatitudeRef, b'N', b'S')?;
    let longitude_deg = lon_abs * hemisphere(Tag::GPSLongitudeRef, b'E', b'W')?;

    // Altitude and error are optional: a bad one is dropped, the position kept.
    let altitude_m = field(Tag::GPSAltitude)
        .and_then(|f| rational(&f.value, 0))
        .filter(|a| a.is_finite() && *a >= 0.0 && *a < 100_000.0)
        .map(|a| {
            // GPSAltitudeRef 1: below sea level.
            match field(Tag::GPSAltitudeRef).and_then(|f| f.value.get_uint(0)) {
                Some(1) => -a,
                _ => a,
            }
        });
    let horizontal_error_m = field(Tag::GPSHPositioningError)
        .and_then(|f| rational(&f.value, 0))
        .filter(|e| e.is_finite() && *e >= 0.0);
    Ok(Some(GpsFix {
        latitude_deg,
        longitude_deg,
        altitude_m,
        horizontal_error_m,
    }))
}

/// Degrees from EXIF's (degrees, minutes, seconds) rationals; writers that
/// store decimal degrees leave minutes and seconds 0 or out.
fn degrees(value: &Value) -> Result<f64, String> {
    let n = match value {
        Value::Rational(r) => r.len(),
        Value::SRational(r) => r.len(),
        _ => return Err("not a rational".into()),
    };
    if !(1..=3).contains(&n) {
        return Err(format!("{n} components, expected degrees, minutes, seconds"));
    }
    let part = |i: usize| -> Result<f64, String> {
        if i >= n {
            return Ok(0.0);
        }
        let x = rational(value, i).ok_or_else(|| format!("component {} has a zero denominator", i + 1))?;
        if !x.is_finite() || x < 0.0 {
            return Err(format!("component {} is {x}", i + 1));
        }
        Ok(x)
    };
    let (d, m, s) = (part(0)?, part(1)?, part(2)?);
    if m >= 60.0 || s >= 60.0 {
        return Err(format!("{m} minutes {s} seconds is not an angle"));
    }
    Ok(d + m / 60.0 + s / 3600.0)
}

fn rational(value: &Value, i: usize) -> Option<f64> {
    match value {
        Value::Rational(r) => r.get(i).filter(|r| r.denom != 0).map(|r| r.to_f64()),
        Value::SRational(r) => r.get(i).filter(|r| r.denom != 0).map(|r| r.to_f64()),
        _ => None,
    }
}

fn ascii_letter(value: &Value) -> Option<u8> {
    match value {
        Value::Ascii(v) => v.first()?.first().copied(),
        _ => None,
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use exif::{Field, Rational, SRational};

    /// An EXIF block (TIFF, little-endian) holding only `fields`, as the
    /// kamadak-exif writer lays it out; `Exif` itself cannot be built directly.
    pub(crate) fn exif_with(fields: &[Field]) -> Vec<u8> {
        let mut w = exif::experimental::Writer::new();
        for f in fields {
            w.push_field(f);
        }
        let mut out = std::io::Cursor::new(Vec::new());
        w.write(&mut out, true).unwrap();
        out.into_inner()
    }

    pub(crate) fn gps_fields(lat: [(u32, u32); 3], ns: &str, lon: [(u32, u32); 3], ew: &str) -> Vec<Field> {
        let r = |v: [(u32, u32); 3]| {
            Value::Rational(v.iter().map(|&(num, denom)| Rational { num, denom }).collect())
        };
        let a = |s: &str| Value::Ascii(vec![s.as_bytes().to_vec()]);
        let f = |tag, value| Field {
            tag,
            ifd_num: In::PRIMARY,
            value,
        };
        vec![
            f(Tag::GPSLatitudeRef, a(ns)),
            f(Tag::GPSLatitude, r(lat)),
            f(Tag::GPSLongitudeRef, a(ew)),
            f(Tag::GPSLongitude, r(lon)),
        ]
    }

    fn parse(fields: &[Field]) -> Result<Option<GpsFix>, String> {
        let exif = exif::Reader::new().read_raw(exif_with(fields)).unwrap();
        gps_fix(&exif)
    }

    fn field(tag: Tag, value: Value) -> Field {
        Field {
            tag,
            ifd_num: In::PRIMARY,
            value,
        }
    }

    #[test]
    fn a_full_fix_is_read() {
        // 48° 51' 29.88" N, 2° 17' 40.2" E (the Eiffel tower), 35 m, ± 4.5 m.
        let mut fields = gps_fields(
            [(48, 1), (51, 1), (2988, 100)],
            "N",
            [(2, 1), (17, 1), (402, 10)],
            "E",
        );
        fields.push(field(Tag::GPSAltitudeRef, Value::Byte(vec![0])));
        fields.push(field(
            Tag::GPSAltitude,
            Value::Rational(vec![Rational { num: 35, denom: 1 }]),
        ));
        fields.push(field(
            Tag::GPSHPositioningError,
            Value::Rational(vec![Rational { num: 9, denom: 2 }]),
        ));
        let fix = parse(&fields).unwrap().unwrap();
        assert!((fix.latitude_deg - (48.0 + 51.0 / 60.0 + 29.88 / 3600.0)).abs() < 1e-12);
        assert!((fix.longitude_deg - (2.0 + 17.0 / 60.0 + 40.2 / 3600.0)).abs() < 1e-12);
        assert_eq!(fix.altitude_m, Some(35.0));
        assert_eq!(fix.horizontal_error_m, Some(4.5));
    }

    #[test]
    fn hemispheres_and_sea_level_give_signs() {
        // Decimal degrees in the first component only; Dead Sea shore, 430 m below.
        let mut fields = gps_fields(
            [(315, 10), (0, 1), (0, 1)],
            "S",
            [(3545, 100), (0, 1), (0, 1)],
            "W",
        );
        fields.push(field(Tag::GPSAltitudeRef, Value::Byte(vec![1])));
        fields.push(field(
            Tag::GPSAltitude,
            Value::Rational(vec![Rational { num: 430, denom: 1 }]),
        ));
        let fix = parse(&fields).unwrap().unwrap();
        assert_eq!((fix.latitude_deg, fix.longitude_deg), (-31.5, -35.45));
        assert_eq!(fix.altitude_m, Some(-430.0));
        assert_eq!(fix.horizontal_error_m, None);
    }

    #[test]
    fn no_gps_is_no_fix() {
        let f = field(Tag::Orientation, Value::Short(vec![1]));
        assert_eq!(parse(&[f]), Ok(None));
    }

    #[test]
    fn malformed_gps_is_ignored_with_a_reason() {
        let ok_lon = [(2, 1), (17, 1), (40, 1)];
        let cases: Vec<(Vec<Field>, &str)> = vec![
            (
                gps_fields([(48, 0), (51, 1), (0, 1)], "N", ok_lon, "E"),
                "zero denominator",
            ),
            (
                gps_fields([(95, 1), (0, 1), (0, 1)], "N", ok_lon, "E"),
                "beyond a pole",
            ),
            (
                gps_fields([(48, 1), (75, 1), (0, 1)], "N", ok_lon, "E"),
                "not an angle",
            ),
            (
                gps_fields([(48, 1), (0, 1), (0, 1)], "X", ok_lon, "E"),
                "expected N or S",
            ),
            (
                gps_fields([(48, 1), (0, 1), (0, 1)], "N", [(200, 1), (0, 1), (0, 1)], "E"),
                "180",
            ),
            (
                gps_fields([(48, 1), (0, 1), (0, 1)], "N", ok_lon, "E")[..2].to_vec(),
                "without GPSLongitude",
            ),
            (
                gps_fields([(48, 1), (0, 1), (0, 1)], "N", ok_lon, "E")[1..].to_vec(),
                "GPSLatitudeRef is missing",
            ),
        ];
        for (fields, why) in cases {
            let err = parse(&fields).unwrap_err();
            assert!(err.contains(why), "{err:?} should say {why:?}");
        }
        // The wrong type (an integer where rationals belong), a void status.
        let mut wrong = gps_fields([(48, 1), (0, 1), (0, 1)], "N", ok_lon, "E");
        wrong[1] = field(Tag::GPSLatitude, Value::Long(vec![48]));
        assert!(parse(&wrong).unwrap_err().contains("not a rational"));
        let mut void = gps_fields([(48, 1), (0, 1), (0, 1)], "N", ok_lon, "E");
        void.push(field(Tag::GPSStatus, Value::Ascii(vec![b"V".to_vec()])));
        assert!(parse(&void).unwrap_err().contains("void"));
        // Negative rationals (signed, which EXIF does not allow here).
        let mut signed = gps_fields([(48, 1), (0, 1), (0, 1)], "N", ok_lon, "E");
        signed[1] = field(
            Tag::GPSLatitude,
            Value::SRational(vec![SRational { num: -48, denom: 1 }]),
        );
        assert!(parse(&signed).unwrap_err().contains("component 1"));
        // A bad altitude drops the altitude only.
        let mut alt = gps_fields([(48, 1), (0, 1), (0, 1)], "N", ok_lon, "E");
        alt.push(field(
            Tag::GPSAltitude,
            Value::Rational(vec![Rational { num: 1, denom: 0 }]),
        ));
        let fix = parse(&alt).unwrap().unwrap();
        assert_eq!((fix.latitude_deg, fix.altitude_m), (48.0, None));
    }
}
