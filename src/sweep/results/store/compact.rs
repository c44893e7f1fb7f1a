//! The compact form of `points.jsonl` (points format 2): a record's two long vectors of
//! doubles, each mode's `shape` and the trim's `warm_start`, are written as base64 text of
//! their IEEE 754 little-endian bytes instead of JSON number arrays. Every other field stays
//! JSON as before. The bytes are the doubles themselves, so a record reads back bit for bit;
//! a record of the default study shrinks from about 25 KB to 17 KB (docs/sweeps.md).
//!
//! Which form a directory's lines take is recorded in its `sweep.json` (`points_format`,
//! absent in directories written before it existed: format 1, arrays). A resumed directory
//! keeps its format; the reader takes either form on any line. Decoding a vector in Python:
//! `numpy.frombuffer(base64.b64decode(text), "<f8")` (a shape: then `.reshape(-1, 2)`, the
//! columns are the real and imaginary parts).

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;
use serde_json::Value;

use crate::sweep::running::record::PointRecord;

/// The points format of directories written by this version: base64 vectors.
pub const POINTS_FORMAT: u32 = 2;

/// The points format of directories whose `sweep.json` does not say: number arrays.
pub const LEGACY_POINTS_FORMAT: u32 = 1;

/// Bytes of one double.
const F64_BYTES: usize = std::mem::size_of::<f64>();

/// Base64 text of `values`' little-endian bytes.
fn encode_doubles(values: impl Iterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values.flat_map(f64::to_le_bytes).collect();
    STANDARD.encode(bytes)
}

/// The doubles of base64 text written by [`encode_doubles`].
fn decode_doubles(text: &str) -> Result<Vec<f64>, String> {
    let bytes = STANDARD
        .decode(text)
        .map_err(|e| format!("not base64 ({e})"))?;
    if bytes.len() % F64_BYTES != 0 {
        return Err(format!(
            "{} bytes are not a whole number of 8-byte doubles",
            bytes.len()
        ));
    }
    Ok(bytes
        .chunks_exact(F64_BYTES)
        .map(|chunk| {
            let mut b = [0_u8; F64_BYTES];
            b.copy_from_slice(chunk);
            f64::from_le_bytes(b)
        })
        .collect())
}

/// A JSON number of `x` (null for a non-finite one, as serde_json writes it).
fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The double of a JSON number of a vector, as serde reads it; anything else is an error.
fn double(v: &Value, what: &str) -> Result<f64, String> {
    v.as_f64()
        .ok_or_else(|| format!("{what}: {v} is not a number"))
}

/// One line of `points.jsonl` (without its newline) in points format `format`.
pub fn encode_line(record: &PointRecord, format: u32) -> Result<String, serde_json::Error> {
    if format == LEGACY_POINTS_FORMAT {
        return serde_json::to_string(record);
    }
    let mut value = serde_json::to_value(record)?;
    if let Some(outcome) = value.get_mut("outcome").and_then(Value::as_object_mut) {
        if let Some(warm) = outcome.get_mut("warm_start") {
            if let Some(items) = warm.as_array() {
                let doubles: Result<Vec<f64>, String> =
                    items.iter().map(|x| double(x, "warm_start")).collect();
                if let Ok(doubles) = doubles {
                    *warm = Value::String(encode_doubles(doubles.into_iter()));
                }
            }
        }
        if let Some(modes) = outcome.get_mut("modes").and_then(Value::as_array_mut) {
            for mode in modes {
                let Some(shape) = mode.get_mut("shape") else {
                    continue;
                };
                let Some(pairs) = shape.as_array() else {
                    continue;
                };
                let doubles: Result<Vec<f64>, String> = pairs
                    .iter()
                    .flat_map(|pair| match pair.as_array().map(Vec::as_slice) {
                        Some([re, im]) => vec![double(re, "shape"), double(im, "shape")],
                        _ => vec![Err("shape: an entry is not a [re, im] pair".to_string())],
                    })
                    .collect();
                if let Ok(doubles) = doubles {
                    *shape = Value::String(encode_doubles(doubles.into_iter()));
                }
            }
        }
    }
    serde_json::to_string(&value)
}

/// A record from one line of `points.jsonl` in either points format.
pub fn decode_line(text: &str) -> Result<PointRecord, String> {
    let mut value: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    if let Some(outcome) = value.get_mut("outcome").and_then(Value::as_object_mut) {
        if let Some(warm) = outcome.get_mut("warm_start") {
            if let Some(text) = warm.as_str() {
                let doubles = decode_doubles(text).map_err(|e| format!("warm_start: {e}"))?;
                *warm = Value::Array(doubles.into_iter().map(number).collect());
            }
        }
        if let Some(modes) = outcome.get_mut("modes").and_then(Value::as_array_mut) {
            for (k, mode) in modes.iter_mut().enumerate() {
                let Some(shape) = mode.get_mut("shape") else {
                    continue;
                };
                let Some(text) = shape.as_str() else {
                    continue;
                };
                let doubles = decode_doubles(text).map_err(|e| format!("modes[{k}].shape: {e}"))?;
                if doubles.len() % 2 != 0 {
                    return Err(format!(
                        "modes[{k}].shape: {} doubles are not [re, im] pairs",
                        doubles.len()
                    ));
                }
                *shape = Value::Array(
                    doubles
                        .chunks_exact(2)
                        .map(|p| Value::Array(vec![number(p[0]), number(p[1])]))
                        .collect(),
                );
            }
        }
    }
    serde_json::from_value(value).map_err(|e| e.to_string())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn doubles_round_trip_bit_for_bit() {
        let xs = [
            0.0,
            -0.0,
            1.0 / 3.0,
            -2.5e-300,
            f64::MIN_POSITIVE / 8.0,
            f64::MAX,
            123_456.789,
        ];
        let back = decode_doubles(&encode_doubles(xs.iter().copied())).unwrap();
        assert_eq!(back.len(), xs.len());
        for (a, b) in xs.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(decode_doubles("").unwrap(), Vec::<f64>::new());
    }

    #[test]
    fn malformed_vectors_are_errors() {
        assert!(
            decode_doubles("not base64!")
                .unwrap_err()
                .contains("not base64")
        );
        // 6 bytes: not a whole double.
        let six = STANDARD.encode([1_u8, 2, 3, 4, 5, 6]);
        assert!(decode_doubles(&six).unwrap_err().contains("8-byte"));
    }
}
