//! The lieverify worker protocol, version 1 (verify/worker/PROTOCOL.md), for drivers in Rust.
//!
//! A driver declares a [`Target`]: its name, version, conventions, dtypes and a table of
//! [`Op`]s, each a per-point function for f64 and optionally f32. [`serve`] sends the hello,
//! then answers every call with one result or error, and exits 0 on shutdown or on end of input
//! between two messages. A stream that is out of sync gets a `fatal` message and exit status 3.
//!
//! Standard library only: the JSON headers are read and written by the small [`Json`] type here.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{self, Read, Write};
use std::os::fd::AsFd;
use std::panic::{self, AssertUnwindSafe};
use std::time::Instant;

pub const PROTOCOL_VERSION: i64 = 1;
/// The most runs one call may ask for (the optional feature "repeat").
pub const MAX_REPEAT: i64 = 1000;
pub const MAGIC: &[u8; 4] = b"LVWP";
pub const MAX_HEADER_BYTES: u32 = 1 << 20;
/// The largest call payload accepted (1 GiB); larger announcements are out of sync.
pub const MAX_PAYLOAD_BYTES: u64 = 1 << 30;
pub const EXIT_FATAL: i32 = 3;

// ------------------------------------------------------------------------------------------
// JSON
// ------------------------------------------------------------------------------------------

/// A JSON value. Numbers keep whether they were written as integers.
#[derive(Clone, Debug, PartialEq)]
pub enum Json {
    Null,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Array(Vec<Json>),
    Object(BTreeMap<String, Json>),
}

impl Json {
    pub fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Object(map) => map.get(key),
            _ => None,
        }
    }

    pub fn as_str(&self) -> Option<&str> {
        match self {
            Json::Str(s) => Some(s),
            _ => None,
        }
    }

    /// An integer (not a bool, not a float such as 1.0).
    pub fn as_int(&self) -> Option<i64> {
        match self {
            Json::Int(i) => Some(*i),
            _ => None,
        }
    }

    pub fn write(&self, out: &mut String) {
        match self {
            Json::Null => out.push_str("null"),
            Json::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            Json::Int(i) => out.push_str(&i.to_string()),
            Json::Float(x) => {
                if x.is_finite() {
                    // `{:?}` always writes a '.' or an exponent, so it reads back as a float.
                    out.push_str(&format!("{x:?}"));
                } else {
                    out.push_str("null");
                }
            }
            Json::Str(s) => write_string(s, out),
            Json::Array(items) => {
                out.push('[');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    item.write(out);
                }
                out.push(']');
            }
            Json::Object(map) => {
                out.push('{');
                for (i, (k, v)) in map.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    write_string(k, out);
                    out.push(':');
                    v.write(out);
                }
                out.push('}');
            }
        }
    }

    pub fn to_text(&self) -> String {
        let mut s = String::new();
        self.write(&mut s);
        s
    }
}

fn write_string(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
}

