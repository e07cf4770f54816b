//! Named columns of integers and floats, the storage of the compact binary
//! model file (`model_file`, format version 2).
//!
//! A column is a byte string: a one-byte predictor tag, the value count
//! as a LEB128 varint, then the values. Integer columns store each value's
//! difference from a prediction, zigzagged and varint-coded, with the
//! predictor that gives the fewest bytes picked per column:
//!
//! * `Plain` — the value itself (flags, kinds, counts);
//! * `Previous` — the previous value of the column (sorted lists, a
//!   record's link to a store filled in the same order, such as an edge
//!   use's edge);
//! * `Own` — the value's own position (a link to a record made next to
//!   it: an edge use's `next`, `mate`, `radial`).
//!
//! So the Radial Edge links of a freshly built model take one or two bytes
//! each instead of the four of a `u32`, without any model-specific rule
//! here: the topology decides what goes in a column (`topology::pack`).
//! Float columns hold the IEEE bits little-endian, so values come back
//! bit for bit. [`Columns::deflate_all`] then deflates (miniz, fastest
//! level) every column that gets shorter — repeated link patterns and
//! exponent bytes go — flagging its tag and giving the raw length, and
//! [`Columns::decode`] undoes both, column by column in parallel.
//!
//! Decoding never trusts the bytes: truncation, overlong varints, unknown
//! tags, trailing bytes and wrong lengths are [`PackError`]s naming the
//! column.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use thiserror::Error;

/// Why a packed column could not be read.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum PackError {
    /// A column the reader needs is not in the file.
    #[error("column `{0}` is missing")]
    Missing(String),
    /// A column that is there but cannot be what it claims.
    #[error("column `{column}`: {what}")]
    Bad {
        /// The column's name.
        column: String,
        /// What is wrong with it.
        what: String,
    },
}

impl PackError {
    /// A [`PackError::Bad`] of `column`.
    pub(crate) fn bad(column: &str, what: impl Into<String>) -> PackError {
        PackError::Bad {
            column: column.to_string(),
            what: what.into(),
        }
    }
}

/// Set in the tag of a deflated column: the raw column's length (varint)
/// and its deflate stream follow the tag.
const DEFLATED: u8 = 0x80;
/// Deflate level: 1 is miniz's fastest; higher levels gain a few percent
/// on these columns for several times the time.
const LEVEL: u8 = 1;
/// Columns shorter than this are stored as they are.
const MIN_DEFLATE: usize = 256;

const PLAIN: u8 = 0;
const PREVIOUS: u8 = 1;
const OWN: u8 = 2;
const FLOAT: u8 = 3;

fn zigzag(d: i64) -> u64 {
    ((d << 1) ^ (d >> 63)) as u64
}

fn unzigzag(z: u64) -> i64 {
    ((z >> 1) as i64) ^ -((z & 1) as i64)
}

fn varint_len(mut z: u64) -> usize {
    let mut n = 1;
    while z >= 0x80 {
        z >>= 7;
        n += 1;
    }
    n
}

fn put_varint(out: &mut Vec<u8>, mut z: u64) {
    while z >= 0x80 {
        out.push((z as u8 & 0x7f) | 0x80);
        z >>= 7;
    }
    out.push(z as u8);
}

/// The difference `value − prediction` a predictor stores for position `i`.
fn residual(tag: u8, values: &[u64], i: usize) -> u64 {
    let v = values[i];
    match tag {
        PLAIN => v,
        PREVIOUS => zigzag(v.wrapping_sub(if i == 0 { 0 } else { values[i - 1] }) as i64),
        _ => zigzag(v.wrapping_sub(i as u64) as i64),
    }
}

/// Encodes integers with the predictor that makes the shortest column.
pub(crate) fn encode_ints(values: &[u64]) -> Vec<u8> {
    let size = |tag| {
        (0..values.len())
            .map(|i| varint_len(residual(tag, values, i)))
            .sum::<usize>()
    };
    let tag = [PLAIN, PREVIOUS, OWN]
        .into_iter()
        .min_by_key(|&t| size(t))
        .unwrap_or(PLAIN);
    let mut out = Vec::with_capacity(size(tag) + 10);
    out.push(tag);
    put_varint(&mut out, values.len() as u64);
    for i in 0..values.len() {
        put_varint(&mut out, residual(tag, values, i));
    }
    out
}

