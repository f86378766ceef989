"""The harness side of the worker protocol: start a worker, call it, survive its failures.

``WorkerClient(spec)`` starts ``python -m verify.worker spec`` (through ``module_argv``, which
keeps the working directory last on the worker's path; ``python=`` picks another interpreter;
lieverify need not be installed there: the worker's PYTHONPATH gets a private directory holding
lieverify's own two packages and nothing else, ``worker_path()``, so the other interpreter
imports its own numpy and libraries, never this environment's), or runs any argv speaking
PROTOCOL.md. ``call`` returns a ``CallResult``: the output array, or a failure kind and a
message. After a crash, a timeout or a malformed message the worker is killed and the next call
starts a fresh one. POSIX only (select on pipes).
"""

from __future__ import annotations

import atexit
import collections
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from verify import dispatch
from verify.errors import UserError
from verify.targets.base import TargetError, TargetInfo, TargetInputError
from verify.targets.resolve import resolve_target
from verify.worker.protocol import (
    ITEMSIZE,
    PROTOCOL_VERSION,
    ProtocolError,
    as_payload,
    encode,
    encode_parts,
    from_bytes,
    read_message,
)

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
"""The directory holding the ``verify`` and ``reference`` packages: the checkout, or the
site-packages of the environment lieverify is installed in (never put on a worker's path)."""

WORKER_PACKAGES = ("reference", "verify")
"""What a worker (or an autodiff child) imports from lieverify: the contract (``reference.ops``,
``reference.conventions``), the worker, the targets and adapters. Their worker-side modules need
only the standard library and numpy."""

FAILURE_KINDS = (
    "unsupported",  # the target does not offer the op or dtype (no round trip)
    "exception",  # the library raised; the worker stays alive
    "bad_request",  # the worker rejected the call
    "bad_output",  # the op returned something that is not a 2-d float array
    "wrong_shape",  # a result of another shape or dtype than the op's
    "crash",  # the worker died (signal, exit) or could not be restarted
    "timeout",  # no reply within the per-batch timeout; the worker was killed
    "malformed",  # bytes that are not a protocol message; the worker was killed
)

STDERR_TAIL_BYTES = 8192


class WorkerError(Exception):
    """The worker process cannot be used."""


class WorkerStartError(WorkerError, UserError):
    """The worker did not complete a valid handshake; the message says why."""


@dataclass(frozen=True)
class CallResult:
    """The outcome of one batch: ``output`` (n, m) when ``ok``, else ``kind`` and ``failure``."""

    group: str
    op: str
    dtype: str
    n: int
    output: np.ndarray | None
    kind: str
    failure: str | None
    seconds: float
    worker_seconds: float | None = None
    times: tuple[float, ...] | None = None
    """With ``repeat``: each run's seconds as the worker timed them."""

    @property
    def ok(self) -> bool:
        return self.kind == "ok"


class _Failed(Exception):
    def __init__(self, kind: str, message: str, kill: bool) -> None:
        super().__init__(message)
        self.kind, self.kill = kind, kill


_F_SETPIPE_SZ = 1031  # Linux fcntl: set a pipe's capacity
PIPE_BYTES = 1 << 20


def _widen_pipe(fd: int) -> None:
    """Give a pipe 1 MiB of capacity where the system allows it (Linux; the default 64 KiB
    cost a wake-up of both processes per 64 KiB of a batch), else leave it as it is."""
    try:
        import fcntl

        fcntl.fcntl(fd, _F_SETPIPE_SZ, PIPE_BYTES)
    except (ImportError, OSError):
        pass


