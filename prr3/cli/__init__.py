"""The command line: ``python -m prr3 {pose,loci,index,fk,path,table1,isotropy,reproduce,html,atlas,pdf,app,compile} ...``.

A registry of subcommands (:mod:`.registry`: :func:`command`, the shared options, :func:`main`)
and one module per family of them (``pose``, ``loci``, ``reproduce``, ``article``, ``atlas``, ``kernels``),
each registering its commands when imported.  The top layer: it may import every layer below
(arch, engine, motion, analysis, atlas, plotting, article, explore) and the package root's
``checks``, ``errors``, ``files`` and ``reproduce``; what a command needs beyond the registry
is imported when it runs, so that starting the command line stays quick.
"""
from __future__ import annotations

from . import article, atlas, kernels, loci, pose, reproduce  # noqa: F401 - each registers its commands
from .loci import LOCI_BLOCK_SECONDS, compute_loci_interruptibly, table1_cost
from .registry import COMMANDS, Command, UsageError, add_design, arg, command, design, main

__all__ = ["main", "command", "COMMANDS", "Command", "arg", "add_design", "design", "UsageError",
           "compute_loci_interruptibly", "table1_cost", "LOCI_BLOCK_SECONDS"]

