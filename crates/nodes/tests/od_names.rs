//! No raw object-dictionary index outside the table of named entries
//! (mrr_canopen::od::entries): the nodes, the CLI and the rest of the
//! canopen crate name CiA 301 and CiA 402 objects, never their numbers.
//!
//! A raw index is a hex literal of four digits from 0x1000 to 0xFFFF (the
//! communication, manufacturer and profile areas), or of eight whose upper
//! four are one (a PDO mapping entry, `0x6040_0010`), in code or comment
//! alike. Integration tests are not scanned: they state the wire values as
//! the independent truth the code is checked against.

use std::path::{Path, PathBuf};

/// Literals that look like indices and are not, by file: (file ending,
/// literal, what it is).
const NOT_INDICES: [(&str, &str, &str); 2] = [
    ("canopen/src/frame.rs", "0x4599", "the CRC-15 polynomial"),
    ("canopen/src/frame.rs", "0x7FFF", "the 15-bit CRC mask"),
];

/// Every raw index in `text`: (line, literal).
fn raw_indices(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let b = line.as_bytes();
        let mut i = 0;
        while i + 1 < b.len() {
            let starts = b[i] == b'0'
                && (b[i + 1] == b'x' || b[i + 1] == b'X')
                && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
            if !starts {
                i += 1;
                continue;
            }
            let mut j = i + 2;
            while j < b.len() && (b[j].is_ascii_hexdigit() || b[j] == b'_') {
                j += 1;
            }
            let lit = &line[i..j];
            let digits: String = lit[2..].chars().filter(|c| *c != '_').collect();
            let index = match digits.len() {
                4 | 8 => u32::from_str_radix(&digits[..4], 16).ok(),
                _ => None,
            };
            if index.is_some_and(|v| v >= 0x1000) {
                found.push((n + 1, lit.trim_end_matches('_').to_string()));
            }
            i = j;
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_scanner_finds_indices_in_every_spelling_and_nothing_else() {
    let hits = |s: &str| -> Vec<String> { raw_indices(s).into_iter().map(|(_, l)| l).collect() };
    assert_eq!(hits("od.get(0x6040, 0)"), ["0x6040"]);
    assert_eq!(
        hits("let m = 0x6040_0010; // 0x1a00"),
        ["0x6040_0010", "0x1a00"]
    );
    assert_eq!(hits("[0x1017u16, 0x60e4_u16]"), ["0x1017", "0x60e4"]);
    assert_eq!(hits("0x60400010"), ["0x60400010"]);
    // COB-IDs, bytes, abort codes and masks are not indices.
    assert!(hits("cob 0x180 + n, 0x7F, 0x0602_0000, 0x0FFF, x0x6040, 20x6040").is_empty());
}

#[test]
fn no_raw_object_index_outside_the_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap();
    let mut files = Vec::new();
    for dir in [
        "crates/nodes/src",
        "crates/nodes/benches",
        "crates/canopen/src",
        "src",
    ] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(
        files.len() > 20,
        "scanned {} files under {root:?}",
        files.len()
    );
    let table = Path::new("canopen/src/od/entries.rs");
    let mut bad = Vec::new();
    for f in &files {
        if f.ends_with(table) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for (line, lit) in raw_indices(&text) {
            let allowed = NOT_INDICES
                .iter()
                .any(|(end, l, _)| f.ends_with(end) && lit.eq_ignore_ascii_case(l));
            if !allowed {
                bad.push(format!("{}:{line}: {lit}", f.display()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "raw object indices outside mrr_canopen::od::entries (name the entry instead):\n{}",
        bad.join("\n")
    );
}