class _Process:
    """One worker process: its pipes, a stderr tail, deadline-bound reads and writes."""

    def __init__(self, argv: list[str], env: dict[str, str], cwd: str | None) -> None:
        self.argv = argv
        try:
            self.popen = subprocess.Popen(
                argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                env=env, cwd=cwd, bufsize=0, start_new_session=True,
            )
        except OSError as exc:
            raise WorkerStartError(f"cannot start worker {command_line(argv)!r}: "
                                   f"{exc}") from None
        self._finalizer = weakref.finalize(self, _kill, self.popen)
        self._tail: collections.deque[bytes] = collections.deque()
        self._tail_bytes = 0
        self._lock = threading.Lock()
        self._drain = threading.Thread(target=self._read_stderr, daemon=True)
        self._drain.start()
        self._in = self.popen.stdin.fileno()
        self._out = self.popen.stdout.fileno()
        for fd in (self._in, self._out):
            _widen_pipe(fd)
        os.set_blocking(self._in, False)
        self._buffer = bytearray()

    def _read_stderr(self) -> None:
        stream = self.popen.stderr
        while True:
            chunk = stream.read1(65536) if hasattr(stream, "read1") else stream.read(65536)
            if not chunk:
                return
            with self._lock:
                self._tail.append(chunk)
                self._tail_bytes += len(chunk)
                while self._tail_bytes - len(self._tail[0]) > STDERR_TAIL_BYTES:
                    self._tail_bytes -= len(self._tail.popleft())

    def stderr_tail(self, limit: int = 2000) -> str:
        with self._lock:
            text = b"".join(self._tail).decode("utf-8", "replace")
        text = text[-limit:].strip()
        return text

    def write(self, data, deadline: float) -> None:
        """Write ``data`` (bytes, or a sequence of buffers written in turn without joining
        them: a batch's inputs go out of their own arrays)."""
        for part in ([data] if isinstance(data, (bytes, bytearray, memoryview)) else data):
            self._write(part, deadline)

    def _write(self, data, deadline: float) -> None:
        view = memoryview(data)
        view = view.cast("B") if view.nbytes else memoryview(b"")
        while view:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError
            _, ready, _ = select.select([], [self._in], [], remaining)
            if not ready:
                continue
            try:
                written = os.write(self._in, view[: 1 << 20])
            except BlockingIOError:
                continue
            view = view[written:]

    def read_exact(self, n: int, deadline: float):
        """Exactly ``n`` bytes: those already read ahead, then read straight into one buffer
        (a payload is never assembled from chunks)."""
        if len(self._buffer) >= n:
            data = bytes(self._buffer[:n])
            del self._buffer[:n]
            return data
        out = bytearray(n)
        view = memoryview(out)
        have = len(self._buffer)
        view[:have] = self._buffer
        self._buffer = bytearray()
        while have < n:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self._buffer = bytearray(view[:have])
                raise TimeoutError
            ready, _, _ = select.select([self._out], [], [], remaining)
            if not ready:
                continue
            got = os.readv(self._out, [view[have:]])
            if not got:
                if have:
                    raise ProtocolError(f"stream ended after {have} of {n} bytes")
                raise EOFError
            have += got
        return out

    def receive(self, deadline: float, max_payload: int | None = None):
        return read_message(lambda n: self.read_exact(n, deadline), max_payload)

    def settle(self, wait: float = 1.0) -> None:
        """Let the stderr reader catch the last words of a worker that has exited."""
        if self.popen.poll() is not None:
            self._drain.join(wait)
        else:
            time.sleep(0.05)

    def alive(self) -> bool:
        return self.popen.poll() is None

    def exit_description(self, wait: float = 2.0) -> str:
        try:
            code = self.popen.wait(wait)
        except subprocess.TimeoutExpired:
            return "closed its output but is still running"
        if code < 0:
            try:
                name = signal.Signals(-code).name
            except ValueError:
                name = f"signal {-code}"
            return f"died with {name}"
        return f"exited with status {code}"

    def kill(self) -> None:
        _kill(self.popen)
        self._drain.join(1.0)

    def shutdown(self, grace: float = 5.0) -> None:
        try:
            self.write(encode({"type": "shutdown"}), time.monotonic() + grace)
            self.popen.stdin.close()
            self.popen.wait(grace)
        except (OSError, ValueError, TimeoutError, subprocess.TimeoutExpired):
            pass
        self.kill()


