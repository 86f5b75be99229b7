//! A small streaming base64 encoder (RFC 4648, standard alphabet, padded),
//! as used by VTK XML `format="binary"` data arrays.

use std::io::{self, Write};

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Encodes bytes as base64 into an underlying writer, in one continuous
/// stream: several [`push`](Base64Writer::push) calls produce the same text as
/// one call with the concatenated bytes.
pub(crate) struct Base64Writer<'w, W: Write> {
    out: &'w mut W,
    pending: [u8; 3],
    n_pending: usize,
    buf: Vec<u8>,
}

impl<'w, W: Write> Base64Writer<'w, W> {
    /// Starts a new base64 stream on `out`.
    pub(crate) fn new(out: &'w mut W) -> Self {
        Base64Writer {
            out,
            pending: [0; 3],
            n_pending: 0,
            buf: Vec::with_capacity(4096),
        }
    }

    fn encode_group(buf: &mut Vec<u8>, g: [u8; 3]) {
        let n = (u32::from(g[0]) << 16) | (u32::from(g[1]) << 8) | u32::from(g[2]);
        buf.extend_from_slice(&[
            ALPHABET[(n >> 18) as usize & 63],
            ALPHABET[(n >> 12) as usize & 63],
            ALPHABET[(n >> 6) as usize & 63],
            ALPHABET[n as usize & 63],
        ]);
    }

    /// Appends bytes to the stream.
    pub(crate) fn push(&mut self, mut bytes: &[u8]) -> io::Result<()> {
        // Complete a partial group left over from the previous call.
        while self.n_pending > 0 && self.n_pending < 3 && !bytes.is_empty() {
            self.pending[self.n_pending] = bytes[0];
            self.n_pending += 1;
            bytes = &bytes[1..];
        }
        if self.n_pending == 3 {
            Self::encode_group(&mut self.buf, self.pending);
            self.n_pending = 0;
        }
        let mut chunks = bytes.chunks_exact(3);
        for c in &mut chunks {
            Self::encode_group(&mut self.buf, [c[0], c[1], c[2]]);
            if self.buf.len() >= 4096 {
                self.out.write_all(&self.buf)?;
                self.buf.clear();
            }
        }
        for &b in chunks.remainder() {
            self.pending[self.n_pending] = b;
            self.n_pending += 1;
        }
        Ok(())
    }

    /// Writes the last (padded) group and flushes the internal buffer.
    pub(crate) fn finish(mut self) -> io::Result<()> {
        match self.n_pending {
            0 => {}
            n => {
                let mut g = [0u8; 3];
                g[..n].copy_from_slice(&self.pending[..n]);
                Self::encode_group(&mut self.buf, g);
                let len = self.buf.len();
                // 1 byte -> 2 chars + "==", 2 bytes -> 3 chars + "=".
                for c in &mut self.buf[len - (3 - n)..] {
                    *c = b'=';
                }
            }
        }
        self.out.write_all(&self.buf)
    }
}

/// Encodes `bytes` as a base64 string.
#[cfg(test)]
pub(crate) fn encode(bytes: &[u8]) -> String {
    let mut out = Vec::new();
    let mut w = Base64Writer::new(&mut out);
    w.push(bytes).unwrap();
    w.finish().unwrap();
    String::from_utf8(out).unwrap()
}

/// Decodes a padded base64 string (test helper); `None` on malformed input.
#[cfg(test)]
pub(crate) fn decode(text: &str) -> Option<Vec<u8>> {
    let text = text.trim().as_bytes();
    if text.len() % 4 != 0 {
        return None;
    }
    let val = |c: u8| ALPHABET.iter().position(|&a| a == c).map(|p| p as u32);
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    for (i, q) in text.chunks_exact(4).enumerate() {
        let last = i == text.len() / 4 - 1;
        let pad = q.iter().rev().take_while(|&&c| c == b'=').count();
        if pad > 2 || (pad > 0 && !last) {
            return None;
        }
        let mut n = 0u32;
        for &c in &q[..4 - pad] {
            n = (n << 6) | val(c)?;
        }
        n <<= 6 * pad as u32;
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rfc4648_vectors() {
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (plain, coded) in cases {
            assert_eq!(encode(plain.as_bytes()), coded);
            assert_eq!(decode(coded).unwrap(), plain.as_bytes());
        }
    }

    #[test]
    fn streaming_equals_one_shot() {
        let data: Vec<u8> = (0..10_000u32).map(|i| (i * 7 + i / 13) as u8).collect();
        let one = encode(&data);
        for split in [1usize, 2, 5, 7, 4096, 9999] {
            let mut out = Vec::new();
            let mut w = Base64Writer::new(&mut out);
            for c in data.chunks(split) {
                w.push(c).unwrap();
            }
            w.finish().unwrap();
            assert_eq!(String::from_utf8(out).unwrap(), one, "split {split}");
        }
        assert_eq!(decode(&one).unwrap(), data);
    }
}
