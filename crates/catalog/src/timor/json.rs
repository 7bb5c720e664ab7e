//! A small JSON reader that keeps every value's line and column, and reads
//! what Python's `json` module writes: bare `Infinity`, `-Infinity` and
//! `NaN` as numbers (Timor's module databases hold `"peakTorque": Infinity`).
//! serde_json forgets positions and refuses those tokens, hence this.

/// A JSON value with where it starts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Value {
    pub line: usize,
    pub column: usize,
    pub kind: Kind,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Kind {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Value>),
    /// Members in file order (duplicates kept; the reader refuses them).
    Object(Vec<(String, Value)>),
}

impl Kind {
    /// What a message calls this kind of value.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Null => "null",
            Kind::Bool(_) => "a boolean",
            Kind::Number(_) => "a number",
            Kind::String(_) => "a string",
            Kind::Array(_) => "an array",
            Kind::Object(_) => "an object",
        }
    }
}

/// A syntax error: message, line, column.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SyntaxError {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// How deep arrays and objects may nest: far beyond any module database,
/// and well inside the stack.
const MAX_DEPTH: usize = 128;

struct Parser<'a> {
    bytes: &'a [u8],
    at: usize,
    line: usize,
    column: usize,
}

/// Parse one JSON document.
pub(crate) fn parse(text: &str) -> Result<Value, SyntaxError> {
    let mut p = Parser {
        bytes: text.as_bytes(),
        at: 0,
        line: 1,
        column: 1,
    };
    let v = p.value(0)?;
    p.space();
    if p.at < p.bytes.len() {
        return Err(p.error("text after the end of the document"));
    }
    Ok(v)
}

