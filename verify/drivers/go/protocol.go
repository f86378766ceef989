// The lieverify worker protocol, version 1 (verify/worker/PROTOCOL.md), for a driver in Go.
//
// A driver declares a target: its name, version, conventions, dtypes and a table of ops, each a
// per-point function on float64. serve sends the hello, then answers every call with one result
// or error, and exits 0 on shutdown or on end of input between two messages. A stream that is
// out of sync gets a fatal message and exit status 3.
//
// Standard library only. Headers are checked as UTF-8 before encoding/json reads them (which
// would otherwise replace invalid bytes silently), and numbers are kept as their literals
// (json.Number), so an integer field written 1.5 or 1e3 is refused, not rounded.

package main

import (
	"bufio"
	"bytes"
	"encoding/binary"
	"encoding/json"
	"errors"
	"fmt"
	"io"
	"math"
	"os"
	"strconv"
	"strings"
	"syscall"
	"time"
	"unicode/utf8"
)

const (
	protocolVersion = 1
	maxHeaderBytes  = 1 << 20
	// The largest call payload accepted (1 GiB); larger announcements are out of sync.
	maxPayloadBytes = 1 << 30
	exitFatal       = 3
)

var magic = []byte("LVWP")

// pointFn computes one point: one slice per input (that input's floats for this point) and the
// output slice to fill. An error is the library refusing the input (that point becomes NaN).
type pointFn func(in [][]float64, out []float64) error

// op is one operation the driver offers, with its sizes as reference/ops.py gives them for the
// declared convention, and the library call it makes (for humans: the hello carries it).
type op struct {
	group, name string
	inputs      []int
	output      int
	call        string
	f           pointFn
}

type target struct {
	name, version, description string
	convention                 map[string]string
	dtypes                     []string
	ops                        []op
	build                      map[string]any
}

func (t *target) find(group, name string) *op {
	for i := range t.ops {
		if t.ops[i].group == group && t.ops[i].name == name {
			return &t.ops[i]
		}
	}
	return nil
}

func (t *target) hello() map[string]any {
	ops := make([]any, 0, len(t.ops))
	for _, o := range t.ops {
		ops = append(ops, map[string]any{"group": o.group, "op": o.name, "inputs": o.inputs,
			"output": o.output, "call": o.call})
	}
	worker := map[string]any{"language": "go", "pid": os.Getpid()}
	for k, v := range t.build {
		worker[k] = v
	}
	return map[string]any{
		"type": "hello", "protocol": protocolVersion,
		"target": map[string]any{
			"name": t.name, "version": t.version, "description": t.description,
			"convention": t.convention, "dtypes": t.dtypes, "ops": ops,
		},
		"worker": worker,
	}
}

// ---------------------------------------------------------------------------------------------
// Frames

// encode writes one message: "LVWP", the header length (u32 LE), the JSON header (its "nbytes"
// set to the payload's length), the payload.
func encode(header map[string]any, payload []byte) []byte {
	header["nbytes"] = len(payload)
	var text bytes.Buffer
	enc := json.NewEncoder(&text)
	enc.SetEscapeHTML(false)
	if err := enc.Encode(header); err != nil {
		// Only a NaN or an infinity could get here (seconds is finite): a bug of the driver.
		panic(fmt.Sprintf("cannot encode a header: %v", err))
	}
	body := bytes.TrimRight(text.Bytes(), "\n")
	out := make([]byte, 0, 8+len(body)+len(payload))
	out = append(out, magic...)
	out = binary.LittleEndian.AppendUint32(out, uint32(len(body)))
	out = append(out, body...)
	return append(out, payload...)
}

// errEOF is end of input before the first byte of a message: a clean shutdown.
var errEOF = errors.New("end of input")

// malformed is a stream that is not well-formed messages: it is out of sync.
type malformed struct{ why string }

func (m malformed) Error() string { return m.why }

func bad(format string, args ...any) error { return malformed{fmt.Sprintf(format, args...)} }

