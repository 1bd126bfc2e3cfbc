//! The mutation engine: a seeded PRNG ([`Rng`], SplitMix64) and [`Mutator`], which turns a
//! corpus entry into a new input by one to a few stacked mutations.
//!
//! The mutations: bit flips, random bytes, byte insert, delete and duplicate, chunk splice
//! and crossover between corpus entries, numbers replaced by interesting values (text:
//! `0`, `-0`, `1e308`, `NaN`, `inf`, `1e-320`, `4294967295`, a 400-digit number, ...;
//! binary: the same values as little-endian `f64` and `u32` fields), tokens of the target's
//! dictionary inserted or swapped in (binary: as a whole length-prefixed string field), lines duplicated (up to a thousand times: huge
//! tables), deleted and swapped, truncation.
//!
//! What must hold: the same seed, corpus and dictionary give the same sequence of inputs
//! (the short runs of the tests are deterministic); no input grows beyond
//! [`Mutator::max_len`].

/// SplitMix64: small, fast, and the same stream for a seed on every machine.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// True with probability `1 / n`.
    pub fn one_in(&mut self, n: usize) -> bool {
        self.below(n) == 0
    }

    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Numbers that break parsers written as text: zeros, the ends of f64, subnormals,
/// non-finite spellings, the edges of 32- and 64-bit integers, and a number too long for
/// any type.
pub const INTERESTING_TEXT: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "1",
    "-1",
    "2",
    "1e308",
    "-1e308",
    "1e309",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "infinity",
    "1e-320",
    "4.9e-324",
    "1e-9",
    "1e-300",
    "1e9",
    "1e12",
    "65536",
    "4294967295",
    "4294967296",
    "2147483647",
    "2147483648",
    "-2147483648",
    "-2147483649",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775808",
    "0x10",
    "1_000",
    "+1",
    ".5",
    "5.",
    "1e",
    "--1",
    "",
];

/// The same values for binary fields: `f64` as little-endian bits.
pub const INTERESTING_F64: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e308,
    -1e308,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e-320,
    f64::MIN_POSITIVE,
    f64::EPSILON,
    1e-9,
    1e-6,
    1e9,
    4294967295.0,
    2147483648.0,
];

/// `u32` fields: lengths, counts, indices, booleans.
pub const INTERESTING_U32: &[u32] = &[
    0,
    1,
    2,
    3,
    255,
    256,
    1000,
    65535,
    65536,
    1_000_000,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_fffe,
    0xffff_ffff,
];

/// Turns corpus entries into new inputs.
pub struct Mutator<'a> {
    pub rng: Rng,
    /// Tokens of the target's format (keys, headers, element names).
    pub dictionary: &'a [&'a str],
    /// Binary format: fields rather than lines and numbers in text.
    pub binary: bool,
    /// No input is longer than this.
    pub max_len: usize,
}

