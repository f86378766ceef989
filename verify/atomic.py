"""Atomic file writes (see ``reference.atomic``): nothing written is ever half a file."""

from reference.atomic import write_bytes, write_text

__all__ = ["write_bytes", "write_text"]