impl Parser<'_> {
    fn error(&self, message: &str) -> SyntaxError {
        SyntaxError {
            line: self.line,
            column: self.column,
            message: message.to_owned(),
        }
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.at).copied()
    }

    fn bump(&mut self) -> Option<u8> {
        let b = self.peek()?;
        self.at += 1;
        if b == b'\n' {
            self.line += 1;
            self.column = 1;
        } else if b & 0xC0 != 0x80 {
            // Count characters, not UTF-8 continuation bytes.
            self.column += 1;
        }
        Some(b)
    }

    fn space(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.bump();
        }
    }

    fn word(&mut self, w: &str) -> bool {
        if self.bytes[self.at..].starts_with(w.as_bytes()) {
            for _ in 0..w.len() {
                self.bump();
            }
            true
        } else {
            false
        }
    }

    fn value(&mut self, depth: usize) -> Result<Value, SyntaxError> {
        self.space();
        let (line, column) = (self.line, self.column);
        let at = |kind| Value { line, column, kind };
        if depth > MAX_DEPTH {
            return Err(self.error("arrays and objects nest too deep"));
        }
        match self.peek() {
            None => Err(self.error("unexpected end of the document")),
            Some(b'{') => {
                self.bump();
                let mut members = Vec::new();
                self.space();
                if self.peek() == Some(b'}') {
                    self.bump();
                    return Ok(at(Kind::Object(members)));
                }
                loop {
                    self.space();
                    if self.peek() != Some(b'"') {
                        return Err(self.error("expected a member name in double quotes"));
                    }
                    let key = self.string()?;
                    self.space();
                    if self.bump() != Some(b':') {
                        return Err(self.error("expected `:` after a member name"));
                    }
                    let v = self.value(depth + 1)?;
                    members.push((key, v));
                    self.space();
                    match self.bump() {
                        Some(b',') => continue,
                        Some(b'}') => return Ok(at(Kind::Object(members))),
                        _ => return Err(self.error("expected `,` or `}` in an object")),
                    }
                }
            }
            Some(b'[') => {
                self.bump();
                let mut items = Vec::new();
                self.space();
                if self.peek() == Some(b']') {
                    self.bump();
                    return Ok(at(Kind::Array(items)));
                }
                loop {
                    items.push(self.value(depth + 1)?);
                    self.space();
                    match self.bump() {
                        Some(b',') => continue,
                        Some(b']') => return Ok(at(Kind::Array(items))),
                        _ => return Err(self.error("expected `,` or `]` in an array")),
                    }
                }
            }
            Some(b'"') => Ok(at(Kind::String(self.string()?))),
            Some(b't') if self.word("true") => Ok(at(Kind::Bool(true))),
            Some(b'f') if self.word("false") => Ok(at(Kind::Bool(false))),
            Some(b'n') if self.word("null") => Ok(at(Kind::Null)),
            Some(b'N') if self.word("NaN") => Ok(at(Kind::Number(f64::NAN))),
            Some(b'I') if self.word("Infinity") => Ok(at(Kind::Number(f64::INFINITY))),
            Some(b'-') if self.word("-Infinity") => Ok(at(Kind::Number(f64::NEG_INFINITY))),
            Some(b'-' | b'0'..=b'9') => Ok(at(Kind::Number(self.number()?))),
            Some(_) => Err(self.error("expected a JSON value")),
        }
    }

    fn number(&mut self) -> Result<f64, SyntaxError> {
        let start = self.at;
        if self.peek() == Some(b'-') {
            self.bump();
        }
        let digits = |p: &mut Self| {
            let s = p.at;
            while matches!(p.peek(), Some(b'0'..=b'9')) {
                p.bump();
            }
            p.at > s
        };
        if !digits(self) {
            return Err(self.error("expected digits in a number"));
        }
        if self.peek() == Some(b'.') {
            self.bump();
            if !digits(self) {
                return Err(self.error("expected digits after `.` in a number"));
            }
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            self.bump();
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.bump();
            }
            if !digits(self) {
                return Err(self.error("expected digits in a number's exponent"));
            }
        }
        let text = std::str::from_utf8(&self.bytes[start..self.at]).unwrap_or("");
        text.parse()
            .map_err(|_| self.error(&format!("`{text}` is not a number")))
    }

    fn string(&mut self) -> Result<String, SyntaxError> {
        self.bump(); // the opening quote
        let mut out = Vec::new();
        loop {
            match self.bump() {
                None => return Err(self.error("unterminated string")),
                Some(b'"') => break,
                Some(b'\\') => match self.bump() {
                    Some(b'"') => out.push(b'"'),
                    Some(b'\\') => out.push(b'\\'),
                    Some(b'/') => out.push(b'/'),
                    Some(b'b') => out.push(8),
                    Some(b'f') => out.push(12),
                    Some(b'n') => out.push(b'\n'),
                    Some(b'r') => out.push(b'\r'),
                    Some(b't') => out.push(b'\t'),
                    Some(b'u') => {
                        let c = self.unicode_escape()?;
                        let mut buf = [0u8; 4];
                        out.extend_from_slice(c.encode_utf8(&mut buf).as_bytes());
                    }
                    _ => return Err(self.error("unknown escape in a string")),
                },
                Some(b) if b < 0x20 => return Err(self.error("control character in a string")),
                Some(b) => out.push(b),
            }
        }
        String::from_utf8(out).map_err(|_| self.error("string is not UTF-8"))
    }

    fn hex4(&mut self) -> Result<u32, SyntaxError> {
        let mut v = 0u32;
        for _ in 0..4 {
            let d = self
                .bump()
                .and_then(|b| (b as char).to_digit(16))
                .ok_or_else(|| self.error("expected four hex digits after `\\u`"))?;
            v = v * 16 + d;
        }
        Ok(v)
    }

    fn unicode_escape(&mut self) -> Result<char, SyntaxError> {
        let hi = self.hex4()?;
        let code = if (0xD800..0xDC00).contains(&hi) {
            if !(self.word("\\u")) {
                return Err(self.error("a high surrogate without its low half"));
            }
            let lo = self.hex4()?;
            if !(0xDC00..0xE000).contains(&lo) {
                return Err(self.error("a high surrogate without its low half"));
            }
            0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00)
        } else {
            hi
        };
        char::from_u32(code).ok_or_else(|| self.error("not a Unicode character"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_python_infinity_and_positions() {
        let v = parse("{\n  \"a\": [1, -2.5e1, Infinity, -Infinity],\n  \"b\": \"x\\u00e9\"\n}")
            .unwrap();
        let Kind::Object(m) = v.kind else { panic!() };
        assert_eq!(m[0].0, "a");
        assert_eq!((m[0].1.line, m[0].1.column), (2, 8));
        let Kind::Array(a) = &m[0].1.kind else {
            panic!()
        };
        assert_eq!(a[1].kind, Kind::Number(-25.0));
        assert_eq!(a[2].kind, Kind::Number(f64::INFINITY));
        assert_eq!(a[3].kind, Kind::Number(f64::NEG_INFINITY));
        assert_eq!(m[1].1.kind, Kind::String("xé".into()));
        assert_eq!(m[1].1.line, 3);
    }

    #[test]
    fn syntax_errors_have_positions() {
        let e = parse("{\n \"a\": [1, 2,]\n}").unwrap_err();
        assert_eq!(e.line, 2);
        let e = parse("[1] 2").unwrap_err();
        assert!(e.message.contains("after the end"));
        assert!(parse("[\"a").is_err());
        assert!(parse(&"[".repeat(1000)).is_err());
        assert!(parse("-").is_err());
        assert!(parse("1.").is_err());
    }
}