def _kill(popen: subprocess.Popen) -> None:
    if popen.poll() is None:
        popen.kill()
        try:
            popen.wait(5)
        except subprocess.TimeoutExpired:
            pass
    for stream in (popen.stdin, popen.stdout, popen.stderr):
        try:
            if stream is not None:
                stream.close()
        except OSError:
            pass


class WorkerClient:
    """A worker serving one target: ``info`` from its handshake, ``call`` for each batch.

    ``target`` is a target spec (run as ``python -m verify.worker SPEC`` under ``python``,
    default this interpreter) or an argv list for a worker in any language. ``timeout`` bounds
    each batch in seconds, ``start_timeout`` the handshake. Use as a context manager, or call
    ``close``.
    """

    def __init__(
        self,
        target: str | Sequence[str],
        *,
        python: str | None = None,
        timeout: float = 60.0,
        start_timeout: float = 60.0,
        env: dict[str, str] | None = None,
        cwd: str | None = None,
    ) -> None:
        if isinstance(target, str):
            self.spec: str | None = target
            self.argv = module_argv(python or sys.executable, "verify.worker",
                                    _absolute(target))
        else:
            if python is not None:
                raise ValueError("python= applies to a target spec, not to an argv worker")
            self.spec = None
            self.argv = [str(a) for a in target]
            if not self.argv:
                raise ValueError("empty worker argv")
        self.timeout = float(timeout)
        self.start_timeout = float(start_timeout)
        self._env = child_env(env)
        self._cwd = cwd
        self._process: _Process | None = None
        self._next_id = 0
        self.info: TargetInfo | None = None
        self.worker: dict = {}
        self.features: frozenset[str] = frozenset()
        self.starts = 0
        self.start()

    @classmethod
    def for_target(cls, spec: str, **options) -> WorkerClient:
        """Start a worker for ``spec``: a driver target (``verify.drivers``) runs its program;
        any other spec runs in the interpreter its Target names (``Target.python``)."""
        from verify.drivers import drivers

        driver = drivers().get(spec.strip()) if isinstance(spec, str) else None
        if driver is not None:
            if options.get("python") is not None:
                raise ValueError(f"driver target {spec!r} is a program; python= does not apply")
            options.pop("python", None)
            client = cls(driver.argv(), **options)
            client.spec = spec
            return client
        if options.get("python") is None:
            from verify.targets.libs import adapters

            adapter = adapters().get(spec.strip()) if isinstance(spec, str) else None
            # a library adapter names its interpreter without being built here, so the
            # library (jax, torch, …) is imported only in the worker
            options["python"] = (adapter.python() if adapter is not None
                                 else resolve_target(spec).python)
        return cls(spec, **options)

    @property
    def restarts(self) -> int:
        return max(0, self.starts - 1)

    @property
    def pid(self) -> int | None:
        return self._process.popen.pid if self._process is not None else None

    def __enter__(self) -> WorkerClient:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        name = self.info.name if self.info else "?"
        return f"WorkerClient({name!r}, argv={command_line(self.argv)!r}, starts={self.starts})"

    def _label(self) -> str:
        return f"target {self.spec!r}" if self.spec else f"worker {command_line(self.argv)!r}"

    def start(self) -> TargetInfo:
        """(Re)start the worker and check its handshake; ``WorkerStartError`` says what failed."""
        self._stop()
        process = _Process(self.argv, self._env, self._cwd)
        self.starts += 1
        try:
            info, worker, features = self._handshake(process)
        except WorkerStartError:
            process.kill()
            raise
        if self.info is not None and info != self.info:
            process.kill()
            raise WorkerStartError(f"{self._label()}: the restarted worker declares a different "
                                   f"target ({info.name} {info.version}) than before "
                                   f"({self.info.name} {self.info.version})")
        worker = {**worker, "dispatch": dispatch.signature(worker, self._env)}
        self._process, self.info, self.worker, self.features = process, info, worker, features
        return info

    def offers(self, feature: str) -> bool:
        """Whether the worker speaks the optional protocol feature (its hello's ``features``)."""
        return feature in self.features

    def _handshake(self, process: _Process):
        label = self._label()
        deadline = time.monotonic() + self.start_timeout
        try:
            header, _ = process.receive(deadline, max_payload=0)
        except TimeoutError:
            raise WorkerStartError(f"{label}: no handshake within {self.start_timeout:g} s"
                                   f"{_tail(process)}") from None
        except EOFError:
            raise WorkerStartError(f"{label}: the worker {process.exit_description()} before "
                                   f"its handshake{_tail(process)}") from None
        except ProtocolError as exc:
            raise WorkerStartError(f"{label}: malformed handshake: {exc}{_tail(process)}"
                                   ) from None
        if header["type"] == "fatal":
            raise WorkerStartError(f"{label}: the worker could not start: "
                                   f"{header.get('message')}")
        if header["type"] != "hello":
            raise WorkerStartError(f"{label}: malformed handshake: expected a 'hello' message, "
                                   f"got {header['type']!r}")
        version = header.get("protocol")
        if version != PROTOCOL_VERSION:
            raise WorkerStartError(f"{label}: the worker speaks protocol version {version!r}; "
                                   f"this harness speaks {PROTOCOL_VERSION}")
        try:
            info = TargetInfo.from_dict(header.get("target"))
        except TargetError as exc:
            raise WorkerStartError(f"{label}: malformed handshake: {exc}") from None
        worker = header.get("worker")
        features = header.get("features")
        features = frozenset(f for f in features if isinstance(f, str)) \
            if isinstance(features, list) else frozenset()
        return info, worker if isinstance(worker, dict) else {}, features

    def call(self, group: str, op: str, inputs: Sequence[np.ndarray],
             dtype: str = "float64", repeat: int = 1) -> CallResult:
        """Run one batch: ``inputs`` are (n, size) arrays in the op's input order. ``repeat``
        > 1 (a worker that ``offers("repeat")``): the worker runs the op that many times on the
        inputs sent once, and ``times`` holds each run's seconds; the output is the last run's."""
        start = time.monotonic()
        info = self.info
        assert info is not None
        if repeat != 1 and not self.offers("repeat"):
            raise ValueError(f"{self._label()} does not offer 'repeat'; call it {repeat} times")

        def result(kind, failure=None, output=None, worker_seconds=None, n=-1, times=None):
            return CallResult(group, op, dtype, n, output, kind, failure,
                              time.monotonic() - start, worker_seconds, times)

        if (group, op) not in info.ops:
            return result("unsupported", f"{info.name} does not offer {group}.{op}")
        if dtype not in info.dtypes:
            return result("unsupported", f"{info.name} does not support {dtype} "
                                         f"(supports {', '.join(info.dtypes)})")
        sig = info.ops[(group, op)]
        n = _check_inputs(group, op, inputs, sig.inputs)
        inputs = [_exactly(a, dtype, f"{group}.{op} input {i}") for i, a in enumerate(inputs)]
        if self._process is None or not self._process.alive():
            try:
                self.start()
            except WorkerStartError as exc:
                return result("crash", f"the worker could not be restarted: {exc}", n=n)
        process = self._process
        assert process is not None
        self._next_id += 1
        call_id = self._next_id
        payload = [as_payload(a, dtype) for a in inputs]
        header = {"type": "call", "id": call_id, "group": group, "op": op, "dtype": dtype,
                  "n": n, "sizes": list(sig.inputs)}
        if repeat != 1:
            header["repeat"] = repeat
        message = encode_parts(header, payload)
        expected = n * sig.output * ITEMSIZE[dtype]
        deadline = time.monotonic() + self.timeout
        try:
            try:
                process.write(message, deadline)
                header, data = process.receive(deadline, max_payload=4 * expected + (1 << 20))
            except TimeoutError:
                raise _Failed("timeout", f"no reply within {self.timeout:g} s; the worker was "
                                         f"killed", kill=True) from None
            except (EOFError, BrokenPipeError):
                raise _Failed("crash", f"the worker {process.exit_description()} during "
                                       f"{group}.{op} (n = {n}){_tail(process)}",
                              kill=True) from None
            except ProtocolError as exc:
                raise _Failed("malformed", f"malformed reply: {exc}; the worker was killed"
                                           f"{_tail(process)}", kill=True) from None
            output, worker_seconds = self._reply(header, data, call_id, n, sig.output, dtype)
        except _Failed as failure:
            if failure.kill:
                process.kill()
            return result(failure.kind, str(failure), n=n)
        times = header.get("times") if repeat != 1 else None
        if times is not None and not (isinstance(times, list) and len(times) == repeat and all(
                isinstance(t, (int, float)) and not isinstance(t, bool) and t >= 0
                for t in times)):
            process.kill()
            return result("malformed", f"result field 'times' = {str(times)[:200]}; expected "
                                       f"{repeat} non-negative seconds; the worker was killed",
                          n=n)
        return result("ok", output=output, worker_seconds=worker_seconds, n=n,
                      times=tuple(times) if times is not None else None)

    def _reply(self, header, data, call_id, n, m, dtype):
        kind = header["type"]
        if kind == "fatal":
            raise _Failed("crash", f"the worker stopped: {header.get('message')}", kill=True)
        if header.get("id") != call_id:
            raise _Failed("malformed", f"reply {kind!r} has id {header.get('id')!r}, expected "
                                       f"{call_id}; the worker was killed", kill=True)
        if kind == "error":
            err = header.get("kind")
            err = err if err in ("exception", "unsupported", "bad_request", "bad_output") \
                else "exception"
            message = str(header.get("message"))
            tb = header.get("traceback")
            if isinstance(tb, str) and tb.strip():
                message += "\n" + tb.strip()[-2000:]
            raise _Failed(err, message, kill=False)
        if kind != "result":
            raise _Failed("malformed", f"unexpected reply type {kind!r}; the worker was killed",
                          kill=True)
        rows, cols, got = header.get("n"), header.get("m"), header.get("dtype")
        if not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0
                   for v in (rows, cols)) or got not in ITEMSIZE:
            raise _Failed("malformed", f"result header has n = {rows!r}, m = {cols!r}, dtype = "
                                       f"{got!r}; the worker was killed", kill=True)
        if len(data) != rows * cols * ITEMSIZE[got]:
            raise _Failed("malformed", f"result of {rows}×{cols} {got} carries {len(data)} "
                                       f"bytes; the worker was killed", kill=True)
        if (rows, cols, got) != (n, m, dtype):
            raise _Failed("wrong_shape", f"returned shape ({rows}, {cols}) {got}, expected "
                                         f"({n}, {m}) {dtype}", kill=False)
        seconds = header.get("seconds")
        return from_bytes(data, dtype, n, m), seconds if isinstance(seconds, float) else None

    def stderr_tail(self) -> str:
        return self._process.stderr_tail() if self._process is not None else ""

    def _stop(self) -> None:
        if self._process is not None:
            self._process.kill()
            self._process = None

    def close(self) -> None:
        """Ask the worker to shut down (end of input), then make sure it is gone."""
        if self._process is not None:
            self._process.shutdown()
            self._process = None


