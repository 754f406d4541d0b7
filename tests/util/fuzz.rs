//! Fuzzing helpers: inputs made by editing a valid seed (a shipped or
//! generated file) a few times, since random bytes alone rarely get past a
//! parser's first line; a panic caught as a value; the corpus of inputs that
//! once failed (tests/data/fuzz/<reader>/), replayed by every run; and where
//! a failing input is left.
//!
//! The case count is proptest's (256, or `PROPTEST_CASES`): the suite runs
//! a quick pass, and
//!
//! ```text
//! ulimit -v 4000000; PROPTEST_CASES=20000 cargo test --release --test integration fuzz_
//! ```
//!
//! a long one. A case that asks for all the memory there is cannot be caught
//! as a panic: the memory limit makes it abort ("memory allocation failed")
//! rather than wait for the system to kill a process, and the readers of
//! files leave each case's file in their scratch folder until the next case.

use proptest::prelude::*;
use proptest::sample::Index;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// What a reader's inputs are edited with.
pub struct Dictionary {
    /// Inserted and written over: the reader's syntax and keywords.
    pub words: Vec<Vec<u8>>,
    /// Written in place of numbers: values the checks must take or refuse.
    pub values: Vec<Vec<u8>>,
}

/// One edit of an input's bytes.
#[derive(Debug, Clone)]
pub enum Edit {
    /// Replace the number (a run of digits, signs, points and exponents)
    /// at or after `at` with a dictionary value: most checks are on values.
    ReplaceNumber { at: Index, value: Index },
    /// Remove the line holding `at` (a key, a row, a facet).
    DeleteLine { at: Index },
    /// Repeat the `lines` lines from the one holding `at` (keys, rows, facets).
    DuplicateLines { at: Index, lines: usize },
    /// Remove `len` bytes.
    Delete { at: Index, len: usize },
    /// Insert a word.
    Insert { at: Index, word: Token },
    /// Write a word over the bytes there (binary fields, keywords).
    Overwrite { at: Index, word: Token },
    /// Repeat `len` bytes.
    Duplicate { at: Index, len: usize },
    /// Cut the input there.
    Truncate { at: Index },
}

/// A dictionary entry, or random bytes.
#[derive(Debug, Clone)]
pub enum Token {
    Entry(Index),
    Bytes(Vec<u8>),
}

impl Token {
    fn bytes<'a>(&'a self, entries: &'a [Vec<u8>]) -> &'a [u8] {
        match self {
            Token::Entry(k) => &entries[k.index(entries.len())],
            Token::Bytes(b) => b,
        }
    }
}

fn token() -> impl Strategy<Value = Token> {
    // Mostly dictionary entries: they are what a reader looks for.
    prop_oneof![
        4 => any::<Index>().prop_map(Token::Entry),
        1 => prop::collection::vec(any::<u8>(), 1..8).prop_map(Token::Bytes),
    ]
}

/// Edits of values and whole lines, which mostly keep the syntax and so
/// reach the checks behind the parser, and byte edits, which break it,
/// `syntax` times as often as each of the first three together weigh
/// (16 : 4 : 2).
fn edit(syntax: u32) -> impl Strategy<Value = Edit> {
    let at = any::<Index>();
    prop_oneof![
        16 => (at.clone(), any::<Index>()).prop_map(|(at, value)| Edit::ReplaceNumber { at, value }),
        4 => at.clone().prop_map(|at| Edit::DeleteLine { at }),
        2 => (at.clone(), 1usize..4).prop_map(|(at, lines)| Edit::DuplicateLines { at, lines }),
        syntax => (at.clone(), 1usize..64).prop_map(|(at, len)| Edit::Delete { at, len }),
        syntax => (at.clone(), token()).prop_map(|(at, word)| Edit::Insert { at, word }),
        syntax => (at.clone(), token()).prop_map(|(at, word)| Edit::Overwrite { at, word }),
        syntax => (at.clone(), 1usize..256).prop_map(|(at, len)| Edit::Duplicate { at, len }),
        syntax => at.prop_map(|at| Edit::Truncate { at }),
    ]
}

/// `count` edits, byte edits weighing `syntax` each (see [`edit`]): few
/// enough that most of the seed stays valid and the reader goes deep,
/// enough that several problems meet.
pub fn edits(syntax: u32, count: std::ops::Range<usize>) -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec(edit(syntax), count)
}