// showBytes writes bytes as Python's repr of bytes does for printable ASCII (b'...'), at most
// 200 of them.
func showBytes(b []byte) string {
	if len(b) > 200 {
		b = b[:200]
	}
	var s strings.Builder
	s.WriteString("b'")
	for _, c := range b {
		if c >= 0x20 && c < 0x7f && c != '\\' && c != '\'' {
			s.WriteByte(c)
		} else {
			fmt.Fprintf(&s, "\\x%02x", c)
		}
	}
	s.WriteString("'")
	return s.String()
}

// readFull reads len(buf) bytes unless the input ends first; it returns how many it read.
func readFull(r io.Reader, buf []byte) (int, error) {
	n, err := io.ReadFull(r, buf)
	if err == io.EOF || err == io.ErrUnexpectedEOF {
		return n, nil
	}
	if err != nil {
		return n, bad("cannot read the input: %v", err)
	}
	return n, nil
}

// intField is the value of an integer field (a JSON integer literal: not 1.0, not 1e3, not a
// bool); ok false otherwise.
func intField(v any) (int64, bool) {
	num, isNum := v.(json.Number)
	if !isNum || strings.ContainsAny(string(num), ".eE") {
		return 0, false
	}
	k, err := strconv.ParseInt(string(num), 10, 64)
	return k, err == nil
}

// jsonText is the JSON text of a value read by the decoder (json.Number as its literal).
func jsonText(v any) string {
	b, err := json.Marshal(v)
	if err != nil {
		return fmt.Sprintf("%v", v)
	}
	return string(b)
}

// readMessage reads one message; the header must be a JSON object with a string "type" and an
// integer "nbytes" ≥ 0, as PROTOCOL.md says.
func readMessage(r io.Reader) (map[string]any, []byte, error) {
	prefix := make([]byte, 8)
	got, err := readFull(r, prefix)
	if err != nil {
		return nil, nil, err
	}
	if got == 0 {
		return nil, nil, errEOF
	}
	if got < 8 {
		return nil, nil, bad("stream ended after %d of 8 bytes", got)
	}
	if !bytes.Equal(prefix[:4], magic) {
		return nil, nil, bad("expected the magic b'LVWP' at the start of a message, got %s",
			showBytes(prefix))
	}
	length := binary.LittleEndian.Uint32(prefix[4:])
	if length < 2 || length > maxHeaderBytes {
		return nil, nil, bad("header length %d outside 2..%d", length, maxHeaderBytes)
	}
	raw := make([]byte, length)
	if got, err = readFull(r, raw); err != nil {
		return nil, nil, err
	} else if got < len(raw) {
		return nil, nil, bad("stream ended inside a message")
	}
	if !utf8.Valid(raw) {
		return nil, nil, bad("header is not UTF-8 JSON: %s", showBytes(raw))
	}
	var value any
	dec := json.NewDecoder(bytes.NewReader(raw))
	dec.UseNumber()
	if err := dec.Decode(&value); err != nil {
		return nil, nil, bad("header is not UTF-8 JSON (%v): %s", err, showBytes(raw))
	}
	if _, err := dec.Token(); err != io.EOF {
		return nil, nil, bad("header is not UTF-8 JSON (data after the JSON value): %s",
			showBytes(raw))
	}
	header, isObject := value.(map[string]any)
	if !isObject {
		return nil, nil, bad("header must be a JSON object, got %s", showBytes(raw))
	}
	if _, isString := header["type"].(string); !isString {
		return nil, nil, bad("header has no string field 'type': %s", showBytes(raw))
	}
	nbytes, ok := intField(header["nbytes"])
	if !ok || nbytes < 0 {
		got := "nothing"
		if v, present := header["nbytes"]; present {
			got = jsonText(v)
		}
		return nil, nil, bad("header field 'nbytes' must be a non-negative integer, got %s", got)
	}
	if nbytes > maxPayloadBytes {
		return nil, nil, bad("message announces %d payload bytes, more than the %d accepted",
			nbytes, maxPayloadBytes)
	}
	// Read in pieces, so that a large announcement followed by nothing allocates little.
	var payload bytes.Buffer
	if k, err := io.CopyN(&payload, r, nbytes); err == io.EOF || k < nbytes {
		return nil, nil, bad("stream ended inside a message")
	} else if err != nil {
		return nil, nil, bad("cannot read the input: %v", err)
	}
	return header, payload.Bytes(), nil
}

