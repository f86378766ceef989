// The lieverify worker protocol, version 1 (verify/worker/PROTOCOL.md), for drivers in C++17.
//
// Nothing here knows about Eigen or Lie groups: a driver declares its target (name, version,
// convention, dtypes, and one per-point kernel per (group, op, dtype)) and calls
// `lvwp::serve(target)`. This header then
//   - keeps private copies of fds 0 and 1 for the protocol and points fd 1 at stderr and fd 0 at
//     /dev/null, so a library that prints or reads cannot corrupt the streams;
//   - sends the hello handshake;
//   - reads frames ("LVWP", u32 LE header length, JSON header, payload), answers each call with
//     exactly one result or error, and exits with status 0 on shutdown or end of input;
//   - answers an invalid call with an error of kind bad_request / unsupported (the worker keeps
//     serving), and a stream that is not frames with a fatal message and exit status 3.
// Payloads are raw little-endian IEEE floats, copied bytewise (memcpy): NaN, inf and subnormal
// inputs reach the kernel unchanged and outputs leave unchanged. A little-endian host is
// required (checked at start-up).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lvwp {

constexpr int kProtocolVersion = 1;
constexpr long long kMaxRepeat = 1000;  // the most runs one call may ask for ("repeat")
constexpr std::uint32_t kMaxHeaderBytes = 1u << 20;
constexpr int kExitFatal = 3;
constexpr int kMaxDepth = 256;

// ---------------------------------------------------------------------------------------------
// JSON: a small strict parser (RFC 8259: no NaN/Infinity, no trailing commas) and a writer.

struct Json {
    enum class Kind { Null, Bool, Number, String, Array, Object };
    Kind kind = Kind::Null;
    bool boolean = false;
    double number = 0;
    bool is_integer = false;   // written without fraction or exponent and fits in int64
    long long integer = 0;
    std::string text;          // String: the value; Number: the lexeme as written
    std::vector<Json> items;   // Array
    std::vector<std::pair<std::string, Json>> members;  // Object, in order

    static Json null() { return Json(); }
    static Json of(bool b) { Json j; j.kind = Kind::Bool; j.boolean = b; return j; }
    static Json of(long long i) {
        Json j; j.kind = Kind::Number; j.is_integer = true; j.integer = i;
        j.number = static_cast<double>(i); j.text = std::to_string(i); return j;
    }
    static Json of(int i) { return of(static_cast<long long>(i)); }
    static Json of(double x) {
        char buf[40]; std::snprintf(buf, sizeof buf, "%.17g", x);
        Json j; j.kind = Kind::Number; j.number = x; j.text = buf; return j;
    }
    static Json of(const std::string& s) { Json j; j.kind = Kind::String; j.text = s; return j; }
    static Json of(const char* s) { return of(std::string(s)); }
    static Json array() { Json j; j.kind = Kind::Array; return j; }
    static Json object() { Json j; j.kind = Kind::Object; return j; }

    Json& add(const std::string& key, Json value) {  // objects: append a member
        members.emplace_back(key, std::move(value));
        return *this;
    }
    Json& push(Json value) { items.push_back(std::move(value)); return *this; }  // arrays

    // The member named `key` (the last one if repeated, as Python's json does), or nullptr.
    const Json* get(const std::string& key) const {
        const Json* found = nullptr;
        for (const auto& m : members)
            if (m.first == key) found = &m.second;
        return found;
    }
    bool is_string() const { return kind == Kind::String; }
    bool is_nonneg_integer() const { return kind == Kind::Number && is_integer && integer >= 0; }
};

struct JsonError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

inline void write_string(std::string& out, const std::string& s) {
    out += '"';
    for (unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    char buf[8]; std::snprintf(buf, sizeof buf, "\\u%04x", c); out += buf;
                } else {
                    out += static_cast<char>(c);
                }
        }
    }
    out += '"';
}

