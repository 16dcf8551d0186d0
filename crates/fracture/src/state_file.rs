//! The checked framing of a saved [`RunState`](crate::RunState) file: one header line with
//! the format, the SHA-256 and the length of the JSON that follows.
//!
//! ```text
//! <format> sha256=<64 lower-case hex digits> bytes=<length of the JSON>
//! {"format":"<format>",…}
//! ```
//!
//! A state is hours of work at L = 32 and is resumed bit for bit, so it is read only when the
//! header's length and checksum are those of the JSON: a file cut short, a flipped bit
//! anywhere, bytes appended, a header of another format are refused with a message that says
//! which ([`unseal_state`]). Writing it atomically (temporary file, fsync, rename) is the
//! caller's part; the checksum catches what happens to the file after that (a damaged disk, a
//! copy cut short, a hand edit). Campaigns (`campaign::store::state`) and `beamfrac run
//! --resume` frame their states this way, each with its own format tag.
//!
//! # Example
//! ```
//! let sealed = fracture::seal_state("my-state/1", br#"{"x":1}"#);
//! assert_eq!(fracture::unseal_state("my-state/1", &sealed).unwrap(), br#"{"x":1}"#);
//! let mut damaged = sealed.clone();
//! *damaged.last_mut().unwrap() ^= 1;
//! assert!(fracture::unseal_state("my-state/1", &damaged).is_err());
//! ```

use sha2::{Digest, Sha256};

use crate::FractureError;

/// Longest header line read (a header is about 120 bytes; a longer first line is not one).
const MAX_HEADER: usize = 256;

/// The bytes of a state file of format `format` holding `json`: the header line, then `json`.
pub fn seal_state(format: &str, json: &[u8]) -> Vec<u8> {
    let mut out = format!(
        "{format} sha256={} bytes={}\n",
        sha256_hex(json),
        json.len()
    )
    .into_bytes();
    out.extend_from_slice(json);
    out
}

/// The JSON of a state file of format `format`, once its header's length and checksum are
/// checked against it.
///
/// # Errors
/// [`FractureError::DamagedState`] naming what is wrong: no header line, a header of another
/// format or not of the form above, a length that differs (cut short or bytes added), a
/// checksum that differs.
pub fn unseal_state<'a>(format: &str, bytes: &'a [u8]) -> Result<&'a [u8], FractureError> {
    let damaged = |m: String| FractureError::DamagedState(m);
    let end = bytes
        .iter()
        .take(MAX_HEADER)
        .position(|&b| b == b'\n')
        .ok_or_else(|| {
            damaged(format!(
                "not a state file: no `{format} sha256=… bytes=…` header line"
            ))
        })?;
    let (header, body) = (&bytes[..end], &bytes[end + 1..]);
    let header =
        std::str::from_utf8(header).map_err(|_| damaged("the state header is not text".into()))?;
    let (sha, len) = parse_header(format, header)?;
    if body.len() != len {
        return Err(damaged(format!(
            "the state is damaged: {} bytes of JSON where the header says {len} ({})",
            body.len(),
            if body.len() < len {
                "cut short"
            } else {
                "bytes added"
            }
        )));
    }
    let actual = sha256_hex(body);
    if actual != sha {
        return Err(damaged(format!(
            "the state is damaged: its SHA-256 is {actual}, the header says {sha}"
        )));
    }
    Ok(body)
}

/// Lower-case hex of the SHA-256 of `bytes`: the checksum of a state file, and how a state
/// names the files it belongs to.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The checksum and length of a header line `FORMAT sha256=HEX bytes=N` (lower-case hex, as
/// written: an upper-case digit is a flipped bit).
fn parse_header<'h>(format: &str, header: &'h str) -> Result<(&'h str, usize), FractureError> {
    let bad = || {
        FractureError::DamagedState(format!(
            "the state header `{}` is not `{format} sha256=<64 hex digits> bytes=<length>`",
            header.chars().take(80).collect::<String>()
        ))
    };
    let mut words = header.split(' ');
    let found = words.next().ok_or_else(bad)?;
    if found != format {
        return Err(FractureError::DamagedState(format!(
            "a state file of format `{}`, not {format}",
            found.chars().take(40).collect::<String>()
        )));
    }
    let sha = words
        .next()
        .and_then(|w| w.strip_prefix("sha256="))
        .filter(|h| h.len() == 64 && h.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f')))
        .ok_or_else(bad)?;
    let len = words
        .next()
        .and_then(|w| w.strip_prefix("bytes="))
        .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
        .and_then(|n| n.parse::<usize>().ok())
        .ok_or_else(bad)?;
    if words.next().is_some() {
        return Err(bad());
    }
    Ok((sha, len))
}

#[cfg(test)]
mod tests {
    use super::*;

    const FORMAT: &str = "test-state/1";

    #[test]
    fn the_header_is_format_checksum_and_length() {
        let sealed = seal_state(FORMAT, b"{}");
        let text = String::from_utf8(sealed).unwrap();
        // SHA-256 of "{}"
        assert_eq!(
            text,
            "test-state/1 sha256=44136fa355b3678a1146ad16f7e8649e94fb4fc21fe77e8310c060f61caaff8a \
             bytes=2\n{}"
        );
    }

    #[test]
    fn every_damage_is_refused_with_what_it_is() {
        let sealed = seal_state(FORMAT, br#"{"a":[1,2,3]}"#);
        let err = |b: &[u8]| unseal_state(FORMAT, b).unwrap_err().to_string();
        assert!(err(&sealed[..sealed.len() - 1]).contains("cut short"));
        assert!(err(&[sealed.as_slice(), b" "].concat()).contains("bytes added"));
        let mut flipped = sealed.clone();
        *flipped.last_mut().unwrap() ^= 4;
        assert!(err(&flipped).contains("SHA-256"));
        assert!(
            unseal_state("other/1", &sealed)
                .unwrap_err()
                .to_string()
                .contains("other/1")
        );
        assert!(err(b"").contains("no `test-state/1 sha256"));
        assert!(err(b"test-state/1 sha256=12 bytes=2\n{}").contains("is not `"));
    }
}