// ---------------------------------------------------------------------------------------------
// Calls

func errorReply(id any, kind, message string) map[string]any {
	return map[string]any{"type": "error", "id": id, "kind": kind, "message": message}
}

// runPoints runs f on every point. The payload is the op's input arrays back to back, each
// n × size. A point the library refuses (an error or a panic) gets NaN outputs, which the
// harness counts as a failure, and the first few reasons go to stderr. It returns the output
// bytes and the seconds spent in the op.
func runPoints(o *op, n int, payload []byte) ([]byte, float64) {
	values := make([]float64, len(payload)/8)
	for i := range values {
		values[i] = math.Float64frombits(binary.LittleEndian.Uint64(payload[8*i:]))
	}
	offsets := make([]int, len(o.inputs))
	offset := 0
	for k, s := range o.inputs {
		offsets[k] = offset
		offset += n * s
	}
	m := o.output
	out := make([]float64, n*m)
	args := make([][]float64, len(o.inputs))
	label := o.group + "." + o.name
	refused := 0
	start := time.Now()
	for i := 0; i < n; i++ {
		for k, s := range o.inputs {
			args[k] = values[offsets[k]+i*s : offsets[k]+(i+1)*s]
		}
		row := out[i*m : (i+1)*m]
		why := callPoint(o.f, args, row)
		if why == "" {
			continue
		}
		for j := range row {
			row[j] = math.NaN()
		}
		refused++
		if refused <= 3 {
			fmt.Fprintf(os.Stderr, "%s: point %d refused, output NaN: %s\n", label, i, why)
		}
	}
	seconds := time.Since(start).Seconds()
	if refused > 3 {
		fmt.Fprintf(os.Stderr, "%s: %d of %d points refused in all\n", label, refused, n)
	}
	bytesOut := make([]byte, 0, 8*len(out))
	for _, v := range out {
		bytesOut = binary.LittleEndian.AppendUint64(bytesOut, math.Float64bits(v))
	}
	return bytesOut, seconds
}

// callPoint calls f on one point: "" when it answered, else why it did not.
func callPoint(f pointFn, args [][]float64, row []float64) (why string) {
	defer func() {
		if p := recover(); p != nil {
			why = fmt.Sprintf("panicked: %v", p)
		}
	}()
	if err := f(args, row); err != nil {
		return err.Error()
	}
	return ""
}

