"""The compiled kernels of an architecture, generated on first use and cached on disk.

:func:`kernels` specialises the templates of :mod:`prr3.engine.posekernel`,
:mod:`prr3.engine.optimiser` and :mod:`prr3.engine.legarcs` with an architecture's
compiled ``leg`` and ``arc`` functions (:func:`prr3.engine.template.specialise`), once
per process and architecture; numba's disk cache keeps the machine code between processes.
"""
from __future__ import annotations

import sys
from types import SimpleNamespace

from . import legarcs, optimiser, posekernel
from .template import specialise

__all__ = ["kernels"]

_KERNELS: dict = {}


def kernels(arch) -> SimpleNamespace:
    """The compiled kernels of ``arch`` (a :class:`prr3.arch.Architecture`), by template name."""
    k = _KERNELS.get(arch.name)
    if k is None:
        tag = "".join(ch for ch in arch.name if ch.isalnum())
        k = specialise(tag, (posekernel, optimiser, legarcs),
                       {"LEG": arch.leg, "ARC": arch.arc, "ANGULAR": arch.angular_joints},
                       depends=(sys.modules[arch.module],) if arch.module else ())
        _KERNELS[arch.name] = k
    return k
