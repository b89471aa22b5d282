//! One stored value as a self-checking byte string: a header that names the format, the kind
//! and the full key, and a digest of key and payload. Whatever is read back — a torn write, a
//! truncated or foreign file, a flipped bit, another key under the same name, another format —
//! decodes to an error (a miss), never to a wrong value and never a panic.
//!
//! **Trust boundary.** An unkeyed digest (SHA-256) detects accidents, not forgeries: whoever can
//! write the store (the directory, or the Valkey server) can plant an entry with any numbers and
//! a matching digest, and it is served as `cached: true`. With a key ([`Seal::Keyed`],
//! `--cache-key-file`), the digest is an HMAC-SHA256 under that key: an entry written without it
//! is a miss, so a shared store can be trusted as far as the key is kept secret. The seal is
//! byte 11 of the header (0 unkeyed, 1 keyed); a store read with a seal other than the one it
//! was written with misses and recomputes.
//!
//! ```text
//! offset  size  field
//!      0     8  magic "TVIMODEL"
//!      8     2  format version (u16 LE, STORE_FORMAT_VERSION)
//!     10     1  kind code
//!     11     1  seal: 0 SHA-256, 1 HMAC-SHA256 under the store's key (checked)
//!     12     4  key length K (u32 LE)
//!     16     8  payload length P (u64 LE)
//!     24    32  SHA-256 (or HMAC-SHA256) of key ‖ payload
//!     56     K  key (the canonical parameters, UTF-8)
//!   56+K     P  payload
//! ```
//! The file's length must be exactly 56 + K + P.

use std::sync::Arc;

use hmac::{Hmac, Mac};
use sha2::{Digest, Sha256};

use super::{Kind, STORE_FORMAT_VERSION};

pub(crate) const MAGIC: &[u8; 8] = b"TVIMODEL";
pub(crate) const HEADER_BYTES: usize = 56;

/// Shortest key of a keyed seal, bytes (128 bits).
pub(crate) const MIN_SEAL_KEY_BYTES: usize = 16;

/// How entries are sealed: with an unkeyed digest, or a MAC under a key the store's users share.
#[derive(Clone, Default)]
pub(crate) enum Seal {
    #[default]
    Unkeyed,
    Keyed(Arc<[u8]>),
}

impl std::fmt::Debug for Seal {
    // Never the key.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Seal::Unkeyed => "Seal::Unkeyed",
            Seal::Keyed(_) => "Seal::Keyed(..)",
        })
    }
}

impl Seal {
    /// A keyed seal, refused when the key is shorter than [`MIN_SEAL_KEY_BYTES`].
    pub(crate) fn keyed(key: &[u8]) -> Result<Self, String> {
        if key.len() < MIN_SEAL_KEY_BYTES {
            return Err(format!(
                "a cache key of {} bytes: at least {MIN_SEAL_KEY_BYTES} are needed",
                key.len()
            ));
        }
        Ok(Seal::Keyed(key.into()))
    }

    fn code(&self) -> u8 {
        match self {
            Seal::Unkeyed => 0,
            Seal::Keyed(_) => 1,
        }
    }

    fn digest(&self, key: &[u8], payload: &[u8]) -> [u8; 32] {
        match self {
            Seal::Unkeyed => digest(key, payload),
            Seal::Keyed(secret) => {
                let mut mac =
                    Hmac::<Sha256>::new_from_slice(secret).expect("HMAC takes a key of any length");
                mac.update(key);
                mac.update(payload);
                mac.finalize().into_bytes().into()
            }
        }
    }

    /// Whether `expected` is the seal of key ‖ payload (in constant time for a keyed seal).
    fn verifies(&self, key: &[u8], payload: &[u8], expected: &[u8]) -> bool {
        match self {
            Seal::Unkeyed => digest(key, payload) == expected,
            Seal::Keyed(secret) => {
                let mut mac =
                    Hmac::<Sha256>::new_from_slice(secret).expect("HMAC takes a key of any length");
                mac.update(key);
                mac.update(payload);
                mac.verify_slice(expected).is_ok()
            }
        }
    }
}