// answer is the reply to one call: a result or an error header, and its payload.
func answer(t *target, header map[string]any, payload []byte) (map[string]any, []byte) {
	id := header["id"]
	if _, ok := intField(id); !ok {
		return errorReply(id, "bad_request",
			"call field 'id' must be an integer, got "+jsonText(id)), nil
	}
	fail := func(kind, format string, args ...any) (map[string]any, []byte) {
		return errorReply(id, kind, fmt.Sprintf(format, args...)), nil
	}
	group, okGroup := header["group"].(string)
	name, okOp := header["op"].(string)
	if !okGroup || !okOp {
		return fail("bad_request", "call needs string fields 'group' and 'op'")
	}
	dtype, _ := header["dtype"].(string)
	if dtype != "float64" && dtype != "float32" {
		got := "nothing"
		if v, present := header["dtype"]; present {
			got = jsonText(v)
		}
		return fail("bad_request", "call field 'dtype' = %s; expected one of float64, float32", got)
	}
	n64, ok := intField(header["n"])
	if !ok || n64 < 0 {
		got := "nothing"
		if v, present := header["n"]; present {
			got = jsonText(v)
		}
		return fail("bad_request", "call field 'n' must be a non-negative integer, got %s", got)
	}
	o := t.find(group, name)
	if o == nil {
		return fail("unsupported", "target '%s' does not offer %s.%s", t.name, group, name)
	}
	supported := false
	for _, d := range t.dtypes {
		supported = supported || d == dtype
	}
	if !supported {
		return fail("unsupported", "target '%s' does not support %s (supports %s)", t.name,
			dtype, strings.Join(t.dtypes, ", "))
	}
	declared := make([]string, len(o.inputs))
	for k, s := range o.inputs {
		declared[k] = strconv.Itoa(s)
	}
	takes := "[" + strings.Join(declared, ", ") + "]"
	sizes, isList := header["sizes"].([]any)
	sizesOK := isList && len(sizes) == len(o.inputs)
	for k := 0; sizesOK && k < len(sizes); k++ {
		s, isInt := intField(sizes[k])
		sizesOK = isInt && s == int64(o.inputs[k])
	}
	if !sizesOK {
		got := "nothing"
		if v, present := header["sizes"]; present {
			got = jsonText(v)
		}
		return fail("bad_request", "call field 'sizes' = %s; %s.%s takes %s", got, group, name,
			takes)
	}
	floats := 0
	for _, s := range o.inputs {
		floats += s
	}
	// n × floats × 8 without overflow: n ≤ 2^63 / (floats × 8) is checked first.
	need := "more than can be addressed"
	fits := n64 <= math.MaxInt64/int64(8*floats)
	if fits {
		need = strconv.FormatInt(n64*int64(8*floats), 10)
	}
	if !fits || need != strconv.Itoa(len(payload)) {
		return fail("bad_request", "payload has %d bytes; n = %d points of sizes %s in %s need %s",
			len(payload), n64, takes, dtype, need)
	}
	out, seconds := runPoints(o, int(n64), payload)
	return map[string]any{"type": "result", "id": id, "dtype": dtype, "n": n64, "m": o.output,
		"seconds": seconds}, out
}

// ---------------------------------------------------------------------------------------------
// Serving

// channel returns private duplicates of fds 0 and 1 for the protocol, then points fd 1 at
// stderr and fd 0 at /dev/null, so that a library that prints or reads cannot corrupt it.
func channel() (*os.File, *os.File, error) {
	in, err := syscall.Dup(0)
	if err != nil {
		return nil, nil, err
	}
	out, err := syscall.Dup(1)
	if err != nil {
		return nil, nil, err
	}
	null, err := os.Open(os.DevNull)
	if err != nil {
		return nil, nil, err
	}
	if err := syscall.Dup3(int(null.Fd()), 0, 0); err != nil {
		return nil, nil, err
	}
	if err := syscall.Dup3(2, 1, 0); err != nil {
		return nil, nil, err
	}
	null.Close()
	return os.NewFile(uintptr(in), "protocol-in"), os.NewFile(uintptr(out), "protocol-out"), nil
}

func send(w *bufio.Writer, header map[string]any, payload []byte) error {
	if _, err := w.Write(encode(header, payload)); err != nil {
		return err
	}
	return w.Flush()
}

// serve serves t until shutdown or end of input; it returns the exit status.
func serve(t *target) int {
	inFile, outFile, err := channel()
	if err != nil {
		fmt.Fprintf(os.Stderr, "cannot set up the protocol streams: %v\n", err)
		return exitFatal
	}
	in := bufio.NewReaderSize(inFile, 1<<16)
	out := bufio.NewWriterSize(outFile, 1<<16)
	if send(out, t.hello(), nil) != nil {
		return exitFatal
	}
	for {
		header, payload, err := readMessage(in)
		if err == errEOF {
			return 0
		}
		if err != nil {
			fatal := map[string]any{"type": "fatal",
				"message": "malformed message from the harness: " + err.Error()}
			_ = send(out, fatal, nil)
			return exitFatal
		}
		var reply map[string]any
		var data []byte
		switch kind := header["type"].(string); kind {
		case "shutdown":
			return 0
		case "call":
			reply, data = answer(t, header, payload)
		default:
			reply = errorReply(header["id"], "bad_request",
				fmt.Sprintf("unknown message type %s; expected call or shutdown", jsonText(kind)))
		}
		if send(out, reply, data) != nil {
			return 0 // the harness has gone away: nobody is left to tell
		}
	}
}