/// Build a JSON object from (key, value) pairs.
pub fn object(pairs: Vec<(&str, Json)>) -> Json {
    Json::Object(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}

pub fn string(s: &str) -> Json {
    Json::Str(s.to_string())
}

/// Parse one JSON document (RFC 8259; NaN and Infinity are not JSON and are refused).
pub fn parse_json(text: &str) -> Result<Json, String> {
    let mut p = Parser {
        s: text.as_bytes(),
        i: 0,
        depth: 0,
    };
    p.ws();
    let v = p.value()?;
    p.ws();
    if p.i != p.s.len() {
        return Err(format!("unexpected character at byte {}", p.i));
    }
    Ok(v)
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
    depth: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && matches!(self.s[self.i], b' ' | b'\t' | b'\n' | b'\r') {
            self.i += 1;
        }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    fn expect(&mut self, c: u8) -> Result<(), String> {
        if self.peek() == Some(c) {
            self.i += 1;
            Ok(())
        } else {
            Err(format!("expected '{}' at byte {}", c as char, self.i))
        }
    }

    fn literal(&mut self, word: &str, v: Json) -> Result<Json, String> {
        if self.s[self.i..].starts_with(word.as_bytes()) {
            self.i += word.len();
            Ok(v)
        } else {
            Err(format!("invalid literal at byte {}", self.i))
        }
    }

    fn value(&mut self) -> Result<Json, String> {
        match self.peek() {
            None => Err("unexpected end of the header".into()),
            Some(b'{') => self.nested(|p| p.object()),
            Some(b'[') => self.nested(|p| p.array()),
            Some(b'"') => Ok(Json::Str(self.string()?)),
            Some(b't') => self.literal("true", Json::Bool(true)),
            Some(b'f') => self.literal("false", Json::Bool(false)),
            Some(b'n') => self.literal("null", Json::Null),
            Some(c) if c == b'-' || c.is_ascii_digit() => self.number(),
            Some(c) => Err(format!(
                "unexpected character {:?} at byte {}",
                c as char, self.i
            )),
        }
    }

    fn nested(
        &mut self,
        f: impl FnOnce(&mut Self) -> Result<Json, String>,
    ) -> Result<Json, String> {
        self.depth += 1;
        if self.depth > 128 {
            return Err("nesting deeper than 128 levels".into());
        }
        let v = f(self);
        self.depth -= 1;
        v
    }

    fn object(&mut self) -> Result<Json, String> {
        self.expect(b'{')?;
        let mut map = BTreeMap::new();
        self.ws();
        if self.peek() == Some(b'}') {
            self.i += 1;
            return Ok(Json::Object(map));
        }
        loop {
            self.ws();
            if self.peek() != Some(b'"') {
                return Err(format!("expected a string key at byte {}", self.i));
            }
            let k = self.string()?;
            self.ws();
            self.expect(b':')?;
            self.ws();
            let v = self.value()?;
            map.insert(k, v);
            self.ws();
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(b'}') => {
                    self.i += 1;
                    return Ok(Json::Object(map));
                }
                _ => return Err(format!("expected ',' or '}}' at byte {}", self.i)),
            }
        }
    }

    fn array(&mut self) -> Result<Json, String> {
        self.expect(b'[')?;
        let mut items = Vec::new();
        self.ws();
        if self.peek() == Some(b']') {
            self.i += 1;
            return Ok(Json::Array(items));
        }
        loop {
            self.ws();
            items.push(self.value()?);
            self.ws();
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(b']') => {
                    self.i += 1;
                    return Ok(Json::Array(items));
                }
                _ => return Err(format!("expected ',' or ']' at byte {}", self.i)),
            }
        }
    }

    fn hex4(&mut self) -> Result<u32, String> {
        let end = self.i + 4;
        if end > self.s.len() {
            return Err("truncated \\u escape".into());
        }
        let text = std::str::from_utf8(&self.s[self.i..end]).map_err(|_| "bad \\u escape")?;
        let v = u32::from_str_radix(text, 16).map_err(|_| format!("bad \\u escape {text:?}"))?;
        self.i = end;
        Ok(v)
    }

    fn string(&mut self) -> Result<String, String> {
        self.expect(b'"')?;
        let mut out: Vec<u8> = Vec::new();
        loop {
            let c = self.peek().ok_or("unterminated string")?;
            self.i += 1;
            match c {
                b'"' => break,
                b'\\' => {
                    let e = self.peek().ok_or("unterminated escape")?;
                    self.i += 1;
                    let ch: char = match e {
                        b'"' => '"',
                        b'\\' => '\\',
                        b'/' => '/',
                        b'b' => '\u{8}',
                        b'f' => '\u{c}',
                        b'n' => '\n',
                        b'r' => '\r',
                        b't' => '\t',
                        b'u' => {
                            let hi = self.hex4()?;
                            let code = if (0xD800..0xDC00).contains(&hi) {
                                if !self.s[self.i..].starts_with(b"\\u") {
                                    return Err("unpaired surrogate in string".into());
                                }
                                self.i += 2;
                                let lo = self.hex4()?;
                                if !(0xDC00..0xE000).contains(&lo) {
                                    return Err("unpaired surrogate in string".into());
                                }
                                0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00)
                            } else {
                                hi
                            };
                            char::from_u32(code).ok_or("invalid \\u escape")?
                        }
                        _ => return Err(format!("invalid escape at byte {}", self.i - 1)),
                    };
                    let mut buf = [0u8; 4];
                    out.extend_from_slice(ch.encode_utf8(&mut buf).as_bytes());
                }
                c if c < 0x20 => return Err("control character in string".into()),
                c => out.push(c),
            }
        }
        String::from_utf8(out).map_err(|_| "string is not UTF-8".into())
    }

    fn number(&mut self) -> Result<Json, String> {
        let start = self.i;
        if self.peek() == Some(b'-') {
            self.i += 1;
        }
        let digits = |p: &mut Self| {
            let s = p.i;
            while p.peek().is_some_and(|c| c.is_ascii_digit()) {
                p.i += 1;
            }
            p.i - s
        };
        if digits(self) == 0 {
            return Err(format!("invalid number at byte {start}"));
        }
        let mut integer = true;
        if self.peek() == Some(b'.') {
            integer = false;
            self.i += 1;
            if digits(self) == 0 {
                return Err(format!("invalid number at byte {start}"));
            }
        }
        if matches!(self.peek(), Some(b'e') | Some(b'E')) {
            integer = false;
            self.i += 1;
            if matches!(self.peek(), Some(b'+') | Some(b'-')) {
                self.i += 1;
            }
            if digits(self) == 0 {
                return Err(format!("invalid number at byte {start}"));
            }
        }
        let text = std::str::from_utf8(&self.s[start..self.i]).unwrap();
        if integer {
            if let Ok(v) = text.parse::<i64>() {
                return Ok(Json::Int(v));
            }
        }
        text.parse::<f64>()
            .map(Json::Float)
            .map_err(|_| format!("invalid number {text:?}"))
    }
}

