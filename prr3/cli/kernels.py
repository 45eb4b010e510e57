"""The command that compiles the kernels ahead of their first use: ``compile``."""
from __future__ import annotations

import sys

from .registry import command

__all__ = []  # nothing but the command, reached through prr3.cli.COMMANDS


def _compile_arguments(q):
    from ..arch import names
    q.description = ("Compile every compiled kernel of the architectures (default: all) into numba's on-disk "
                     "cache, so that the first command of a fresh install loads machine code instead of "
                     "compiling it (about a minute on two cores).  make runs it after installing the "
                     "requirements; run it after a pip install of your own.  Already compiled kernels load in "
                     "a fraction of a second.")
    q.add_argument("--arch", choices=names(), nargs="+", default=None, metavar="ARCH",
                   help="only these architectures (" + ", ".join(names()) + ")")


@command("compile", "compile the kernels ahead of their first use (make does it after installing)",
         _compile_arguments)
def _cmd_compile(a):
    from ..analysis.warmup import compile_kernels
    secs = compile_kernels(a.arch, progress=lambda name: print(f"compile: {name} ...", file=sys.stderr,
                                                               flush=True))
    for name, s in secs.items():
        print(f"{name}: kernels ready in {s:.1f} s")
    return 0