impl<'a> Mutator<'a> {
    pub fn new(seed: u64, dictionary: &'a [&'a str], binary: bool, max_len: usize) -> Self {
        Self {
            rng: Rng::new(seed),
            dictionary,
            binary,
            max_len,
        }
    }

    /// A new input from `corpus[index]` (and, for splices, another entry).
    pub fn mutate(&mut self, corpus: &[Vec<u8>], index: usize) -> Vec<u8> {
        let mut data = corpus[index].clone();
        let stacked = 1 + self.rng.below(4);
        for _ in 0..stacked {
            self.mutate_once(&mut data, corpus);
        }
        data.truncate(self.max_len);
        data
    }

    fn mutate_once(&mut self, data: &mut Vec<u8>, corpus: &[Vec<u8>]) {
        // Text formats get the line and number mutations more often, binary ones the field
        // overwrites; every mutation stays possible for both.
        let choice = self.rng.below(if self.binary { 18 } else { 20 });
        match (self.binary, choice) {
            (_, 0) => self.flip_bit(data),
            (_, 1) => self.random_byte(data),
            (_, 2) => self.insert_bytes(data),
            (_, 3) => self.delete_range(data),
            (_, 4) => self.duplicate_range(data),
            (_, 5) => self.splice(data, corpus),
            (_, 6) => self.crossover(data, corpus),
            (_, 7) => self.truncate(data),
            (_, 8) => self.insert_token(data),
            (true, 9..=11) => self.overwrite_f64(data),
            (true, 12..=13) => self.overwrite_u32(data),
            (true, 14) => self.add_to_byte(data),
            (true, 15) => self.replace_string_field(data),
            (true, _) => self.overwrite_f64(data),
            (false, 9..=11) => self.replace_number(data),
            (false, 12) => self.replace_token(data),
            (false, 13) => self.insert_token(data),
            (false, 14..=15) => self.duplicate_line(data),
            (false, 16) => self.delete_line(data),
            (false, 17) => self.swap_lines(data),
            (false, _) => self.replace_number(data),
        }
    }

    fn position(&mut self, data: &[u8]) -> usize {
        self.rng.below(data.len() + 1)
    }

    fn flip_bit(&mut self, data: &mut [u8]) {
        if !data.is_empty() {
            let i = self.rng.below(data.len());
            data[i] ^= 1 << self.rng.below(8);
        }
    }

    fn random_byte(&mut self, data: &mut [u8]) {
        if !data.is_empty() {
            let i = self.rng.below(data.len());
            data[i] = self.rng.next_u64() as u8;
        }
    }

    fn add_to_byte(&mut self, data: &mut [u8]) {
        if !data.is_empty() {
            let i = self.rng.below(data.len());
            let delta = 1 + self.rng.below(16) as u8;
            data[i] = if self.rng.one_in(2) {
                data[i].wrapping_add(delta)
            } else {
                data[i].wrapping_sub(delta)
            };
        }
    }

    fn insert_bytes(&mut self, data: &mut Vec<u8>) {
        let at = self.position(data);
        let n = 1 + self.rng.below(8);
        let bytes: Vec<u8> = (0..n).map(|_| self.rng.next_u64() as u8).collect();
        data.splice(at..at, bytes);
    }

    fn range(&mut self, data: &[u8]) -> (usize, usize) {
        let start = self.rng.below(data.len().max(1));
        let longest = (data.len() - start.min(data.len())).max(1);
        // Mostly short ranges, sometimes long ones.
        let len = if self.rng.one_in(4) {
            1 + self.rng.below(longest)
        } else {
            1 + self.rng.below(longest.min(16))
        };
        (start.min(data.len()), (start + len).min(data.len()))
    }

    fn delete_range(&mut self, data: &mut Vec<u8>) {
        let (start, end) = self.range(data);
        data.drain(start..end);
    }

    fn duplicate_range(&mut self, data: &mut Vec<u8>) {
        let (start, end) = self.range(data);
        let chunk = data[start..end].to_vec();
        let at = self.position(data);
        data.splice(at..at, chunk);
    }

    fn splice(&mut self, data: &mut Vec<u8>, corpus: &[Vec<u8>]) {
        let other = self.rng.pick(corpus);
        let (start, end) = self.range(other);
        let chunk = other[start..end].to_vec();
        let at = self.position(data);
        if self.rng.one_in(2) {
            data.splice(at..at, chunk);
        } else {
            let to = (at + chunk.len()).min(data.len());
            data.splice(at..to, chunk);
        }
    }

    fn crossover(&mut self, data: &mut Vec<u8>, corpus: &[Vec<u8>]) {
        let other = self.rng.pick(corpus);
        let cut = self.position(data);
        let from = self.rng.below(other.len() + 1);
        data.truncate(cut);
        data.extend_from_slice(&other[from..]);
    }

    fn truncate(&mut self, data: &mut Vec<u8>) {
        let at = self.position(data);
        data.truncate(at);
    }

    fn token(&mut self) -> Vec<u8> {
        if self.dictionary.is_empty() || self.rng.one_in(4) {
            self.rng.pick(INTERESTING_TEXT).as_bytes().to_vec()
        } else {
            self.rng.pick(self.dictionary).as_bytes().to_vec()
        }
    }

    fn insert_token(&mut self, data: &mut Vec<u8>) {
        let token = self.token();
        let at = if !self.binary && self.rng.one_in(2) {
            // At a line start, where keys and headers begin.
            let starts = line_starts(data);
            *self.rng.pick(&starts)
        } else {
            self.position(data)
        };
        data.splice(at..at, token);
    }

    /// One occurrence of a dictionary token replaced by another token.
    fn replace_token(&mut self, data: &mut Vec<u8>) {
        if self.dictionary.is_empty() {
            return self.insert_token(data);
        }
        let wanted = self.rng.pick(self.dictionary).as_bytes();
        let hits: Vec<usize> = find_all(data, wanted);
        if hits.is_empty() {
            return self.insert_token(data);
        }
        let at = *self.rng.pick(&hits);
        let token = self.token();
        data.splice(at..at + wanted.len(), token);
    }

    /// One number of the text (digits with sign, point and exponent) replaced by an
    /// interesting value.
    fn replace_number(&mut self, data: &mut Vec<u8>) {
        let numbers = number_spans(data);
        let replacement: Vec<u8> = if self.rng.one_in(16) {
            // A number no type holds.
            vec![b'9'; 400]
        } else {
            self.rng.pick(INTERESTING_TEXT).as_bytes().to_vec()
        };
        if numbers.is_empty() {
            let at = self.position(data);
            data.splice(at..at, replacement);
            return;
        }
        let (start, end) = *self.rng.pick(&numbers);
        data.splice(start..end, replacement);
    }

    fn duplicate_line(&mut self, data: &mut Vec<u8>) {
        let lines = line_spans(data);
        if lines.is_empty() {
            return;
        }
        let (start, end) = *self.rng.pick(&lines);
        let mut line = data[start..end].to_vec();
        if line.last() != Some(&b'\n') {
            line.push(b'\n');
        }
        let copies = match self.rng.below(4) {
            0 => 1000,
            1 => 1 + self.rng.below(100),
            _ => 1,
        };
        let room = self.max_len.saturating_sub(data.len()) / line.len().max(1);
        let copies = copies.min(room);
        let repeated = line.repeat(copies);
        data.splice(end..end, repeated);
    }

    fn delete_line(&mut self, data: &mut Vec<u8>) {
        let lines = line_spans(data);
        if !lines.is_empty() {
            let (start, end) = *self.rng.pick(&lines);
            data.drain(start..end);
        }
    }

    fn swap_lines(&mut self, data: &mut Vec<u8>) {
        let lines = line_spans(data);
        if lines.len() < 2 {
            return;
        }
        let a = self.rng.below(lines.len());
        let b = self.rng.below(lines.len());
        let (first, second) = (lines[a.min(b)], lines[a.max(b)]);
        if first == second {
            return;
        }
        let mut out = Vec::with_capacity(data.len());
        out.extend_from_slice(&data[..first.0]);
        out.extend_from_slice(&data[second.0..second.1]);
        out.extend_from_slice(&data[first.1..second.0]);
        out.extend_from_slice(&data[first.0..first.1]);
        out.extend_from_slice(&data[second.1..]);
        *data = out;
    }

    /// A length-prefixed string field (a little-endian `u32` length, then that many bytes
    /// of printable text) replaced by a token with its length rewritten, so that a path
    /// or name field gets a new value the reader takes as a whole.
    fn replace_string_field(&mut self, data: &mut Vec<u8>) {
        let fields = string_fields(data);
        if fields.is_empty() {
            return self.overwrite_u32(data);
        }
        let (at, len) = *self.rng.pick(&fields);
        let token = self.token();
        let mut field = (token.len() as u32).to_le_bytes().to_vec();
        field.extend_from_slice(&token);
        data.splice(at..at + 4 + len, field);
    }

    fn field_offset(&mut self, data: &[u8], width: usize) -> Option<usize> {
        if data.len() < width {
            return None;
        }
        let slots = data.len() - width + 1;
        // Fields are usually aligned to their width from the start of the payload.
        Some(if self.rng.one_in(2) {
            (self.rng.below(slots) / width) * width
        } else {
            self.rng.below(slots)
        })
    }

    fn overwrite_f64(&mut self, data: &mut [u8]) {
        if let Some(at) = self.field_offset(data, 8) {
            let value = *self.rng.pick(INTERESTING_F64);
            data[at..at + 8].copy_from_slice(&value.to_le_bytes());
        }
    }

    fn overwrite_u32(&mut self, data: &mut [u8]) {
        if let Some(at) = self.field_offset(data, 4) {
            let value = *self.rng.pick(INTERESTING_U32);
            data[at..at + 4].copy_from_slice(&value.to_le_bytes());
        }
    }
}

