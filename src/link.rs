//! Share links (DESIGN.md section 7): a whole world in a URL.
//!
//! A link is the web page's URL followed by `#world=` and the world file's TOML, compressed
//! with raw DEFLATE (RFC 1951) and written in base64url without padding (RFC 4648 section 5),
//! then optionally `&m=<displacement>`. [`link`] writes one, [`parse_fragment`] reads the part
//! after `#` back. Decoding is bounded: the inflated text may not exceed the world file limit
//! ([`crate::world::budget::MAX_FILE_BYTES`]), so a hostile link cannot exhaust memory.

use crate::world::budget::MAX_FILE_BYTES;

/// Where `dpna link` and the desktop app's File > Copy link point by default: the static site
/// of `bash web/build.sh`, served as README.md says (`python3 -m http.server -d dist`).
pub const DEFAULT_BASE: &str = "http://127.0.0.1:8000/";

/// The longest link written (Chromium accepts URLs up to 2 MiB).
pub const MAX_LINK_BYTES: usize = 2 << 20;

/// DEFLATE level: the best compression (world files are small; this costs microseconds).
const LEVEL: u8 = 9;

/// Why a link cannot be made or read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LinkError {
    /// The fragment has no `world=` part.
    #[error("the link has no world in it (no `#world=`)")]
    NoWorld,
    /// A character outside base64url, or a length no base64 text has.
    #[error("the link's world is not base64url text (it may be cut off)")]
    Base64,
    /// The bytes are not a complete raw DEFLATE stream.
    #[error("the link's world does not decompress (it may be cut off)")]
    Deflate,
    /// The world would inflate past the world file limit.
    #[error("the link's world is larger than a world file may be ({MAX_FILE_BYTES} bytes)")]
    TooLarge,
    /// The inflated world is not UTF-8 text.
    #[error("the link's world is not text")]
    NotText,
    /// `m=` is not a displacement number.
    #[error("the link's `m={0}` is not a displacement number")]
    BadDisplacement(String),
    /// The world is too large to fit a link browsers open.
    #[error(
        "the world is too large for a link ({0} bytes; browsers open at most {MAX_LINK_BYTES})"
    )]
    LinkTooLong(usize),
}

/// What a share link holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkData {
    /// The world file's TOML text (not yet parsed or validated).
    pub toml: String,
    /// The displacement to show, when the link names one.
    pub displacement: Option<usize>,
}

/// The fragment (after `#`) of a link to `toml` at displacement `m`.
pub fn fragment(toml: &str, m: Option<usize>) -> String {
    let packed = miniz_oxide::deflate::compress_to_vec(toml.as_bytes(), LEVEL);
    let mut out = String::from("world=");
    out.push_str(&base64url_encode(&packed));
    if let Some(m) = m {
        out.push_str(&format!("&m={m}"));
    }
    out
}

/// The whole link: `base` (the page URL, any fragment of it dropped) + `#` + [`fragment`].
pub fn link(base: &str, toml: &str, m: Option<usize>) -> Result<String, LinkError> {
    let page = base.split('#').next().unwrap_or(base);
    let url = format!("{page}#{}", fragment(toml, m));
    if url.len() > MAX_LINK_BYTES {
        return Err(LinkError::LinkTooLong(url.len()));
    }
    Ok(url)
}

/// Whether a URL fragment (with or without its leading `#`) carries a world.
pub fn has_world(fragment: &str) -> bool {
    fragment
        .trim_start_matches('#')
        .split('&')
        .any(|p| p.starts_with("world="))
}