def _check_inputs(group, op, inputs, sizes) -> int:
    if len(inputs) != len(sizes):
        raise TargetInputError(f"{group}.{op} takes {len(sizes)} input array(s), "
                               f"got {len(inputs)}")
    n = None
    for i, (array, size) in enumerate(zip(inputs, sizes)):
        shape = np.shape(array)
        if len(shape) != 2 or shape[1] != size or (n is not None and shape[0] != n):
            raise TargetInputError(f"{group}.{op} input {i} must have shape "
                                   f"({'n' if n is None else n}, {size}), got {shape}")
        n = shape[0]
    return int(n or 0)


def _exactly(array, dtype: str, where: str) -> np.ndarray:
    """``array`` in ``dtype``, refusing to round: the reference answers for the exact input."""
    converted = np.asarray(array, dtype=dtype)
    original = np.asarray(array)
    if original.dtype != converted.dtype:
        same = (converted == original) | (np.isnan(converted) & np.isnan(original))
        if not np.all(same):
            raise TargetInputError(f"{where} has dtype {original.dtype} with values not exactly "
                                   f"representable in {dtype}; round the samples first")
    return converted


def _tail(process: _Process) -> str:
    process.settle()
    tail = process.stderr_tail()
    return f"\nworker stderr (last lines):\n{tail}" if tail else ""


