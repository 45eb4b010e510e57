"""The registry of architectures: their names, and the architecture of a design.

It imports nothing: a design class asks it for its architecture, and each
architecture module adds itself with :func:`register`.
"""
from __future__ import annotations

__all__ = ["register", "get", "names", "architecture_of"]

_REGISTRY: dict = {}


def register(arch: Architecture) -> Architecture:
    """Add an architecture to the registry (the one line a new architecture module needs)."""
    if arch.name in _REGISTRY:
        raise ValueError(f"architecture {arch.name!r} is registered twice")
    _REGISTRY[arch.name] = arch
    return arch


def names() -> tuple:
    """The registered architectures' names, in registration order."""
    return tuple(_REGISTRY)


def get(name: str) -> Architecture:
    """The architecture called ``name`` (e.g. ``"3-RRR"``)."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ValueError(f"arch must be one of {', '.join(_REGISTRY)}, got {name!r}") from None


def architecture_of(design) -> Architecture:
    """The architecture of a design object (TypeError if it is not a prr3 design)."""
    arch = _REGISTRY.get(getattr(type(design), "ARCH", None))
    if arch is None or not isinstance(design, arch.design):
        raise TypeError(f"design must be a prr3 design ({', '.join(a.design.__name__ for a in _REGISTRY.values())}), "
                        f"got {type(design).__name__}")
    return arch