/// Reads a fragment (with or without its leading `#`): the world's TOML and the displacement.
/// Unknown `key=value` parts are ignored (later versions may add some).
pub fn parse_fragment(fragment: &str) -> Result<LinkData, LinkError> {
    let mut world = None;
    let mut displacement = None;
    for part in fragment.trim_start_matches('#').split('&') {
        if let Some(v) = part.strip_prefix("world=") {
            world = Some(v);
        } else if let Some(v) = part.strip_prefix("m=") {
            let m = v
                .parse::<usize>()
                .map_err(|_| LinkError::BadDisplacement(v.chars().take(20).collect()))?;
            displacement = Some(m);
        }
    }
    let packed = base64url_decode(world.ok_or(LinkError::NoWorld)?)?;
    let limit = usize::try_from(MAX_FILE_BYTES).unwrap_or(usize::MAX);
    let bytes =
        miniz_oxide::inflate::decompress_to_vec_with_limit(&packed, limit).map_err(|e| match e
            .status
        {
            miniz_oxide::inflate::TINFLStatus::HasMoreOutput => LinkError::TooLarge,
            _ => LinkError::Deflate,
        })?;
    let toml = String::from_utf8(bytes).map_err(|_| LinkError::NotText)?;
    Ok(LinkData { toml, displacement })
}

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

/// base64url (RFC 4648 section 5) without padding.
pub fn base64url_encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        // A chunk of k bytes writes k + 1 characters.
        for i in 0..=chunk.len() {
            out.push(char::from(ALPHABET[((n >> (18 - 6 * i)) & 63) as usize]));
        }
    }
    out
}

/// Standard base64 (RFC 4648 section 4) with padding, as `data:` URLs take it.
pub fn base64_encode(bytes: &[u8]) -> String {
    let mut out: String = base64url_encode(bytes)
        .chars()
        .map(|c| match c {
            '-' => '+',
            '_' => '/',
            c => c,
        })
        .collect();
    while !out.len().is_multiple_of(4) {
        out.push('=');
    }
    out
}