inline void write_json(std::string& out, const Json& j) {
    switch (j.kind) {
        case Json::Kind::Null: out += "null"; break;
        case Json::Kind::Bool: out += j.boolean ? "true" : "false"; break;
        case Json::Kind::Number: out += j.text; break;
        case Json::Kind::String: write_string(out, j.text); break;
        case Json::Kind::Array:
            out += '[';
            for (std::size_t i = 0; i < j.items.size(); ++i) {
                if (i) out += ',';
                write_json(out, j.items[i]);
            }
            out += ']';
            break;
        case Json::Kind::Object:
            out += '{';
            for (std::size_t i = 0; i < j.members.size(); ++i) {
                if (i) out += ',';
                write_string(out, j.members[i].first);
                out += ':';
                write_json(out, j.members[i].second);
            }
            out += '}';
            break;
    }
}

inline std::string dump(const Json& j) {
    std::string out;
    write_json(out, j);
    return out;
}

// A printable excerpt of raw bytes for error messages (like Python's repr of bytes, shortened).
inline std::string excerpt(const char* data, std::size_t n, std::size_t limit = 200) {
    std::string out = "b'";
    for (std::size_t i = 0; i < n && i < limit; ++i) {
        unsigned char c = static_cast<unsigned char>(data[i]);
        if (c == '\\' || c == '\'') { out += '\\'; out += static_cast<char>(c); }
        else if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
        else { char buf[8]; std::snprintf(buf, sizeof buf, "\\x%02x", c); out += buf; }
    }
    out += n > limit ? "'..." : "'";
    return out;
}

// Well-formed UTF-8 (no overlongs, no surrogates, at most U+10FFFF); else the offending offset.
inline long utf8_error(const std::string& s) {
    const auto* p = reinterpret_cast<const unsigned char*>(s.data());
    std::size_t n = s.size(), i = 0;
    while (i < n) {
        unsigned char c = p[i];
        std::size_t len;
        std::uint32_t cp;
        if (c < 0x80) { ++i; continue; }
        else if ((c & 0xe0) == 0xc0) { len = 2; cp = c & 0x1f; }
        else if ((c & 0xf0) == 0xe0) { len = 3; cp = c & 0x0f; }
        else if ((c & 0xf8) == 0xf0) { len = 4; cp = c & 0x07; }
        else return static_cast<long>(i);
        if (i + len > n) return static_cast<long>(i);
        for (std::size_t k = 1; k < len; ++k) {
            if ((p[i + k] & 0xc0) != 0x80) return static_cast<long>(i);
            cp = (cp << 6) | (p[i + k] & 0x3f);
        }
        static const std::uint32_t min_cp[5] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < min_cp[len] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
            return static_cast<long>(i);
        i += len;
    }
    return -1;
}

class JsonParser {
public:
    explicit JsonParser(const std::string& s) : s_(s) {}

    Json parse_document() {
        skip_ws();
        Json value = parse_value(0);
        skip_ws();
        if (pos_ != s_.size()) fail("extra data after the JSON value");
        return value;
    }

private:
    const std::string& s_;
    std::size_t pos_ = 0;

