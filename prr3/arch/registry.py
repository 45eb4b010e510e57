"""The registry of architectures: their names, and the architecture of a design.

It imports nothing: a design class asks it for its architecture, and each
architecture module adds itself with :func:`register`.
"""
from __future__ import annotations

__all__ = ["register", "get", "names", "architecture_of", "design_from"]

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


def design_from(arch: str, **parameters):
    """The design of architecture ``arch`` from a set of named parameters (mm) of every architecture.

    A notebook's ``parameters`` cell names the design parameters of all the architectures
    (``l`` of the 3-PRR, ``rho_min``, ``rho_max`` of the 3-RPR, ``l1``, ``l2`` of the 3-RRR);
    this takes those ``arch`` has and leaves the others, so that one cell serves every
    architecture.  A value ``None`` is the architecture's default (``L=None``: see the design).

    Examples
    --------
    >>> design_from("3-RRR", R=200.0, r=100.0, l=200.0, l1=150.0, l2=150.0, L=None).l1
    150.0
    """
    a = get(arch)
    kw = a.defaults()
    kw.update({k: v for k, v in parameters.items() if k in kw and v is not None})
    return a.design(**kw)