fn find_all(data: &[u8], needle: &[u8]) -> Vec<usize> {
    if needle.is_empty() || needle.len() > data.len() {
        return Vec::new();
    }
    (0..=data.len() - needle.len())
        .filter(|&i| &data[i..i + needle.len()] == needle)
        .collect()
}

fn line_starts(data: &[u8]) -> Vec<usize> {
    let mut starts = vec![0];
    starts.extend(
        data.iter()
            .enumerate()
            .filter(|(_, &b)| b == b'\n')
            .map(|(i, _)| i + 1),
    );
    starts
}

/// `(start, end)` of each line, the newline included.
fn line_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = 0;
    for (i, &b) in data.iter().enumerate() {
        if b == b'\n' {
            spans.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < data.len() {
        spans.push((start, data.len()));
    }
    spans
}

/// `(offset, length)` of each length-prefixed string in binary data: a little-endian `u32`
/// from 1 to 4096 followed by that many printable ASCII bytes.
fn string_fields(data: &[u8]) -> Vec<(usize, usize)> {
    let mut fields = Vec::new();
    for at in 0..data.len().saturating_sub(4) {
        let len = u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]]) as usize;
        if (1..=4096).contains(&len)
            && at + 4 + len <= data.len()
            && data[at + 4..at + 4 + len]
                .iter()
                .all(|b| (0x20..0x7f).contains(b))
        {
            fields.push((at, len));
        }
    }
    fields
}