/// Encodes floats bit for bit.
pub(crate) fn encode_f64s(values: &[f64]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 * values.len() + 10);
    out.push(FLOAT);
    put_varint(&mut out, values.len() as u64);
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// The column deflated when that makes it shorter.
fn deflate(raw: Vec<u8>) -> Vec<u8> {
    if raw.len() < MIN_DEFLATE {
        return raw;
    }
    let z = miniz_oxide::deflate::compress_to_vec(&raw[1..], LEVEL);
    let mut out = Vec::with_capacity(z.len() + 11);
    out.push(raw[0] | DEFLATED);
    put_varint(&mut out, (raw.len() - 1) as u64);
    out.extend_from_slice(&z);
    if out.len() < raw.len() {
        out
    } else {
        raw
    }
}

/// A deflated column inflated back (its tag without the flag); others
/// unchanged. The stated length bounds what is allocated.
fn inflate<'a>(column: &str, bytes: &'a [u8]) -> Result<std::borrow::Cow<'a, [u8]>, PackError> {
    match bytes.first() {
        Some(&tag) if tag & DEFLATED != 0 => {
            let mut c = Cursor {
                column,
                bytes,
                at: 1,
            };
            let len = c.varint()?;
            // Deflate expands at most ~1032:1; a larger claim is corrupt.
            let z = &bytes[c.at..];
            if len > 1032 * z.len() as u64 + 64 {
                return Err(PackError::bad(
                    column,
                    format!("claims {len} bytes from {} deflated", z.len()),
                ));
            }
            let raw = miniz_oxide::inflate::decompress_to_vec_with_limit(z, len as usize)
                .map_err(|e| PackError::bad(column, format!("cannot inflate: {:?}", e.status)))?;
            if raw.len() as u64 != len {
                return Err(PackError::bad(
                    column,
                    format!("inflates to {} bytes, not {len}", raw.len()),
                ));
            }
            let mut out = Vec::with_capacity(raw.len() + 1);
            out.push(tag & !DEFLATED);
            out.extend_from_slice(&raw);
            Ok(std::borrow::Cow::Owned(out))
        }
        _ => Ok(std::borrow::Cow::Borrowed(bytes)),
    }
}

/// A cursor over one column's bytes.
struct Cursor<'a> {
    column: &'a str,
    bytes: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn varint(&mut self) -> Result<u64, PackError> {
        let mut z = 0u64;
        for shift in (0..64).step_by(7) {
            let b = *self
                .bytes
                .get(self.at)
                .ok_or_else(|| PackError::bad(self.column, "truncated"))?;
            self.at += 1;
            if shift == 63 && b > 1 {
                break;
            }
            z |= u64::from(b & 0x7f) << shift;
            if b < 0x80 {
                return Ok(z);
            }
        }
        Err(PackError::bad(self.column, "varint longer than 64 bits"))
    }

    /// The tag and the value count, the count checked against the bytes
    /// left (each value takes at least `min_bytes`), so a corrupted count
    /// cannot make the reader allocate more than the file's size.
    fn header(&mut self, min_bytes: usize) -> Result<(u8, usize), PackError> {
        let tag = *self
            .bytes
            .first()
            .ok_or_else(|| PackError::bad(self.column, "empty"))?;
        self.at = 1;
        let n = self.varint()?;
        let left = (self.bytes.len() - self.at) as u64;
        if n.saturating_mul(min_bytes as u64) > left {
            return Err(PackError::bad(
                self.column,
                format!("claims {n} values in {left} bytes"),
            ));
        }
        Ok((tag, n as usize))
    }

    fn finish(&self) -> Result<(), PackError> {
        if self.at != self.bytes.len() {
            return Err(PackError::bad(
                self.column,
                format!(
                    "{} bytes left after the last value",
                    self.bytes.len() - self.at
                ),
            ));
        }
        Ok(())
    }
}

/// Decodes an integer column written by [`encode_ints`].
pub(crate) fn decode_ints(column: &str, bytes: &[u8]) -> Result<Vec<u64>, PackError> {
    let bytes = inflate(column, bytes)?;
    let mut c = Cursor {
        column,
        bytes: &bytes,
        at: 0,
    };
    let (tag, n) = c.header(1)?;
    if tag > OWN {
        return Err(PackError::bad(
            column,
            format!("not an integer column (tag {tag})"),
        ));
    }
    let mut out: Vec<u64> = Vec::with_capacity(n);
    for i in 0..n {
        let r = c.varint()?;
        out.push(match tag {
            PLAIN => r,
            PREVIOUS => out
                .last()
                .copied()
                .unwrap_or(0)
                .wrapping_add(unzigzag(r) as u64),
            _ => (i as u64).wrapping_add(unzigzag(r) as u64),
        });
    }
    c.finish()?;
    Ok(out)
}

