//! Stable hashing: FNV-1a over 128 bits and a canonical text of TOML values, the same on every
//! platform and in every version (the sweep hash of a results directory and the workstation's
//! input keys both use it).

use std::fmt::Write as _;

/// FNV-1a, 128 bits, of `bytes`.
#[must_use]
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    let mut hash = OFFSET;
    for &b in bytes {
        hash ^= u128::from(b);
        hash = hash.wrapping_mul(PRIME);
    }
    hash
}

/// [`fnv1a_128`] of `bytes` as 32 lower-case hex digits.
#[must_use]
pub fn hex_fingerprint(bytes: &[u8]) -> String {
    format!("{:032x}", fnv1a_128(bytes))
}

/// Appends the canonical text of a TOML value to `out`: tables with sorted keys, strings and
/// keys with their lengths, floats in shortest round-trip form.
pub fn canonical_toml(value: &toml::Value, out: &mut String) {
    match value {
        toml::Value::String(s) => {
            let _ = write!(out, "s{}:{s}", s.len());
        }
        toml::Value::Integer(i) => {
            let _ = write!(out, "i{i}");
        }
        toml::Value::Float(f) => {
            let _ = write!(out, "f{f:?}");
        }
        toml::Value::Boolean(b) => {
            let _ = write!(out, "b{b}");
        }
        toml::Value::Datetime(d) => {
            let _ = write!(out, "d{d}");
        }
        toml::Value::Array(items) => {
            let _ = write!(out, "[{}", items.len());
            for item in items {
                out.push(',');
                canonical_toml(item, out);
            }
            out.push(']');
        }
        toml::Value::Table(table) => {
            let mut keys: Vec<&String> = table.keys().collect();
            keys.sort();
            let _ = write!(out, "{{{}", keys.len());
            for key in keys {
                let _ = write!(out, ",k{}:{key}=", key.len());
                canonical_toml(&table[key], out);
            }
            out.push('}');
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // The offset basis for no bytes; "a" and "foobar" as listed with the reference code.
        assert_eq!(hex_fingerprint(b""), "6c62272e07bb014262b821756295c58d");
        assert_eq!(hex_fingerprint(b"a"), "d228cb696f1a8caf78912b704e4a8964");
        assert_eq!(
            hex_fingerprint(b"foobar"),
            "343e1662793c64bf6f0d3597ba446f18"
        );
    }
}