/// `(start, end)` of each number written in the text: an optional sign, digits with an
/// optional point and exponent.
fn number_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < data.len() {
        if data[i].is_ascii_digit() {
            let mut start = i;
            if start > 0 && (data[start - 1] == b'-' || data[start - 1] == b'+') {
                start -= 1;
            }
            let mut end = i;
            while end < data.len()
                && (data[end].is_ascii_digit()
                    || data[end] == b'.'
                    || ((data[end] == b'e' || data[end] == b'E')
                        && end + 1 < data.len()
                        && (data[end + 1].is_ascii_digit()
                            || data[end + 1] == b'-'
                            || data[end + 1] == b'+'))
                    || ((data[end] == b'-' || data[end] == b'+')
                        && (data[end - 1] == b'e' || data[end - 1] == b'E')))
            {
                end += 1;
            }
            spans.push((start, end));
            i = end;
        } else {
            i += 1;
        }
    }
    spans
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_found_with_sign_and_exponent() {
        let text = b"a = -1.5e-3, b = 7\nx2";
        let spans = number_spans(text);
        let found: Vec<&[u8]> = spans.iter().map(|&(s, e)| &text[s..e]).collect();
        assert_eq!(found, [&b"-1.5e-3"[..], b"7", b"2"]);
    }

    #[test]
    fn the_same_seed_gives_the_same_inputs_and_lengths_stay_bounded() {
        let corpus = vec![b"time,u\n0,1\n1,2\n".to_vec(), b"[a]\nb = 1\n".to_vec()];
        let run = |seed| {
            let mut m = Mutator::new(seed, &["time", "u"], false, 4096);
            (0..200)
                .map(|i| m.mutate(&corpus, i % corpus.len()))
                .collect::<Vec<_>>()
        };
        let first = run(7);
        assert_eq!(first, run(7));
        assert_ne!(first, run(8));
        assert!(first.iter().all(|input| input.len() <= 4096));
        // The mutations do change the inputs.
        assert!(first.iter().filter(|input| !corpus.contains(input)).count() > 150);
    }

    #[test]
    fn string_fields_are_found_and_replaced_with_their_length() {
        let mut data = vec![9u8, 9];
        data.extend_from_slice(&5u32.to_le_bytes());
        data.extend_from_slice(b"a.csv");
        data.extend_from_slice(&[0, 0, 0, 0, 0xff]);
        assert_eq!(string_fields(&data), [(2, 5)]);
        let mut m = Mutator::new(1, &["/dev/zero"], true, 1 << 20);
        let mut replaced = false;
        for _ in 0..50 {
            let mut copy = data.clone();
            m.replace_string_field(&mut copy);
            let len = u32::from_le_bytes([copy[2], copy[3], copy[4], copy[5]]) as usize;
            assert_eq!(
                &copy[6 + len..],
                &[0, 0, 0, 0, 0xff],
                "the field's length is its own"
            );
            replaced |= &copy[6..6 + len] == b"/dev/zero";
        }
        assert!(replaced, "the dictionary token is written with its length");
    }

    #[test]
    fn swapped_lines_keep_every_byte() {
        let mut m = Mutator::new(3, &[], false, 1 << 20);
        for _ in 0..100 {
            let mut data = b"one\ntwo\nthree\nfour".to_vec();
            m.swap_lines(&mut data);
            let mut sorted = data.clone();
            sorted.sort_unstable();
            let mut expected = b"one\ntwo\nthree\nfour".to_vec();
            expected.sort_unstable();
            assert_eq!(sorted, expected, "{}", String::from_utf8_lossy(&data));
        }
    }
}