/// Decodes a float column written by [`encode_f64s`].
pub(crate) fn decode_f64s(column: &str, bytes: &[u8]) -> Result<Vec<f64>, PackError> {
    let bytes = inflate(column, bytes)?;
    let mut c = Cursor {
        column,
        bytes: &bytes,
        at: 0,
    };
    let (tag, n) = c.header(8)?;
    if tag != FLOAT {
        return Err(PackError::bad(
            column,
            format!("not a float column (tag {tag})"),
        ));
    }
    let out = bytes[c.at..c.at + 8 * n]
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("chunks of 8")))
        .collect();
    c.at += 8 * n;
    c.finish()?;
    Ok(out)
}

/// A set of named columns (serialised as a map from name to bytes).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub(crate) struct Columns {
    map: BTreeMap<String, serde_bytes::ByteBuf>,
}

impl Columns {
    /// Stores integers under `name`.
    pub(crate) fn put_ints(&mut self, name: &str, values: &[u64]) {
        self.put(name, encode_ints(values));
    }

    /// Stores floats under `name`.
    pub(crate) fn put_f64s(&mut self, name: &str, values: &[f64]) {
        self.put(name, encode_f64s(values));
    }

    fn put(&mut self, name: &str, bytes: Vec<u8>) {
        let old = self
            .map
            .insert(name.to_string(), serde_bytes::ByteBuf::from(bytes));
        debug_assert!(old.is_none(), "column {name} written twice");
    }

    /// Deflates every column that gets shorter (in parallel).
    pub(crate) fn deflate_all(&mut self) {
        use rayon::prelude::*;
        let mut cols: Vec<&mut serde_bytes::ByteBuf> = self.map.values_mut().collect();
        cols.par_iter_mut().for_each(|b| {
            let raw = std::mem::take(&mut **b).into_vec();
            **b = serde_bytes::ByteBuf::from(deflate(raw));
        });
    }

    /// Every column inflated and decoded (in parallel), for reading.
    pub(crate) fn decode(self) -> Result<Decoded, PackError> {
        use rayon::prelude::*;
        let cols: Vec<(String, serde_bytes::ByteBuf)> = self.map.into_iter().collect();
        let decoded: Vec<(String, Values)> = cols
            .into_par_iter()
            .map(|(name, b)| {
                let raw = inflate(&name, &b)?;
                let v = if raw.first() == Some(&FLOAT) {
                    Values::Floats(decode_f64s(&name, &raw)?)
                } else {
                    Values::Ints(decode_ints(&name, &raw)?)
                };
                Ok((name, v))
            })
            .collect::<Result<_, PackError>>()?;
        Ok(Decoded {
            map: decoded.into_iter().collect(),
        })
    }

    /// Drops column `name` (tests of incomplete files).
    #[cfg(test)]
    pub(crate) fn remove(&mut self, name: &str) {
        self.map.remove(name);
    }

    /// Bytes per column, largest first (for reports and tuning).
    pub(crate) fn sizes(&self) -> Vec<(String, usize)> {
        let mut s: Vec<(String, usize)> =
            self.map.iter().map(|(k, v)| (k.clone(), v.len())).collect();
        s.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        s
    }
}

/// A decoded column.
enum Values {
    Ints(Vec<u64>),
    Floats(Vec<f64>),
}

/// The columns of a file, decoded.
pub(crate) struct Decoded {
    map: BTreeMap<String, Values>,
}

impl Decoded {
    fn get(&self, name: &str) -> Result<&Values, PackError> {
        self.map
            .get(name)
            .ok_or_else(|| PackError::Missing(name.to_string()))
    }

    /// Is there a column `name`?
    pub(crate) fn has(&self, name: &str) -> bool {
        self.map.contains_key(name)
    }

    /// The integers under `name`.
    pub(crate) fn ints(&self, name: &str) -> Result<&[u64], PackError> {
        match self.get(name)? {
            Values::Ints(v) => Ok(v),
            Values::Floats(_) => Err(PackError::bad(name, "floats where integers are expected")),
        }
    }