    [[noreturn]] void fail(const std::string& what) const {
        throw JsonError(what + " at byte " + std::to_string(pos_));
    }
    bool at_end() const { return pos_ >= s_.size(); }
    char peek() const { return at_end() ? '\0' : s_[pos_]; }
    void skip_ws() {
        while (!at_end() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' ||
                             s_[pos_] == '\r'))
            ++pos_;
    }
    void expect_word(const char* word) {
        std::size_t len = std::strlen(word);
        if (s_.compare(pos_, len, word) != 0) fail("invalid JSON value");
        pos_ += len;
    }

    Json parse_value(int depth) {
        if (depth > kMaxDepth) fail("JSON nested too deeply");
        if (at_end()) fail("expected a JSON value, found the end of the header");
        char c = peek();
        if (c == '{') return parse_object(depth);
        if (c == '[') return parse_array(depth);
        if (c == '"') return Json::of(parse_string());
        if (c == 't') { expect_word("true"); return Json::of(true); }
        if (c == 'f') { expect_word("false"); return Json::of(false); }
        if (c == 'n') { expect_word("null"); return Json::null(); }
        if (c == '-' || (c >= '0' && c <= '9')) return parse_number();
        fail(std::string("unexpected character '") + c + "' (NaN and Infinity are not JSON)");
    }

    Json parse_object(int depth) {
        Json obj = Json::object();
        ++pos_;  // '{'
        skip_ws();
        if (peek() == '}') { ++pos_; return obj; }
        for (;;) {
            skip_ws();
            if (peek() != '"') fail("expected a string key in a JSON object");
            std::string key = parse_string();
            skip_ws();
            if (peek() != ':') fail("expected ':' after a JSON object key");
            ++pos_;
            skip_ws();
            obj.add(key, parse_value(depth + 1));
            skip_ws();
            if (peek() == ',') { ++pos_; continue; }
            if (peek() == '}') { ++pos_; return obj; }
            fail("expected ',' or '}' in a JSON object");
        }
    }

    Json parse_array(int depth) {
        Json arr = Json::array();
        ++pos_;  // '['
        skip_ws();
        if (peek() == ']') { ++pos_; return arr; }
        for (;;) {
            skip_ws();
            arr.push(parse_value(depth + 1));
            skip_ws();
            if (peek() == ',') { ++pos_; continue; }
            if (peek() == ']') { ++pos_; return arr; }
            fail("expected ',' or ']' in a JSON array");
        }
    }

    unsigned hex4() {
        if (pos_ + 4 > s_.size()) fail("truncated \\u escape");
        unsigned v = 0;
        for (int k = 0; k < 4; ++k) {
            char c = s_[pos_++];
            v <<= 4;
            if (c >= '0' && c <= '9') v |= static_cast<unsigned>(c - '0');
            else if (c >= 'a' && c <= 'f') v |= static_cast<unsigned>(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F') v |= static_cast<unsigned>(c - 'A' + 10);
            else fail("invalid \\u escape");
        }
        return v;
    }

    static void put_utf8(std::string& out, std::uint32_t cp) {
        if (cp < 0x80) out += static_cast<char>(cp);
        else if (cp < 0x800) {
            out += static_cast<char>(0xc0 | (cp >> 6));
            out += static_cast<char>(0x80 | (cp & 0x3f));
        } else if (cp < 0x10000) {
            out += static_cast<char>(0xe0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
            out += static_cast<char>(0x80 | (cp & 0x3f));
        } else {
            out += static_cast<char>(0xf0 | (cp >> 18));
            out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
            out += static_cast<char>(0x80 | (cp & 0x3f));
        }
    }

    std::string parse_string() {
        ++pos_;  // opening quote
        std::string out;
        for (;;) {
            if (at_end()) fail("unterminated JSON string");
            char c = s_[pos_++];
            if (c == '"') return out;
            if (static_cast<unsigned char>(c) < 0x20) fail("control character in a JSON string");
            if (c != '\\') { out += c; continue; }
            if (at_end()) fail("unterminated JSON string");
            char e = s_[pos_++];
            switch (e) {
                case '"': out += '"'; break;
                case '\\': out += '\\'; break;
                case '/': out += '/'; break;
                case 'b': out += '\b'; break;
                case 'f': out += '\f'; break;
                case 'n': out += '\n'; break;
                case 'r': out += '\r'; break;
                case 't': out += '\t'; break;
                case 'u': {
                    std::uint32_t cp = hex4();
                    if (cp >= 0xd800 && cp <= 0xdbff && s_.compare(pos_, 2, "\\u") == 0) {
                        std::size_t save = pos_;
                        pos_ += 2;
                        std::uint32_t lo = hex4();
                        if (lo >= 0xdc00 && lo <= 0xdfff) cp = 0x10000 + ((cp - 0xd800) << 10) +
                                                                (lo - 0xdc00);
                        else pos_ = save;
                    }
                    put_utf8(out, cp);
                    break;
                }
                default: fail("invalid escape in a JSON string");
            }
        }
    }

    Json parse_number() {
        std::size_t start = pos_;
        bool integral = true;
        if (peek() == '-') ++pos_;
        if (peek() == '0') ++pos_;
        else if (peek() >= '1' && peek() <= '9') { while (peek() >= '0' && peek() <= '9') ++pos_; }
        else fail("invalid JSON number");
        if (peek() == '.') {
            integral = false;
            ++pos_;
            if (!(peek() >= '0' && peek() <= '9')) fail("invalid JSON number");
            while (peek() >= '0' && peek() <= '9') ++pos_;
        }
        if (peek() == 'e' || peek() == 'E') {
            integral = false;
            ++pos_;
            if (peek() == '+' || peek() == '-') ++pos_;
            if (!(peek() >= '0' && peek() <= '9')) fail("invalid JSON number");
            while (peek() >= '0' && peek() <= '9') ++pos_;
        }
        Json j;
        j.kind = Json::Kind::Number;
        j.text = s_.substr(start, pos_ - start);
        j.number = std::strtod(j.text.c_str(), nullptr);
        if (integral) {
            errno = 0;
            long long v = std::strtoll(j.text.c_str(), nullptr, 10);
            if (errno != ERANGE) { j.is_integer = true; j.integer = v; }
        }
        return j;
    }
};

inline Json parse_json(const std::string& text) { return JsonParser(text).parse_document(); }

// ---------------------------------------------------------------------------------------------
// The target declaration: what the hello message carries, plus the kernels.

// One point of one op: `in[k]` points at the k-th input's `sizes[k]` values, `out` at the
// output's `output` values. Kernels may throw std::exception: the call gets an error of kind
// "exception" and the worker keeps serving.
template <class T>
using Kernel = void (*)(const T* const* in, T* out);

struct Op {
    std::string group, op;
    std::vector<int> inputs;  // floats per point of each input, as reference/ops.py gives them
    int output = 0;           // floats per point of the output
    Kernel<double> f64 = nullptr;  // nullptr: dtype not offered for this op
    Kernel<float> f32 = nullptr;
};

struct Target {
    std::string name, version, description;
    std::string tangent_order = "phi_rho", quaternion_order = "wxyz",
                sim3_matrix = "R_t_sinv", rotation_form = "matrix";
    // Read only by the Euler-angle ops; sent in the hello only when not the default.
    std::string euler_range = "principal", euler_lock = "third_zero";
    std::vector<Op> ops;
    Json worker = Json::object();  // free information for the hello's "worker" (language, ...)

    std::vector<std::string> dtypes() const {  // in the order float64, float32
        bool d = false, f = false;
        for (const auto& o : ops) { d = d || o.f64; f = f || o.f32; }
        std::vector<std::string> out;
        if (d) out.push_back("float64");
        if (f) out.push_back("float32");
        return out;
    }
    const Op* find(const std::string& group, const std::string& op) const {
        for (const auto& o : ops)
            if (o.group == group && o.op == op) return &o;
        return nullptr;
    }
};

inline Json hello(const Target& t) {
    Json convention = Json::object();
    convention.add("tangent_order", Json::of(t.tangent_order))
        .add("quaternion_order", Json::of(t.quaternion_order))
        .add("sim3_matrix", Json::of(t.sim3_matrix))
        .add("rotation_form", Json::of(t.rotation_form));
    if (t.euler_range != "principal") convention.add("euler_range", Json::of(t.euler_range));
    if (t.euler_lock != "third_zero") convention.add("euler_lock", Json::of(t.euler_lock));
    Json dtypes = Json::array();
    for (const auto& d : t.dtypes()) dtypes.push(Json::of(d));
    Json ops = Json::array();
    for (const auto& o : t.ops) {
        Json sizes = Json::array();
        for (int s : o.inputs) sizes.push(Json::of(s));
        Json entry = Json::object();
        entry.add("group", Json::of(o.group)).add("op", Json::of(o.op))
            .add("inputs", sizes).add("output", Json::of(o.output));
        ops.push(entry);
    }
    Json target = Json::object();
    target.add("name", Json::of(t.name)).add("version", Json::of(t.version))
        .add("description", Json::of(t.description)).add("convention", convention)
        .add("dtypes", dtypes).add("ops", ops);
    Json worker = t.worker;
    if (!worker.get("pid")) worker.add("pid", Json::of(static_cast<long long>(getpid())));
    Json h = Json::object();
    h.add("type", Json::of("hello")).add("protocol", Json::of(kProtocolVersion))
        .add("nbytes", Json::of(0)).add("target", target).add("worker", worker);
    Json features = Json::array();
    features.push(Json::of(std::string("repeat")));
    h.add("features", features);
    return h;
}

// ---------------------------------------------------------------------------------------------
// Frames on file descriptors.

struct StreamError : std::runtime_error {  // not a frame: answered with fatal
    using std::runtime_error::runtime_error;
};
struct EndOfInput {};  // end of input between two messages: a clean shutdown

class Channel {
public:
    // Keep fds 0 and 1 for the protocol, then point fd 0 at /dev/null and fd 1 at stderr.
    Channel() {
        in_ = dup(0);
        out_ = dup(1);
        if (in_ < 0 || out_ < 0) throw std::runtime_error("cannot duplicate fds 0 and 1");
        int null = open("/dev/null", O_RDONLY);
        if (null >= 0) { dup2(null, 0); close(null); }
        std::fflush(stdout);
        dup2(2, 1);
    }

    void send(Json header, const void* payload = nullptr, std::size_t nbytes = 0) {
        bool has = false;
        for (auto& m : header.members)
            if (m.first == "nbytes") { m.second = Json::of(static_cast<long long>(nbytes)); has = true; }
        if (!has) header.add("nbytes", Json::of(static_cast<long long>(nbytes)));
        std::string text = dump(header);
        auto h = static_cast<std::uint32_t>(text.size());
        unsigned char prefix[8] = {'L', 'V', 'W', 'P',
                                   static_cast<unsigned char>(h & 255),
                                   static_cast<unsigned char>((h >> 8) & 255),
                                   static_cast<unsigned char>((h >> 16) & 255),
                                   static_cast<unsigned char>((h >> 24) & 255)};
        write_all(prefix, 8);
        write_all(text.data(), text.size());
        if (nbytes) write_all(payload, nbytes);
    }

    // One message: its header and payload. Throws EndOfInput before a message's first byte,
    // StreamError on anything that is not a well-formed frame.
    std::pair<Json, std::vector<char>> receive() {
        unsigned char prefix[8];
        std::size_t got = read_some(prefix, 8);
        if (got == 0) throw EndOfInput{};
        if (got < 8) throw StreamError("stream ended inside a message");
        if (std::memcmp(prefix, "LVWP", 4) != 0)
            throw StreamError("expected the magic b'LVWP' at the start of a message, got " +
                              excerpt(reinterpret_cast<char*>(prefix), 8) +
                              " (did something else write to the stream?)");
        std::uint32_t h = prefix[4] | prefix[5] << 8 | prefix[6] << 16 |
                          static_cast<std::uint32_t>(prefix[7]) << 24;
        if (h < 2 || h > kMaxHeaderBytes)
            throw StreamError("header length " + std::to_string(h) + " outside 2.." +
                              std::to_string(kMaxHeaderBytes));
        std::string raw(h, '\0');
        if (read_some(&raw[0], h) < h) throw StreamError("stream ended inside a message");
        Json header;
        long bad = utf8_error(raw);
        if (bad >= 0)
            throw StreamError("header is not UTF-8 JSON (invalid UTF-8 at byte " +
                              std::to_string(bad) + "): " + excerpt(raw.data(), raw.size()));
        try {
            header = parse_json(raw);
        } catch (const JsonError& e) {
            throw StreamError(std::string("header is not UTF-8 JSON (") + e.what() + "): " +
                              excerpt(raw.data(), raw.size()));
        }
        if (header.kind != Json::Kind::Object)
            throw StreamError("header must be a JSON object, got " +
                              excerpt(raw.data(), raw.size()));
        const Json* type = header.get("type");
        if (!type || !type->is_string())
            throw StreamError("header has no string field 'type': " +
                              excerpt(raw.data(), raw.size()));
        const Json* nbytes = header.get("nbytes");
        if (!nbytes || !nbytes->is_nonneg_integer())
            throw StreamError("header field 'nbytes' must be a non-negative integer, got " +
                              (nbytes ? dump(*nbytes) : std::string("None")));
        std::vector<char> payload;
        auto n = static_cast<unsigned long long>(nbytes->integer);
        try {
            payload.resize(static_cast<std::size_t>(n));
        } catch (const std::exception&) {
            throw StreamError("'" + type->text + "' message announces " + std::to_string(n) +
                              " payload bytes, more than this worker can hold");
        }
        if (n && read_some(payload.data(), payload.size()) < payload.size())
            throw StreamError("stream ended inside a message");
        return {std::move(header), std::move(payload)};
    }

private:
    int in_ = -1, out_ = -1;

    std::size_t read_some(void* buf, std::size_t n) {  // n bytes, fewer only at end of input
        auto* p = static_cast<char*>(buf);
        std::size_t done = 0;
        while (done < n) {
            ssize_t r = read(in_, p + done, n - done);
            if (r < 0 && errno == EINTR) continue;
            if (r < 0) throw StreamError(std::string("cannot read stdin: ") + std::strerror(errno));
            if (r == 0) break;
            done += static_cast<std::size_t>(r);
        }
        return done;
    }

    void write_all(const void* buf, std::size_t n) {
        const auto* p = static_cast<const char*>(buf);
        while (n) {
            ssize_t w = write(out_, p, n);
            if (w < 0 && errno == EINTR) continue;
            if (w < 0) throw std::runtime_error(std::string("cannot write stdout: ") +
                                                std::strerror(errno));
            p += w;
            n -= static_cast<std::size_t>(w);
        }
    }
};

// ---------------------------------------------------------------------------------------------
// Calls.

inline Json error_reply(const Json& id, const std::string& kind, const std::string& message) {
    Json e = Json::object();
    e.add("type", Json::of("error")).add("id", id).add("kind", Json::of(kind))
        .add("message", Json::of(message));
    return e;
}

// Run one op over n points, `repeat` times (the protocol's optional feature "repeat"); `payload`
// holds the inputs, each n × sizes[k], back to back. The seconds of each run go to `times`; the
// kernels take their inputs const, so every run sees the inputs as sent.
template <class T>
void run_kernel(Kernel<T> kernel, const Op& op, std::size_t n, const std::vector<char>& payload,
                std::vector<char>& result, long long repeat, std::vector<double>& times) {
    std::vector<std::vector<T>> inputs;  // aligned copies of the inputs, bytes unchanged
    std::size_t offset = 0;
    for (int size : op.inputs) {
        std::vector<T> values(n * static_cast<std::size_t>(size));
        std::memcpy(values.data(), payload.data() + offset, values.size() * sizeof(T));
        offset += values.size() * sizeof(T);
        inputs.push_back(std::move(values));
    }
    std::vector<T> out(n * static_cast<std::size_t>(op.output));
    std::vector<const T*> at(inputs.size());
    for (long long r = 0; r < repeat; ++r) {
        auto start = std::chrono::steady_clock::now();
        for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t k = 0; k < inputs.size(); ++k)
                at[k] = inputs[k].data() + i * static_cast<std::size_t>(op.inputs[k]);
            kernel(at.data(), out.data() + i * static_cast<std::size_t>(op.output));
        }
        auto stop = std::chrono::steady_clock::now();
        times.push_back(std::chrono::duration<double>(stop - start).count());
    }
    result.resize(out.size() * sizeof(T));
    if (!out.empty()) std::memcpy(result.data(), out.data(), result.size());
}