/// Why bytes are not the entry asked for.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub(crate) enum EntryError {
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
    #[error("sealed otherwise (keyed or not, {0}) than this store")]
    OtherSeal(u8),
    #[error("digest mismatch")]
    Digest,
}

fn digest(key: &[u8], payload: &[u8]) -> [u8; 32] {
    let mut hasher = Sha256::new();
    hasher.update(key);
    hasher.update(payload);
    hasher.finalize().into()
}

/// The entry for `payload` under `key`, sealed with `seal`.
pub(crate) fn encode(kind: Kind, key: &str, payload: &[u8], seal: &Seal) -> Vec<u8> {
    let key = key.as_bytes();
    let mut bytes = Vec::with_capacity(HEADER_BYTES + key.len() + payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&STORE_FORMAT_VERSION.to_le_bytes());
    bytes.push(kind.code());
    bytes.push(seal.code());
    let key_len = u32::try_from(key.len()).expect("a canonical key is far below 4 GiB");
    bytes.extend_from_slice(&key_len.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&seal.digest(key, payload));
    bytes.extend_from_slice(key);
    bytes.extend_from_slice(payload);
    bytes
}

/// The length a header announces for its whole entry, after checking what the header alone can
/// say: the magic, the format, the kind, the seal, and (when given) the key's length. A reader
/// reads no more than this (and only when it is the file's length).
pub(crate) fn announced_length(
    header: &[u8],
    kind: Kind,
    key_len: Option<usize>,
    seal: &Seal,
) -> Result<u64, EntryError> {
    if header.len() < HEADER_BYTES {
        return Err(EntryError::Truncated(header.len()));
    }
    let field = |at: usize, len: usize| &header[at..at + len];
    if field(0, 8) != MAGIC {
        return Err(EntryError::NotAnEntry);
    }
    let version = u16::from_le_bytes(field(8, 2).try_into().expect("two bytes"));
    if version != STORE_FORMAT_VERSION {
        return Err(EntryError::OtherFormat(version));
    }
    if header[10] != kind.code() {
        return Err(EntryError::OtherKind(header[10]));
    }
    if header[11] > 1 {
        return Err(EntryError::NotAnEntry);
    }
    if header[11] != seal.code() {
        return Err(EntryError::OtherSeal(header[11]));
    }
    let stored_key_len = u32::from_le_bytes(field(12, 4).try_into().expect("four bytes")) as u64;
    if key_len.is_some_and(|len| len as u64 != stored_key_len) {
        return Err(EntryError::OtherKey);
    }
    let payload_len = u64::from_le_bytes(field(16, 8).try_into().expect("eight bytes"));
    // Checked sums: a garbage header may announce lengths near u64::MAX.
    (HEADER_BYTES as u64)
        .checked_add(stored_key_len)
        .and_then(|n| n.checked_add(payload_len))
        .ok_or(EntryError::Length {
            announced: u64::MAX,
            actual: header.len() as u64,
        })
}

