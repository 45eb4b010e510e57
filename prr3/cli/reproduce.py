"""The ``reproduce`` command: the notebooks run again with papermill (:mod:`prr3.reproduce`)."""
from __future__ import annotations

from .registry import command

__all__ = []  # nothing but the command, reached through prr3.cli.COMMANDS


def _reproduce_arguments(q):
    q.add_argument("--out", default=None,
                   help="write notebooks, figures and tables under this folder (required with -p)")
    q.add_argument("-p", "--parameter", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                   help="override a notebook parameter (repeatable; needs --out)")
    q.add_argument("--only", nargs="+", default=None, help="run only these notebooks (name prefixes)")
    from ..arch import names
    q.add_argument("--arch", choices=names(), default="3-PRR", metavar="{" + ",".join(names()) + "}",
                   help="run the paper's chapters (notebooks 01-06) for this architecture, with its own "
                        "design (-p its parameters); needs --out (default 3-PRR, the paper's)")


@command("reproduce", "run the notebooks with papermill; regenerate figures and tables", _reproduce_arguments)
def _cmd_reproduce(a):
    from ..reproduce import reproduce
    return reproduce(out=a.out, parameters=a.parameter, only=a.only, arch=a.arch)