// The reply to one call: a result header with its payload, or an error header.
inline Json answer(const Target& t, const Json& call, const std::vector<char>& payload,
                   std::vector<char>& result) {
    const Json* id_field = call.get("id");
    Json id = id_field ? *id_field : Json::null();
    if (!id_field || id.kind != Json::Kind::Number || !id.is_integer)
        return error_reply(id, "bad_request", "call field 'id' must be an integer, got " +
                                                  (id_field ? dump(id) : std::string("None")));
    const Json* group = call.get("group");
    const Json* opname = call.get("op");
    if (!group || !opname || !group->is_string() || !opname->is_string())
        return error_reply(id, "bad_request", "call needs string fields 'group' and 'op'");
    const Json* dtype_field = call.get("dtype");
    std::string dtype = dtype_field && dtype_field->is_string() ? dtype_field->text : "";
    if (dtype != "float64" && dtype != "float32")
        return error_reply(id, "bad_request",
                           "call field 'dtype' = " +
                               (dtype_field ? dump(*dtype_field) : std::string("None")) +
                               "; expected one of float64, float32");
    const Json* n_field = call.get("n");
    if (!n_field || !n_field->is_nonneg_integer())
        return error_reply(id, "bad_request",
                           "call field 'n' must be a non-negative integer, got " +
                               (n_field ? dump(*n_field) : std::string("None")));
    const Op* op = t.find(group->text, opname->text);
    if (!op)
        return error_reply(id, "unsupported", "target '" + t.name + "' does not offer " +
                                                  group->text + "." + opname->text);
    bool f64 = dtype == "float64";
    if ((f64 && !op->f64) || (!f64 && !op->f32))
        return error_reply(id, "unsupported", "target '" + t.name + "' does not support " +
                                                  dtype + " for " + op->group + "." + op->op);
    const Json* sizes = call.get("sizes");
    Json expected = Json::array();
    for (int s : op->inputs) expected.push(Json::of(s));
    bool sizes_ok = sizes && sizes->kind == Json::Kind::Array &&
                    sizes->items.size() == op->inputs.size();
    for (std::size_t k = 0; sizes_ok && k < op->inputs.size(); ++k)
        sizes_ok = sizes->items[k].kind == Json::Kind::Number && sizes->items[k].is_integer &&
                   sizes->items[k].integer == op->inputs[k];
    if (!sizes_ok)
        return error_reply(id, "bad_request",
                           "call field 'sizes' = " +
                               (sizes ? dump(*sizes) : std::string("None")) + "; " +
                               op->group + "." + op->op + " takes " + dump(expected));
    auto n = static_cast<unsigned long long>(n_field->integer);
    unsigned long long per_point = 0;
    for (int s : op->inputs) per_point += static_cast<unsigned long long>(s);
    std::size_t itemsize = f64 ? 8 : 4;
    // n × Σ sizes × itemsize, refusing an n whose product would overflow
    bool fits = per_point == 0 || n <= (~0ull) / (per_point * itemsize);
    unsigned long long want = fits ? n * per_point * itemsize : 0;
    if (!fits || payload.size() != want)
        return error_reply(id, "bad_request",
                           "payload has " + std::to_string(payload.size()) + " bytes; n = " +
                               std::to_string(n) + " points of sizes " + dump(expected) +
                               " in " + dtype + " need " +
                               (fits ? std::to_string(want) : std::string("more than 2^64")));
    const Json* repeat_field = call.get("repeat");
    long long repeat = 1;
    if (repeat_field) {
        if (!repeat_field->is_nonneg_integer() || repeat_field->integer < 1 ||
            repeat_field->integer > kMaxRepeat)
            return error_reply(id, "bad_request",
                               "call field 'repeat' must be an integer in 1.." +
                                   std::to_string(kMaxRepeat) + ", got " + dump(*repeat_field));
        repeat = repeat_field->integer;
    }
    std::vector<double> times;
    try {
        if (f64)
            run_kernel<double>(op->f64, *op, n, payload, result, repeat, times);
        else
            run_kernel<float>(op->f32, *op, n, payload, result, repeat, times);
    } catch (const std::bad_alloc&) {
        return error_reply(id, "exception", op->group + "." + op->op +
                                                " raised std::bad_alloc: out of memory");
    } catch (const std::exception& e) {
        return error_reply(id, "exception", op->group + "." + op->op + " raised " +
                                                "std::exception: " + e.what());
    }
    Json r = Json::object();
    r.add("type", Json::of("result")).add("id", id).add("dtype", Json::of(dtype))
        .add("n", Json::of(static_cast<long long>(n))).add("m", Json::of(op->output))
        .add("seconds", Json::of(times.back()));
    if (repeat_field) {
        Json all = Json::array();
        for (double t : times) all.push(Json::of(t));
        r.add("times", all);
    }
    return r;
}