// ------------------------------------------------------------------------------------------
// Frames
// ------------------------------------------------------------------------------------------

/// One message: "LVWP", the header length (u32 LE), the JSON header, the payload.
pub fn encode(header: &Json, payload: &[u8]) -> Vec<u8> {
    let mut header = header.clone();
    if let Json::Object(map) = &mut header {
        map.insert("nbytes".into(), Json::Int(payload.len() as i64));
    }
    let text = header.to_text();
    let mut out = Vec::with_capacity(8 + text.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    out.extend_from_slice(payload);
    out
}

/// Why reading a message stopped.
#[derive(Debug)]
pub enum ReadError {
    /// End of input before the first byte of a message: a clean shutdown.
    Eof,
    /// Bytes that are not a well-formed message: the stream is out of sync.
    Malformed(String),
}

fn read_exact_or(stream: &mut impl Read, buf: &mut [u8]) -> Result<usize, io::Error> {
    let mut got = 0;
    while got < buf.len() {
        match stream.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// Read one message; the header must be a JSON object with a string "type" and an integer
/// "nbytes" ≥ 0, as PROTOCOL.md says.
pub fn read_message(stream: &mut impl Read) -> Result<(Json, Vec<u8>), ReadError> {
    let io_err = |e: io::Error| ReadError::Malformed(format!("cannot read the input: {e}"));
    let mut prefix = [0u8; 8];
    let got = read_exact_or(stream, &mut prefix).map_err(io_err)?;
    if got == 0 {
        return Err(ReadError::Eof);
    }
    if got < 8 {
        return Err(ReadError::Malformed(format!(
            "stream ended after {got} of 8 bytes"
        )));
    }
    if &prefix[..4] != MAGIC {
        return Err(ReadError::Malformed(format!(
            "expected the magic b'LVWP' at the start of a message, got {}",
            show_bytes(&prefix)
        )));
    }
    let length = u32::from_le_bytes([prefix[4], prefix[5], prefix[6], prefix[7]]);
    if !(2..=MAX_HEADER_BYTES).contains(&length) {
        return Err(ReadError::Malformed(format!(
            "header length {length} outside 2..{MAX_HEADER_BYTES}"
        )));
    }
    let mut raw = vec![0u8; length as usize];
    let got = read_exact_or(stream, &mut raw).map_err(io_err)?;
    if got < raw.len() {
        return Err(ReadError::Malformed("stream ended inside a message".into()));
    }
    let text = std::str::from_utf8(&raw).map_err(|_| {
        ReadError::Malformed(format!("header is not UTF-8 JSON: {}", show_bytes(&raw)))
    })?;
    let header = parse_json(text).map_err(|e| {
        ReadError::Malformed(format!(
            "header is not UTF-8 JSON ({e}): {}",
            show_bytes(&raw)
        ))
    })?;
    if !matches!(header, Json::Object(_)) {
        return Err(ReadError::Malformed(format!(
            "header must be a JSON object, got {}",
            show_bytes(&raw)
        )));
    }
    if header.get("type").and_then(Json::as_str).is_none() {
        return Err(ReadError::Malformed(format!(
            "header has no string field 'type': {}",
            show_bytes(&raw)
        )));
    }
    let nbytes = match header.get("nbytes").and_then(Json::as_int) {
        Some(k) if k >= 0 => k as u64,
        _ => {
            return Err(ReadError::Malformed(format!(
                "header field 'nbytes' must be a non-negative integer, got {}",
                header
                    .get("nbytes")
                    .map_or("nothing".to_string(), Json::to_text)
            )))
        }
    };
    if nbytes > MAX_PAYLOAD_BYTES {
        return Err(ReadError::Malformed(format!(
            "message announces {nbytes} payload bytes, more than the {MAX_PAYLOAD_BYTES} accepted"
        )));
    }
    let mut payload = vec![0u8; nbytes as usize];
    let got = read_exact_or(stream, &mut payload).map_err(io_err)?;
    if got < payload.len() {
        return Err(ReadError::Malformed("stream ended inside a message".into()));
    }
    Ok((header, payload))
}

fn show_bytes(b: &[u8]) -> String {
    let shown: String = b[..b.len().min(200)]
        .iter()
        .map(|&c| {
            if (0x20..0x7f).contains(&c) && c != b'\\' && c != b'\'' {
                (c as char).to_string()
            } else {
                format!("\\x{c:02x}")
            }
        })
        .collect();
    format!("b'{shown}'")
}

// ------------------------------------------------------------------------------------------
// Targets and ops
// ------------------------------------------------------------------------------------------

/// A per-point function: one slice per input (that input's floats for this point), and the
/// output slice to fill. `Err` is the library refusing the input (that point becomes NaN).
pub type PointFn<T> = fn(&[&[T]], &mut [T]) -> Result<(), String>;

/// One operation a driver offers: its sizes (floats per point of each input, and of the output,
/// as reference/ops.py gives them for the declared convention) and its functions per dtype.
pub struct Op {
    pub group: &'static str,
    pub op: &'static str,
    pub inputs: &'static [usize],
    pub output: usize,
    pub f64: PointFn<f64>,
    pub f32: Option<PointFn<f32>>,
}

/// What the hello declares.
pub struct Target {
    pub name: &'static str,
    pub version: String,
    pub description: String,
    /// tangent_order, quaternion_order, sim3_matrix, rotation_form, and where the Euler-angle
    /// ops are offered euler_range and euler_lock (reference/conventions.py)
    pub convention: &'static [(&'static str, &'static str)],
    pub dtypes: &'static [&'static str],
    pub ops: Vec<Op>,
    /// the crates under test with their locked versions, e.g. "nalgebra 0.35.0"
    pub crates: String,
}

impl Target {
    fn find(&self, group: &str, op: &str) -> Option<&Op> {
        self.ops.iter().find(|o| o.group == group && o.op == op)
    }

    pub fn hello(&self) -> Json {
        let ops = self
            .ops
            .iter()
            .map(|o| {
                object(vec![
                    ("group", string(o.group)),
                    ("op", string(o.op)),
                    (
                        "inputs",
                        Json::Array(o.inputs.iter().map(|&k| Json::Int(k as i64)).collect()),
                    ),
                    ("output", Json::Int(o.output as i64)),
                ])
            })
            .collect();
        let convention = Json::Object(
            self.convention
                .iter()
                .map(|(k, v)| (k.to_string(), string(v)))
                .collect(),
        );
        let mut worker = match self.build_record() {
            Json::Object(map) => map,
            _ => unreachable!(),
        };
        worker.insert("language".into(), string("rust"));
        worker.insert("pid".into(), Json::Int(std::process::id() as i64));
        worker.insert("glibc".into(), string(&libc_version()));
        let worker = Json::Object(worker);
        object(vec![
            ("type", string("hello")),
            ("protocol", Json::Int(PROTOCOL_VERSION)),
            (
                "target",
                object(vec![
                    ("name", string(self.name)),
                    ("version", string(&self.version)),
                    ("description", string(&self.description)),
                    ("convention", convention),
                    (
                        "dtypes",
                        Json::Array(self.dtypes.iter().map(|d| string(d)).collect()),
                    ),
                    ("ops", Json::Array(ops)),
                ]),
            ),
            ("worker", worker),
            ("features", Json::Array(vec![string("repeat")])),
        ])
    }

    /// The build as build.rs baked it in: what `--build-info` prints and the report records.
    pub fn build_record(&self) -> Json {
        object(vec![
            ("crates", string(&self.crates)),
            ("rustc", string(env!("LVWP_RUSTC"))),
            (
                "profile",
                string(concat!(
                    env!("LVWP_PROFILE"),
                    " lto=false codegen-units=16 panic=unwind (Cargo.toml [profile.release]); ",
                    "default target CPU (no FMA); Rust has no fast-math and never contracts a*b+c"
                )),
            ),
            ("target", string(env!("LVWP_TARGET"))),
            ("make", string("make -C verify/drivers/rust")),
        ])
    }
}

/// Locked versions (Cargo.lock) of the crates this package depends on, baked in by build.rs.
pub const SOPHUS_LIE: &str = env!("LVWP_SOPHUS_LIE");
pub const SOPHUS_AUTODIFF: &str = env!("LVWP_SOPHUS_AUTODIFF");
/// "0.33.3 and 0.35.0": sophus_lie's own nalgebra, and the one the nalgebra driver uses.
pub const NALGEBRA: &str = env!("LVWP_NALGEBRA");
/// The glam this package depends on (Cargo.lock also pins the glam versions nalgebra could
/// convert to; this is the one in the package's own dependency list).
pub const GLAM: &str = env!("LVWP_GLAM");

/// The driver's entry point: `--build-info` prints the build record as JSON; no arguments
/// serves the protocol on stdin/stdout.
pub fn main_for(target: Target) -> ! {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        [] => std::process::exit(serve(target)),
        ["--build-info"] => {
            println!("{}", target.build_record().to_text());
            std::process::exit(0)
        }
        _ => {
            eprintln!(
                "usage: {} [--build-info]\nServe the target '{}' over stdin/stdout \
                 (verify/worker/PROTOCOL.md); --build-info prints the build as JSON.",
                std::env::args().next().unwrap_or_default(),
                target.name
            );
            std::process::exit(2)
        }
    }
}

fn error(id: Json, kind: &str, message: &str) -> Json {
    object(vec![
        ("type", string("error")),
        ("id", id),
        ("kind", string(kind)),
        ("message", string(message)),
    ])
}

/// Floats that can cross the protocol: f64 and f32, little-endian.
pub trait Wire: Copy + Default {
    const ITEMSIZE: usize;
    const NAN: Self;
    fn from_le(b: &[u8]) -> Self;
    fn put_le(self, out: &mut Vec<u8>);
}

impl Wire for f64 {
    const ITEMSIZE: usize = 8;
    const NAN: Self = f64::NAN;
    fn from_le(b: &[u8]) -> Self {
        f64::from_le_bytes(b.try_into().unwrap())
    }
    fn put_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl Wire for f32 {
    const ITEMSIZE: usize = 4;
    const NAN: Self = f32::NAN;
    fn from_le(b: &[u8]) -> Self {
        f32::from_le_bytes(b.try_into().unwrap())
    }
    fn put_le(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// Run `f` on every point. Inputs are the op's input arrays back to back, each n × size.
/// A point where the library refuses the input (`Err`) or panics gets NaN outputs (the harness
/// counts it as a failure) and the first few reasons go to stderr. The op runs `repeat` times
/// (the protocol's optional feature "repeat"; the inputs are shared slices, so every run sees
/// them as sent). Returns the output bytes of the last run and the seconds of each run.
fn run_points<T: Wire>(
    f: PointFn<T>,
    label: &str,
    sizes: &[usize],
    m: usize,
    n: usize,
    payload: &[u8],
    repeat: usize,
) -> (Vec<u8>, Vec<f64>) {
    let values: Vec<T> = payload.chunks_exact(T::ITEMSIZE).map(T::from_le).collect();
    let mut offsets = Vec::with_capacity(sizes.len());
    let mut offset = 0;
    for &s in sizes {
        offsets.push(offset);
        offset += n * s;
    }
    let mut out = vec![T::default(); n * m];
    let mut refused = 0usize;
    let mut args: Vec<&[T]> = Vec::with_capacity(sizes.len());
    let mut times = Vec::with_capacity(repeat);
    for run in 0..repeat {
        let last = run + 1 == repeat;
        refused = 0;
        let start = Instant::now();
        for i in 0..n {
            args.clear();
            for (k, &s) in sizes.iter().enumerate() {
                args.push(&values[offsets[k] + i * s..offsets[k] + (i + 1) * s]);
            }
            let row = &mut out[i * m..(i + 1) * m];
            let outcome = panic::catch_unwind(AssertUnwindSafe(|| f(&args, row)));
            let why = match outcome {
                Ok(Ok(())) => continue,
                Ok(Err(message)) => message,
                Err(p) => format!("panicked: {}", panic_text(p.as_ref())),
            };
            out[i * m..(i + 1) * m].iter_mut().for_each(|v| *v = T::NAN);
            refused += 1;
            if last && refused <= 3 {
                eprintln!("{label}: point {i} refused, output NaN: {why}");
            }
        }
        times.push(start.elapsed().as_secs_f64());
    }
    if refused > 3 {
        eprintln!("{label}: {refused} of {n} points refused in all");
    }
    let mut bytes = Vec::with_capacity(n * m * T::ITEMSIZE);
    for v in out {
        v.put_le(&mut bytes);
    }
    (bytes, times)
}

/// The reply to one call: a result or an error header, and its payload.
pub fn answer(target: &Target, header: &Json, payload: &[u8]) -> (Json, Vec<u8>) {
    let id = header.get("id").cloned().unwrap_or(Json::Null);
    let call_id = match &id {
        Json::Int(_) => id.clone(),
        other => {
            let msg = format!(
                "call field 'id' must be an integer, got {}",
                other.to_text()
            );
            return (error(id.clone(), "bad_request", &msg), Vec::new());
        }
    };
    let bad = |kind: &str, msg: String| (error(call_id.clone(), kind, &msg), Vec::new());
    let (group, op) = match (
        header.get("group").and_then(Json::as_str),
        header.get("op").and_then(Json::as_str),
    ) {
        (Some(g), Some(o)) => (g, o),
        _ => {
            return bad(
                "bad_request",
                "call needs string fields 'group' and 'op'".into(),
            )
        }
    };
    let dtype = match header.get("dtype").and_then(Json::as_str) {
        Some(d @ ("float64" | "float32")) => d,
        _ => {
            let got = header.get("dtype").map_or("nothing".into(), Json::to_text);
            return bad(
                "bad_request",
                format!("call field 'dtype' = {got}; expected one of float64, float32"),
            );
        }
    };
    let n = match header.get("n").and_then(Json::as_int) {
        Some(k) if k >= 0 => k as usize,
        _ => {
            let got = header.get("n").map_or("nothing".into(), Json::to_text);
            return bad(
                "bad_request",
                format!("call field 'n' must be a non-negative integer, got {got}"),
            );
        }
    };
    let Some(spec) = target.find(group, op) else {
        return bad(
            "unsupported",
            format!("target '{}' does not offer {group}.{op}", target.name),
        );
    };
    if !target.dtypes.contains(&dtype) {
        return bad(
            "unsupported",
            format!(
                "target '{}' does not support {dtype} (supports {})",
                target.name,
                target.dtypes.join(", ")
            ),
        );
    }
    let declared: Vec<i64> = spec.inputs.iter().map(|&k| k as i64).collect();
    let sizes_ok = match header.get("sizes") {
        Some(Json::Array(items)) => {
            items.len() == declared.len()
                && items
                    .iter()
                    .zip(&declared)
                    .all(|(a, b)| a.as_int() == Some(*b))
        }
        _ => false,
    };
    if !sizes_ok {
        let got = header.get("sizes").map_or("nothing".into(), Json::to_text);
        return bad(
            "bad_request",
            format!("call field 'sizes' = {got}; {group}.{op} takes {declared:?}"),
        );
    }
    let itemsize = if dtype == "float64" { 8 } else { 4 };
    let floats: usize = spec.inputs.iter().sum();
    let expected = n.checked_mul(floats).and_then(|k| k.checked_mul(itemsize));
    if expected != Some(payload.len()) {
        let need = expected.map_or("more than can be addressed".to_string(), |e| e.to_string());
        return bad(
            "bad_request",
            format!(
                "payload has {} bytes; n = {n} points of sizes {declared:?} in {dtype} need {need}",
                payload.len()
            ),
        );
    }
    let repeat = match header.get("repeat") {
        None => 1,
        Some(r) => match r.as_int() {
            Some(k) if (1..=MAX_REPEAT).contains(&k) => k as usize,
            _ => {
                return bad(
                    "bad_request",
                    format!(
                        "call field 'repeat' must be an integer in 1..{MAX_REPEAT}, got {}",
                        r.to_text()
                    ),
                );
            }
        },
    };
    let label = format!("{group}.{op}");
    let outcome = if dtype == "float64" {
        run_points(
            spec.f64,
            &label,
            spec.inputs,
            spec.output,
            n,
            payload,
            repeat,
        )
    } else {
        match spec.f32 {
            Some(f) => run_points(f, &label, spec.inputs, spec.output, n, payload, repeat),
            None => {
                return bad(
                    "unsupported",
                    format!("{group}.{op} is not offered in float32"),
                );
            }
        }
    };
    let (bytes, times) = outcome;
    let mut fields = vec![
        ("type", string("result")),
        ("id", call_id),
        ("dtype", string(dtype)),
        ("n", Json::Int(n as i64)),
        ("m", Json::Int(spec.output as i64)),
        ("seconds", Json::Float(*times.last().unwrap_or(&0.0))),
    ];
    if header.get("repeat").is_some() {
        fields.push((
            "times",
            Json::Array(times.into_iter().map(Json::Float).collect()),
        ));
    }
    (object(fields), bytes)
}

extern "C" {
    fn dup2(oldfd: i32, newfd: i32) -> i32;
}

/// The protocol streams: private duplicates of fds 0 and 1. Then fd 1 points at stderr and fd
/// 0 at /dev/null, so a library that prints or reads cannot corrupt the protocol.
fn channel() -> io::Result<(File, File)> {
    let incoming = File::from(io::stdin().as_fd().try_clone_to_owned()?);
    let outgoing = File::from(io::stdout().as_fd().try_clone_to_owned()?);
    io::stdout().flush()?;
    let null = File::open("/dev/null")?;
    // SAFETY: dup2 on descriptors this process owns; no Rust object owns fds 0 and 1.
    unsafe {
        use std::os::fd::AsRawFd;
        if dup2(null.as_raw_fd(), 0) < 0 || dup2(2, 1) < 0 {
            return Err(io::Error::last_os_error());
        }
    }
    Ok((incoming, outgoing))
}

fn send(out: &mut impl Write, header: &Json, payload: &[u8]) -> io::Result<()> {
    out.write_all(&encode(header, payload))?;
    out.flush()
}

/// Serve `target` until shutdown or end of input; returns the exit status.
pub fn serve(target: Target) -> i32 {
    // Panics are caught per point (run_points reports them); the default hook would print each.
    panic::set_hook(Box::new(|_| {}));
    let (mut incoming, mut outgoing) = match channel() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("cannot set up the protocol streams: {e}");
            return EXIT_FATAL;
        }
    };
    if send(&mut outgoing, &target.hello(), &[]).is_err() {
        return EXIT_FATAL;
    }
    loop {
        let (header, payload) = match read_message(&mut incoming) {
            Ok(m) => m,
            Err(ReadError::Eof) => return 0,
            Err(ReadError::Malformed(why)) => {
                let fatal = object(vec![
                    ("type", string("fatal")),
                    (
                        "message",
                        string(&format!("malformed message from the harness: {why}")),
                    ),
                ]);
                let _ = send(&mut outgoing, &fatal, &[]);
                return EXIT_FATAL;
            }
        };
        let kind = header.get("type").and_then(Json::as_str).unwrap_or("");
        let (reply, data) = match kind {
            "shutdown" => return 0,
            "call" => answer(&target, &header, &payload),
            other => (
                error(
                    header.get("id").cloned().unwrap_or(Json::Null),
                    "bad_request",
                    &format!("unknown message type {other:?}; expected call or shutdown"),
                ),
                Vec::new(),
            ),
        };
        if send(&mut outgoing, &reply, &data).is_err() {
            // The harness has gone away: nobody is left to tell.
            return 0;
        }
    }
}

/// The glibc version this process runs with (the libm behind sin, cos, atan2, acos).
pub fn libc_version() -> String {
    extern "C" {
        fn gnu_get_libc_version() -> *const std::os::raw::c_char;
    }
    // SAFETY: glibc returns a pointer to a static NUL-terminated string.
    unsafe { std::ffi::CStr::from_ptr(gnu_get_libc_version()) }
        .to_string_lossy()
        .into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip() {
        let text = r#"{"a":[1,2.5,-3e-2,true,false,null],"b":"x\"\\\n\u00e9\ud83d\ude00","c":{}}"#;
        let v = parse_json(text).unwrap();
        assert_eq!(
            v.get("a").unwrap(),
            &Json::Array(vec![
                Json::Int(1),
                Json::Float(2.5),
                Json::Float(-0.03),
                Json::Bool(true),
                Json::Bool(false),
                Json::Null
            ])
        );
        assert_eq!(
            v.get("b").unwrap().as_str().unwrap(),
            "x\"\\\n\u{e9}\u{1f600}"
        );
        assert_eq!(parse_json(&v.to_text()).unwrap(), v);
        for bad in [
            "{",
            "[1,]",
            "{\"a\" 1}",
            "NaN",
            "01x",
            "\"\\x\"",
            "{\"a\":1} 2",
            "-",
        ] {
            assert!(parse_json(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn frames() {
        let h = object(vec![("type", string("call"))]);
        let data = encode(&h, &[1, 2, 3]);
        let (got, payload) = read_message(&mut &data[..]).unwrap();
        assert_eq!(got.get("nbytes"), Some(&Json::Int(3)));
        assert_eq!(payload, vec![1, 2, 3]);
        assert!(matches!(read_message(&mut &b""[..]), Err(ReadError::Eof)));
        assert!(matches!(
            read_message(&mut &data[..5]),
            Err(ReadError::Malformed(_))
        ));
        assert!(matches!(
            read_message(&mut &b"XXXXXXXXXX"[..]),
            Err(ReadError::Malformed(_))
        ));
    }
}
