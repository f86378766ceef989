"""A target whose operations fail in every way a library under test can (for the worker tests).

SO3.exp is correct; each other op misbehaves as its name in FAULTS says.
"""

import ctypes
import os
import sys
import time

import numpy as np

from verify.targets import Target
from verify.targets.specimens import careful

target = Target("faulty", "0.1", dtypes=("float64", "float32"))
target.add("SO3", "exp", careful.careful.ops[("SO3", "exp")])

FAULTS = {
    "abort": ("SO3", "log"),
    "segfault": ("SO3", "adjoint"),
    "hang": ("SO3", "jl"),
    "raise": ("SO3", "jr"),
    "wrong_shape": ("SO3", "jl_inv"),
    "prints": ("SO3", "jr_inv"),
    "not_an_array": ("SO3", "inverse"),
    "exit": ("SO3", "act"),
    "echo": ("SE3", "inverse"),
}


@target.op(*FAULTS["abort"])
def _abort(r):
    os.abort()


@target.op(*FAULTS["segfault"])
def _segfault(r):
    ctypes.string_at(0)  # reads address 0: SIGSEGV


@target.op(*FAULTS["hang"])
def _hang(phi):
    time.sleep(120)


@target.op(*FAULTS["raise"])
def _raise(phi):
    raise ValueError("the library under test gave up")


@target.op(*FAULTS["wrong_shape"])
def _wrong_shape(phi):
    return np.zeros((len(phi), 8), dtype=phi.dtype)


@target.op(*FAULTS["prints"])
def _prints(phi):
    print("library chatter on sys.stdout")
    sys.stdout.flush()
    os.write(1, b"LVWP\xff\xff\xff\xff raw garbage on fd 1\n")
    return np.tile(np.eye(3, dtype=phi.dtype).ravel(), (len(phi), 1))


@target.op(*FAULTS["not_an_array"])
def _not_an_array(r):
    return "a string"


@target.op(*FAULTS["exit"])
def _exit(r, p):
    sys.exit(3)


@target.op(*FAULTS["echo"])
def _echo(x):
    return x.copy()  # not a fault: shows the transport is bit-exact


def make_target():
    """A factory: resolve_target calls it."""
    return Target("made", "1")


not_a_target = 42