    /// The integers under `name`, which must be `n`.
    pub(crate) fn ints_n(&self, name: &str, n: usize) -> Result<&[u64], PackError> {
        let v = self.ints(name)?;
        expect_len(name, v.len(), n)?;
        Ok(v)
    }

    /// The floats under `name`.
    pub(crate) fn f64s(&self, name: &str) -> Result<&[f64], PackError> {
        match self.get(name)? {
            Values::Floats(v) => Ok(v),
            Values::Ints(_) => Err(PackError::bad(name, "integers where floats are expected")),
        }
    }

    /// The floats under `name`, which must be `n`.
    pub(crate) fn f64s_n(&self, name: &str, n: usize) -> Result<&[f64], PackError> {
        let v = self.f64s(name)?;
        expect_len(name, v.len(), n)?;
        Ok(v)
    }
}

fn expect_len(name: &str, found: usize, n: usize) -> Result<(), PackError> {
    if found != n {
        return Err(PackError::bad(
            name,
            format!("{found} values, expected {n}"),
        ));
    }
    Ok(())
}

/// `v` as a `u32` (a handle, a count), or an error naming `column`.
pub(crate) fn to_u32(column: &str, v: u64) -> Result<u32, PackError> {
    u32::try_from(v).map_err(|_| PackError::bad(column, format!("value {v} exceeds u32")))
}

/// An optional `u32` stored as `0` (none) or `value + 1`.
pub(crate) fn some_plus_one(v: Option<u32>) -> u64 {
    v.map_or(0, |x| u64::from(x) + 1)
}

/// The inverse of [`some_plus_one`].
pub(crate) fn from_plus_one(column: &str, v: u64) -> Result<Option<u32>, PackError> {
    if v == 0 {
        Ok(None)
    } else {
        to_u32(column, v - 1).map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn each_predictor_is_picked_where_it_is_shortest() {
        // Links to records made near each one: 60 before or after their
        // own position (one byte as `Own`), neighbours 120 apart.
        let own: Vec<u64> = (0..1000u64)
            .map(|i| if i % 2 == 0 || i < 60 { i + 60 } else { i - 60 })
            .collect();
        assert_eq!(encode_ints(&own)[0], OWN);
        let flags: Vec<u64> = (0..1000u64).map(|i| i % 2).collect();
        assert_eq!(encode_ints(&flags)[0], PLAIN);
        let slow: Vec<u64> = (0..1000u64).map(|i| 1_000_000 + i / 3).collect();
        assert_eq!(encode_ints(&slow)[0], PREVIOUS);
        // One byte per value plus the header, against four for a u32.
        assert!(encode_ints(&own).len() <= 1000 + 3);
    }

    #[test]
    fn corrupted_columns_are_errors_not_panics() {
        let good = encode_ints(&[1, 2, 300, 4]);
        for cut in 0..good.len() {
            assert!(decode_ints("c", &good[..cut]).is_err(), "cut at {cut}");
        }
        let mut long = good.clone();
        long.push(0);
        assert!(decode_ints("c", &long).is_err());
        let mut tag = good.clone();
        tag[0] = 9;
        assert!(decode_ints("c", &tag).is_err());
        // A count far beyond the bytes is refused before allocating.
        let mut huge = vec![PLAIN];
        put_varint(&mut huge, u64::MAX / 2);
        assert_eq!(
            decode_ints("c", &huge),
            Err(PackError::bad(
                "c",
                format!("claims {} values in 0 bytes", u64::MAX / 2)
            ))
        );
        assert!(decode_f64s("c", &good).is_err());
        let overlong = [
            PLAIN, 1, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f,
        ];
        assert!(decode_ints("c", &overlong).is_err());
        assert_eq!(
            Columns::default().decode().unwrap().ints("x").err(),
            Some(PackError::Missing("x".into()))
        );
    }

    proptest! {
        #[test]
        fn integers_round_trip(values in proptest::collection::vec(any::<u64>(), 0..200)) {
            prop_assert_eq!(decode_ints("c", &encode_ints(&values)).unwrap(), values);
        }

        #[test]
        fn floats_round_trip_bit_for_bit(bits in proptest::collection::vec(any::<u64>(), 0..200)) {
            let values: Vec<f64> = bits.iter().map(|&b| f64::from_bits(b)).collect();
            let back = decode_f64s("c", &encode_f64s(&values)).unwrap();
            prop_assert_eq!(
                back.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                bits
            );
        }
    }
}
