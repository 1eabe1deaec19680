"""Hingeline: compare SHA, EMA and EHA flight-control actuation architectures in JSBSim.

The public API, small on purpose::

    import hingeline as hl
    arch = hl.architecture("ema")               # or "sha", "eha", "ideal", a TOML file
    flight = hl.fly("doublet", arch, alt_m=1000.0, mach=0.9)
    flight.log                                  # pandas DataFrame (docs/logs.md)
    flight.summary                              # Summary: peaks, energies, envelope
"""

import importlib

from .errors import FlightError, HingelineError

#: The public names and their modules, imported on first use (PEP 562): a command such as
#: ``hingeline replay`` or ``--help`` then loads neither JSBSim nor what it does not use,
#: and can start its helper processes before its own imports.
_LAZY = {"Architecture": "config", "ArchitectureSpec": "config", "architecture": "config",
         "load_config": "config", "fly": "cosim", "Flight": "records", "Summary": "records",
         "SURFACE_IDS": "surfaces", "surface": "surfaces", "surfaces": "surfaces"}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    try:  # a submodule, as ``import hingeline`` once loaded ``hingeline.config`` and others
        return importlib.import_module(f".{name}", __name__)
    except ModuleNotFoundError as e:
        if e.name != f"{__name__}.{name}":
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__version__ = "0.1.0"

__all__ = [
    "Architecture",
    "ArchitectureSpec",
    "Flight",
    "FlightError",
    "HingelineError",
    "SURFACE_IDS",
    "Summary",
    "__version__",
    "architecture",
    "fly",
    "load_config",
    "surface",
    "surfaces",
]