inline bool little_endian() {
    const std::uint32_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

// Serve `t` until shutdown or end of input; the return value is the exit status.
inline int serve(const Target& t) {
    Channel channel;
    auto fatal = [&](const std::string& message) {
        Json f = Json::object();
        f.add("type", Json::of("fatal")).add("message", Json::of(message));
        try { channel.send(f); } catch (...) {}
        return kExitFatal;
    };
    if (!little_endian()) return fatal("this worker needs a little-endian host");
    channel.send(hello(t));
    for (;;) {
        std::pair<Json, std::vector<char>> message;
        try {
            message = channel.receive();
        } catch (const EndOfInput&) {
            return 0;
        } catch (const StreamError& e) {
            return fatal(std::string("malformed message from the harness: ") + e.what());
        }
        const Json& header = message.first;
        const std::string& type = header.get("type")->text;
        if (type == "shutdown") return 0;
        if (type == "call") {
            std::vector<char> result;
            Json reply = answer(t, header, message.second, result);
            const Json* kind = reply.get("type");
            if (kind && kind->text == "result") channel.send(reply, result.data(), result.size());
            else channel.send(reply);
        } else {
            const Json* id = header.get("id");
            channel.send(error_reply(id ? *id : Json::null(), "bad_request",
                                     "unknown message type '" + type +
                                         "'; expected call or shutdown"));
        }
    }
}

// The compiler that built the driver, for its build record.
inline std::string compiler() {
#if defined(__clang__)
    return std::string("clang++ ") + __clang_version__;
#elif defined(__GNUC__)
    return std::string("g++ ") + __VERSION__;
#else
    return "unknown C++ compiler";
#endif
}

// A driver's command line: `--build-info` prints `info` (the build record `make` writes to
// build/<name>.json) and exits 0; no argument serves `make_target()`; anything else is a
// usage error, exit status 2.
template <class MakeTarget>
inline int run(int argc, char** argv, const char* name, const Json& info,
               MakeTarget make_target) {
    if (argc == 2 && std::strcmp(argv[1], "--build-info") == 0) {
        std::printf("%s\n", dump(info).c_str());
        return 0;
    }
    if (argc != 1) {
        std::fprintf(stderr, "usage: %s [--build-info]\nServe the %s target over stdin/stdout; "
                             "see verify/worker/PROTOCOL.md.\n", argv[0], name);
        return 2;
    }
    return serve(make_target());
}

}  // namespace lvwp