def _absolute(spec: str) -> str:
    """A ``path/to/file.py:object`` spec with the path made absolute (the worker's cwd may
    differ); other specs unchanged."""
    where, sep, attr = spec.strip().rpartition(":")
    if sep and (where.endswith(".py") or "/" in where) and os.path.isfile(where):
        return f"{os.path.abspath(where)}:{attr}"
    return spec


_WORKER_PATH: str | None = None


def worker_path() -> str:
    """A private directory (one per process, removed at exit) holding only lieverify's own
    packages, as links to them (``WORKER_PACKAGES``; copies where links cannot be made).

    It goes first on a worker's PYTHONPATH instead of ``REPO_ROOT``: from a wheel ``REPO_ROOT``
    is this environment's whole site-packages, and a worker under another interpreter would
    import this environment's numpy (and every other library) instead of its own.
    """
    global _WORKER_PATH
    if _WORKER_PATH is not None and all(
            os.path.exists(os.path.join(_WORKER_PATH, name, "__init__.py"))
            for name in WORKER_PACKAGES):
        return _WORKER_PATH
    path = tempfile.mkdtemp(prefix="lieverify-worker-path-")
    atexit.register(shutil.rmtree, path, True)
    for name in WORKER_PACKAGES:
        source = os.path.join(REPO_ROOT, name)
        try:
            os.symlink(source, os.path.join(path, name), target_is_directory=True)
        except OSError:
            shutil.copytree(source, os.path.join(path, name),
                            ignore=shutil.ignore_patterns("__pycache__"))
    _WORKER_PATH = path
    return path