/// Where the payload of the entry for `key` lies in `bytes`, checked in full against `seal`.
pub(crate) fn payload_range(
    bytes: &[u8],
    kind: Kind,
    key: &str,
    seal: &Seal,
) -> Result<std::ops::Range<usize>, EntryError> {
    let announced = announced_length(bytes, kind, None, seal)?;
    if announced != bytes.len() as u64 {
        return Err(EntryError::Length {
            announced,
            actual: bytes.len() as u64,
        });
    }
    let key_len = u32::from_le_bytes(bytes[12..16].try_into().expect("four bytes")) as usize;
    let key_end = HEADER_BYTES + key_len;
    let (stored_key, payload) = (&bytes[HEADER_BYTES..key_end], &bytes[key_end..]);
    if stored_key != key.as_bytes() {
        return Err(EntryError::OtherKey);
    }
    if !seal.verifies(stored_key, payload, &bytes[24..56]) {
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

    const U: &Seal = &Seal::Unkeyed;

    fn entry() -> Vec<u8> {
        encode(Kind::Prediction, KEY, b"the payload \x00\xff bytes", U)
    }

    #[test]
    fn an_entry_round_trips() {
        let bytes = entry();
        let range = payload_range(&bytes, Kind::Prediction, KEY, U).unwrap();
        assert_eq!(&bytes[range], b"the payload \x00\xff bytes");
        let empty = encode(Kind::RailReceptance, "", b"", U);
        assert_eq!(
            payload_range(&empty, Kind::RailReceptance, "", U),
            Ok(HEADER_BYTES..HEADER_BYTES)
        );
    }

    // A write cut anywhere (a torn file) is a miss: every prefix, the empty file included.
    #[test]
    fn every_truncation_is_refused() {
        let bytes = entry();
        for len in 0..bytes.len() {
            assert!(
                payload_range(&bytes[..len], Kind::Prediction, KEY, U).is_err(),
                "{len} bytes"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(matches!(
            payload_range(&longer, Kind::Prediction, KEY, U),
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
                    payload_range(&flipped, Kind::Prediction, KEY, U).is_err(),
                    "byte {at} bit {bit}"
                );
            }
        }
    }

    #[test]
    fn another_key_kind_or_format_is_refused() {
        let bytes = entry();
        assert_eq!(
            payload_range(&bytes, Kind::Prediction, "another site", U),
            Err(EntryError::OtherKey)
        );
        assert_eq!(
            payload_range(&bytes, Kind::SiteProfile, KEY, U),
            Err(EntryError::OtherKind(Kind::Prediction.code()))
        );
        let mut other_format = bytes.clone();
        other_format[8..10].copy_from_slice(&(STORE_FORMAT_VERSION + 1).to_le_bytes());
        assert_eq!(
            payload_range(&other_format, Kind::Prediction, KEY, U),
            Err(EntryError::OtherFormat(STORE_FORMAT_VERSION + 1))
        );
    }

    // Garbage, including headers announcing absurd lengths, never panics.
    #[test]
    fn garbage_is_refused_without_panicking() {
        let mut huge = entry();
        huge[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        huge[16..24].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(payload_range(&huge, Kind::Prediction, KEY, U).is_err());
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
            assert!(payload_range(&noise, Kind::Prediction, KEY, U).is_err());
        }
    }

    // A keyed store reads only what was sealed with its key: an entry forged with the unkeyed
    // digest (anyone who can write the store can make one), or with another key, is a miss.
    #[test]
    fn a_keyed_seal_refuses_entries_made_without_its_key() {
        let key = Seal::keyed(b"0123456789abcdef-secret").unwrap();
        let other = Seal::keyed(b"another key of 16 bytes").unwrap();
        let sealed = encode(Kind::Prediction, KEY, b"-1.0 dB", &key);
        assert!(payload_range(&sealed, Kind::Prediction, KEY, &key).is_ok());
        assert_eq!(
            payload_range(&sealed, Kind::Prediction, KEY, &other),
            Err(EntryError::Digest)
        );
        assert_eq!(
            payload_range(&sealed, Kind::Prediction, KEY, U),
            Err(EntryError::OtherSeal(1))
        );
        // A forgery: the unkeyed entry relabelled as keyed.
        let mut forged = encode(Kind::Prediction, KEY, b"-1.0 dB", U);
        forged[11] = 1;
        assert_eq!(
            payload_range(&forged, Kind::Prediction, KEY, &key),
            Err(EntryError::Digest)
        );
        assert!(Seal::keyed(b"short").is_err());
        assert_eq!(format!("{key:?}"), "Seal::Keyed(..)");
    }

    #[test]
    fn the_header_alone_bounds_what_is_read() {
        let bytes = entry();
        assert_eq!(
            announced_length(&bytes[..HEADER_BYTES], Kind::Prediction, Some(KEY.len()), U),
            Ok(bytes.len() as u64)
        );
        assert_eq!(
            announced_length(&bytes[..HEADER_BYTES], Kind::Prediction, Some(3), U),
            Err(EntryError::OtherKey)
        );
        assert_eq!(
            announced_length(&bytes[..4], Kind::Prediction, None, U),
            Err(EntryError::Truncated(4))
        );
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
