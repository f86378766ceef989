"""Worker processes: targets run behind a small language-neutral protocol (PROTOCOL.md).

The worker side (``verify.worker.server``, run as ``python -m verify.worker SPEC``) imports only
the standard library, numpy and the target. The harness side is ``WorkerClient``: it starts a
worker, reads its handshake, sends batches and turns every way a worker can fail (crash, hang,
exception, wrong shape, garbage) into a ``CallResult`` with a reason, restarting the worker for
the next call. The client is imported lazily so that the worker never loads it.
"""

from __future__ import annotations

_CLIENT_NAMES = ("CallResult", "WorkerClient", "WorkerError", "WorkerStartError")

__all__ = list(_CLIENT_NAMES)


def __getattr__(name: str):
    if name in _CLIENT_NAMES:
        from verify.worker import client

        return getattr(client, name)
    raise AttributeError(f"module 'verify.worker' has no attribute {name!r}")