_BOOTSTRAP = ("import runpy, sys\n"
              "if sys.path[:1] == ['']:\n"
              "    sys.path.append(sys.path.pop(0))\n"
              "runpy.run_module(sys.argv.pop(1), run_name='__main__', alter_sys=True)\n")


def module_argv(python: str, module: str, *args: str) -> list[str]:
    """The argv that runs ``python -m module args`` with the working directory last on the
    child's ``sys.path``, not first: through ``-c``, whose '' entry is moved to the end before
    ``module``'s package is imported, so a user's ``verify/`` or ``numpy/`` folder in the
    working directory cannot shadow lieverify's packages or the interpreter's libraries, while
    a package of the repository that nothing installed (``import mylib``) still imports."""
    return [python, "-c", _BOOTSTRAP, module, *args]


def command_line(argv: Sequence[str]) -> str:
    """``argv`` as a person reads it: a ``module_argv`` as ``python -m module args``."""
    if len(argv) > 3 and argv[1:3] == ["-c", _BOOTSTRAP]:
        return " ".join([argv[0], "-m", *argv[3:]])
    return " ".join(argv)


def child_env(env: dict[str, str] | None = None) -> dict[str, str]:
    """``env`` (default this process's) with ``worker_path()`` first on PYTHONPATH."""
    child = dict(os.environ if env is None else env)
    paths = [worker_path()] + [p for p in child.get("PYTHONPATH", "").split(os.pathsep) if p]
    child["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
    return child

