//! One stored value as a self-checking byte string: a header that names the format, the kind
//! and the full key, and a digest of key and payload. Whatever is read back — a torn write, a
//! truncated or foreign file, a flipped bit, another key under the same name, another format —
//! decodes to an error (a miss), never to a wrong value and never a panic.
//!
//! ```text
//! offset  size  field
//!      0     8  magic "TVIMODEL"
//!      8     2  format version (u16 LE, STORE_FORMAT_VERSION)
//!     10     1  kind code
//!     11     1  reserved, 0 (checked)
//!     12     4  key length K (u32 LE)
//!     16     8  payload length P (u64 LE)
//!     24    32  SHA-256 of key ‖ payload
//!     56     K  key (the canonical parameters, UTF-8)
//!   56+K     P  payload
//! ```
//! The file's length must be exactly 56 + K + P.

use sha2::{Digest, Sha256};

use super::{Kind, STORE_FORMAT_VERSION};

pub const MAGIC: &[u8; 8] = b"TVIMODEL";
pub const HEADER_BYTES: usize = 56;

/// Why bytes are not the entry asked for.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EntryError {
    #[error("shorter than a header ({0} bytes)")]
    Truncated(usize),
    #[error("not an entry (magic)")]
    NotAnEntry,
    #[error("format version {0}, not {STORE_FORMAT_VERSION}")]
    OtherFormat(u16),
    #[error("an entry of another kind ({0})")]
    OtherKind(u8),
    #[error("{actual} bytes where the header announces {announced}")]
    Length { announced: u64, actual: u64 },
    #[error("an entry for another key")]
    OtherKey,
    #[error("digest mismatch")]
    Digest,
}

fn digest(key: &[u8], payload: &[u8]) -> [u8; 32] {
    let mut hasher = Sha256::new();
    hasher.update(key);
    hasher.update(payload);
    hasher.finalize().into()
}

/// The entry for `payload` under `key`.
pub fn encode(kind: Kind, key: &str, payload: &[u8]) -> Vec<u8> {
    let key = key.as_bytes();
    let mut bytes = Vec::with_capacity(HEADER_BYTES + key.len() + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&STORE_FORMAT_VERSION.to_le_bytes());
    bytes.push(kind.code());
    bytes.push(0);
    let key_len = u32::try_from(key.len()).expect("a canonical key is far below 4 GiB");
    bytes.extend_from_slice(&key_len.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&digest(key, payload));
    bytes.extend_from_slice(key);
    bytes.extend_from_slice(payload);
    bytes
}

/// Where the payload of the entry for `key` lies in `bytes`, checked in full.
pub fn payload_range(
    bytes: &[u8],
    kind: Kind,
    key: &str,
) -> Result<std::ops::Range<usize>, EntryError> {
    if bytes.len() < HEADER_BYTES {
        return Err(EntryError::Truncated(bytes.len()));
    }
    let field = |at: usize, len: usize| &bytes[at..at + len];
    if field(0, 8) != MAGIC {
        return Err(EntryError::NotAnEntry);
    }
    let version = u16::from_le_bytes(field(8, 2).try_into().expect("two bytes"));
    if version != STORE_FORMAT_VERSION {
        return Err(EntryError::OtherFormat(version));
    }
    if bytes[10] != kind.code() {
        return Err(EntryError::OtherKind(bytes[10]));
    }
    if bytes[11] != 0 {
        return Err(EntryError::NotAnEntry);
    }
    let key_len = u32::from_le_bytes(field(12, 4).try_into().expect("four bytes")) as u64;
    let payload_len = u64::from_le_bytes(field(16, 8).try_into().expect("eight bytes"));
    // Checked sums: a garbage header may announce lengths near u64::MAX.
    let announced = (HEADER_BYTES as u64)
        .checked_add(key_len)
        .and_then(|n| n.checked_add(payload_len));
    if announced != Some(bytes.len() as u64) {
        return Err(EntryError::Length {
            announced: announced.unwrap_or(u64::MAX),
            actual: bytes.len() as u64,
        });
    }
    let key_end = HEADER_BYTES + key_len as usize;
    let (stored_key, payload) = (&bytes[HEADER_BYTES..key_end], &bytes[key_end..]);
    if stored_key != key.as_bytes() {
        return Err(EntryError::OtherKey);
    }
    if digest(stored_key, payload) != field(24, 32) {
        return Err(EntryError::Digest);
    }
    Ok(key_end..bytes.len())
}