fn is_number_byte(b: u8) -> bool {
    b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E')
}

/// The first number at or after byte `from` that stands as a value: a run
/// of number bytes between separators (spaces, line ends, `=`, `,`,
/// brackets), not the digits inside a name such as `stone_004`, whose
/// replacement would only break the syntax.
fn number_from(bytes: &[u8], from: usize) -> Option<(usize, usize)> {
    let before = |b: u8| matches!(b, b' ' | b'\t' | b'\n' | b'\r' | b'=' | b',' | b'[' | b'{' | b'(');
    let after = |b: u8| matches!(b, b' ' | b'\t' | b'\n' | b'\r' | b',' | b']' | b'}' | b')' | b'#');
    let mut k = from;
    while let Some(digit) = (k..bytes.len()).find(|&i| bytes[i].is_ascii_digit()) {
        let start = (0..digit).rev().take_while(|&i| is_number_byte(bytes[i])).last().unwrap_or(digit);
        let end = (digit..bytes.len()).find(|&i| !is_number_byte(bytes[i])).unwrap_or(bytes.len());
        let stands = (start == 0 || before(bytes[start - 1])) && (end == bytes.len() || after(bytes[end]));
        if stands {
            return Some((start, end));
        }
        k = end;
    }
    None
}

/// The line around byte `k`: its start, and the end past its newline.
fn line_at(bytes: &[u8], k: usize) -> (usize, usize) {
    let start = bytes[..k].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let end = bytes[k..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| k + i + 1);
    (start, end)
}

/// `seed` with `edits` applied in turn.
pub fn apply(seed: &[u8], edits: &[Edit], dictionary: &Dictionary) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    for edit in edits {
        // Positions index the input as it is now, end included.
        let at = |k: &Index, bytes: &Vec<u8>| k.index(bytes.len() + 1);
        match edit {
            Edit::ReplaceNumber { at: k, value } => {
                let Some((start, end)) = number_from(&bytes, at(k, &bytes)) else { continue };
                let value = &dictionary.values[value.index(dictionary.values.len())];
                bytes.splice(start..end, value.iter().copied());
            }
            Edit::DeleteLine { at: k } => {
                let (start, end) = line_at(&bytes, at(k, &bytes).min(bytes.len()));
                bytes.drain(start..end);
            }
            Edit::DuplicateLines { at: k, lines } => {
                let (start, mut end) = line_at(&bytes, at(k, &bytes).min(bytes.len()));
                for _ in 1..*lines {
                    end = line_at(&bytes, end).1;
                }
                let copy = bytes[start..end].to_vec();
                bytes.splice(end..end, copy);
            }
            Edit::Delete { at: k, len } => {
                let start = at(k, &bytes);
                bytes.drain(start..(start + len).min(bytes.len()));
            }
            Edit::Insert { at: k, word } => {
                let start = at(k, &bytes);
                bytes.splice(start..start, word.bytes(&dictionary.words).iter().copied());
            }
            Edit::Overwrite { at: k, word } => {
                let start = at(k, &bytes);
                let word = word.bytes(&dictionary.words);
                bytes.splice(start..(start + word.len()).min(bytes.len()), word.iter().copied());
            }
            Edit::Duplicate { at: k, len } => {
                let start = at(k, &bytes).min(bytes.len());
                let copy = bytes[start..(start + len).min(bytes.len())].to_vec();
                bytes.splice(start..start, copy);
            }
            Edit::Truncate { at: k } => {
                let end = at(k, &bytes);
                bytes.truncate(end);
            }
        }
    }
    bytes
}

/// Dictionary words as bytes.
pub fn words(words: &[&str]) -> Vec<Vec<u8>> {
    words.iter().map(|w| w.as_bytes().to_vec()).collect()
}

/// What a call did: its value, or the message of the panic it raised.
pub fn no_panic<T>(call: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(call)).map_err(|payload| {
        payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "a panic without a message".to_string())
    })
}

/// The files of the crash corpus for one reader, sorted.
pub fn corpus(reader: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz").join(reader);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|entry| entry.expect("a corpus entry").path())
        .collect();
    files.sort();
    files
}

/// Writes an input that panicked where it can be copied into the corpus,
/// under the build's scratch space; proptest's last failure is its smallest,
/// so the file left is the shrunk input.
pub fn keep_crash(reader: &str, name: &str, bytes: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz_crashes").join(reader);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("creating {}: {e}", dir.display()));
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
    path
}