/// Reads base64url without padding (trailing `=` is accepted too, as some tools add it).
pub fn base64url_decode(text: &str) -> Result<Vec<u8>, LinkError> {
    let text = text.trim_end_matches('=').as_bytes();
    if text.len() % 4 == 1 {
        return Err(LinkError::Base64);
    }
    let value = |c: u8| -> Result<u32, LinkError> {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'-' => 62,
            b'_' => 63,
            _ => return Err(LinkError::Base64),
        };
        Ok(u32::from(v))
    };
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 2);
    for chunk in text.chunks(4) {
        let mut n = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            n |= value(c)? << (18 - 6 * i);
        }
        // k characters carry k - 1 bytes.
        for i in 0..chunk.len() - 1 {
            out.push((n >> (16 - 8 * i)) as u8);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn base64url_matches_rfc_4648_test_vectors() {
        // RFC 4648 section 10, without padding; the last two use the url-safe characters.
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg"),
            ("fo", "Zm8"),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg"),
            ("fooba", "Zm9vYmE"),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64url_encode(plain.as_bytes()), coded);
            assert_eq!(base64url_decode(coded).unwrap(), plain.as_bytes());
        }
        assert_eq!(base64url_encode(&[0xfb, 0xff]), "-_8");
        assert_eq!(base64url_decode("-_8").unwrap(), vec![0xfb, 0xff]);
        assert_eq!(base64url_decode("Zm9vYg==").unwrap(), b"foob");
    }

    #[test]
    fn base64_pads_and_uses_the_standard_alphabet() {
        assert_eq!(base64_encode(b"f"), "Zg==");
        assert_eq!(base64_encode(b"fo"), "Zm8=");
        assert_eq!(base64_encode(b"foo"), "Zm9v");
        assert_eq!(base64_encode(&[0xfb, 0xff]), "+/8=");
    }

    #[test]
    fn base64url_rejects_foreign_characters_and_impossible_lengths() {
        assert_eq!(base64url_decode("Zm9v+"), Err(LinkError::Base64));
        assert_eq!(base64url_decode("Zm/v"), Err(LinkError::Base64));
        assert_eq!(base64url_decode("Zm9vY"), Err(LinkError::Base64));
        assert_eq!(base64url_decode("Zm 9"), Err(LinkError::Base64));
    }

    #[test]
    fn a_link_carries_the_world_and_the_displacement() {
        let toml = crate::world::examples::S1;
        let url = link("http://host/dpna/index.html#old", toml, Some(7)).unwrap();
        let (page, frag) = url.split_once('#').unwrap();
        assert_eq!(page, "http://host/dpna/index.html");
        assert!(frag.starts_with("world="), "{frag}");
        assert!(frag.ends_with("&m=7"), "{frag}");
        assert!(has_world(frag));
        let data = parse_fragment(&format!("#{frag}")).unwrap();
        assert_eq!(data.toml, toml);
        assert_eq!(data.displacement, Some(7));
        // Compressed: S1's link is shorter than its file (base64 alone would be 4/3 longer).
        assert!(frag.len() < toml.len(), "{} vs {}", frag.len(), toml.len());
        let plain = parse_fragment(&fragment(toml, None)).unwrap();
        assert_eq!(plain.displacement, None);
    }

    #[test]
    fn the_payload_is_raw_deflate_in_base64url() {
        // Read back with independent code: base64url by hand, then the raw (headerless)
        // DEFLATE stream inflated by miniz_oxide's zlib-less entry point.
        let frag = fragment("name = \"x\"\n", None);
        let b64 = frag.strip_prefix("world=").unwrap();
        assert!(
            b64.bytes()
                .all(|c| c.is_ascii_alphanumeric() || c == b'-' || c == b'_')
        );
        let packed = base64url_decode(b64).unwrap();
        // A zlib stream would start with 0x78; raw DEFLATE's first block header does not.
        assert_ne!(packed[0], 0x78);
        let text = miniz_oxide::inflate::decompress_to_vec(&packed).unwrap();
        assert_eq!(text, b"name = \"x\"\n");
    }

    #[test]
    fn broken_links_say_what_is_wrong() {
        assert_eq!(parse_fragment(""), Err(LinkError::NoWorld));
        assert_eq!(parse_fragment("#m=3"), Err(LinkError::NoWorld));
        assert_eq!(parse_fragment("#world=%%%"), Err(LinkError::Base64));
        let good = fragment(crate::world::examples::S1, Some(2));
        // Cut off in the middle: either not base64 any more or an incomplete stream.
        let cut = &good[..good.len() / 2];
        assert!(matches!(
            parse_fragment(cut),
            Err(LinkError::Deflate | LinkError::Base64)
        ));
        assert_eq!(
            parse_fragment(&format!("{}&m=two", fragment("a", None))),
            Err(LinkError::BadDisplacement("two".into()))
        );
        let not_text = format!(
            "world={}",
            base64url_encode(&miniz_oxide::deflate::compress_to_vec(&[0xff, 0xfe], 6))
        );
        assert_eq!(parse_fragment(&not_text), Err(LinkError::NotText));
    }

    #[test]
    fn a_link_that_inflates_past_the_file_limit_is_refused() {
        // 9 MiB of one byte compress to a few KiB: a zip bomb in a URL.
        let big = vec![b'a'; 9 << 20];
        let frag = format!(
            "world={}",
            base64url_encode(&miniz_oxide::deflate::compress_to_vec(&big, 6))
        );
        assert!(frag.len() < 100_000);
        assert_eq!(parse_fragment(&frag), Err(LinkError::TooLarge));
    }

    proptest! {
        #[test]
        fn base64url_round_trips(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            let text = base64url_encode(&bytes);
            prop_assert_eq!(text.len(), (bytes.len() * 4).div_ceil(3));
            prop_assert_eq!(base64url_decode(&text).unwrap(), bytes);
        }

        #[test]
        fn any_text_round_trips_through_a_link(text in ".{0,400}", m in proptest::option::of(0usize..100_000)) {
            let data = parse_fragment(&fragment(&text, m)).unwrap();
            prop_assert_eq!(data.toml, text);
            prop_assert_eq!(data.displacement, m);
        }

        #[test]
        fn mutated_fragments_never_panic(
            text in ".{0,200}",
            flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        ) {
            let mut bytes = fragment(&text, Some(1)).into_bytes();
            for (i, b) in flips {
                let at = i.index(bytes.len());
                bytes[at] = b;
            }
            let mutated = String::from_utf8_lossy(&bytes).into_owned();
            let _ = parse_fragment(&mutated);
        }
    }
}