/// The name of the entry for `key`: the kind and the SHA-256 of kind and key (the key itself is
/// unbounded and may hold any character; the full key inside the entry settles a collision).
pub fn file_name(kind: Kind, key: &str) -> String {
    let mut hasher = Sha256::new();
    hasher.update(kind.name().as_bytes());
    hasher.update([0]);
    hasher.update(key.as_bytes());
    let hash: [u8; 32] = hasher.finalize().into();
    let hex: String = hash.iter().map(|b| format!("{b:02x}")).collect();
    format!("{}-{hex}.entry", kind.name())
}

#[cfg(test)]
mod tests {
    use super::*;

    const KEY: &str = r#"{"track":{"type":"ballasted"},"distances_m":[16]}"#;

    fn entry() -> Vec<u8> {
        encode(Kind::Prediction, KEY, b"the payload \x00\xff bytes")
    }

    #[test]
    fn an_entry_round_trips() {
        let bytes = entry();
        let range = payload_range(&bytes, Kind::Prediction, KEY).unwrap();
        assert_eq!(&bytes[range], b"the payload \x00\xff bytes");
        let empty = encode(Kind::RailReceptance, "", b"");
        assert_eq!(
            payload_range(&empty, Kind::RailReceptance, ""),
            Ok(HEADER_BYTES..HEADER_BYTES)
        );
    }

    // A write cut anywhere (a torn file) is a miss: every prefix, the empty file included.
    #[test]
    fn every_truncation_is_refused() {
        let bytes = entry();
        for len in 0..bytes.len() {
            assert!(
                payload_range(&bytes[..len], Kind::Prediction, KEY).is_err(),
                "{len} bytes"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(matches!(
            payload_range(&longer, Kind::Prediction, KEY),
            Err(EntryError::Length { .. })
        ));
    }

    // Any single flipped bit, in the header, the key or the payload, is caught.
    #[test]
    fn every_flipped_bit_is_refused() {
        let bytes = entry();
        for at in 0..bytes.len() {
            for bit in 0..8 {
                let mut flipped = bytes.clone();
                flipped[at] ^= 1 << bit;
                assert!(
                    payload_range(&flipped, Kind::Prediction, KEY).is_err(),
                    "byte {at} bit {bit}"
                );
            }
        }
    }

    #[test]
    fn another_key_kind_or_format_is_refused() {
        let bytes = entry();
        assert_eq!(
            payload_range(&bytes, Kind::Prediction, "another site"),
            Err(EntryError::OtherKey)
        );
        assert_eq!(
            payload_range(&bytes, Kind::SiteProfile, KEY),
            Err(EntryError::OtherKind(Kind::Prediction.code()))
        );
        let mut other_format = bytes.clone();
        other_format[8..10].copy_from_slice(&(STORE_FORMAT_VERSION + 1).to_le_bytes());
        assert_eq!(
            payload_range(&other_format, Kind::Prediction, KEY),
            Err(EntryError::OtherFormat(STORE_FORMAT_VERSION + 1))
        );
    }

    // Garbage, including headers announcing absurd lengths, never panics.
    #[test]
    fn garbage_is_refused_without_panicking() {
        let mut huge = entry();
        huge[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        huge[16..24].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(payload_range(&huge, Kind::Prediction, KEY).is_err());
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for len in [0, 1, 55, 56, 57, 200, 4096] {
            let noise: Vec<u8> = (0..len)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    state as u8
                })
                .collect();
            assert!(payload_range(&noise, Kind::Prediction, KEY).is_err());
        }
    }

    #[test]
    fn names_differ_by_kind_and_key() {
        let a = file_name(Kind::Prediction, KEY);
        assert_ne!(a, file_name(Kind::SiteProfile, KEY));
        assert_ne!(a, file_name(Kind::Prediction, "x"));
        assert!(a.starts_with("prediction-") && a.ends_with(".entry"), "{a}");
        assert_eq!(a.len(), "prediction-".len() + 64 + ".entry".len());
    }
}
