"""Where the JSBSim root (aircraft/, systems/, scripts/) and packaged data live.

In a source checkout the root is the repository root; an installed wheel carries a copy
under ``hingeline/jsbsim_root`` (see ``pyproject.toml``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from importlib import resources
from pathlib import Path

from .errors import HingelineError

_PKG = Path(__file__).resolve().parent
DATA_DIR = _PKG / "data"


def jsbsim_root() -> Path:
    """The built-in JSBSim root directory."""
    for cand in (_PKG.parents[1], _PKG / "jsbsim_root"):
        if (cand / "aircraft" / "delta-canard" / "delta-canard.xml").is_file():
            return cand
    raise HingelineError("built-in JSBSim root not found: expected aircraft/delta-canard/delta-canard.xml")


def data_file(name: str) -> Path:
    """A packaged data file (see ``data/SOURCES.md`` for where each comes from)."""
    p = Path(str(resources.files("hingeline") / "data" / name))
    if not p.is_file():
        raise HingelineError(f"packaged data file missing: {name}")
    return p


def data_table(name: str) -> dict:
    """A packaged CSV file as ``{column: numpy array}``: float64 where every value is a
    number, str otherwise.

    The csv module, not pandas: sizing an EMA or EHA reads the motor and pump catalogs in
    every sweep worker, which would otherwise import pandas (≈ 0.16 s of CPU) for 20 rows.
    """
    import csv

    import numpy as np

    with open(data_file(name), newline="") as f:
        header, *rows = list(csv.reader(f))
    out = {}
    for j, col in enumerate(header):
        cells = [r[j] for r in rows]
        try:
            out[col] = np.array([float(c) for c in cells])
        except ValueError:
            out[col] = np.array(cells, dtype=str)
    return out


def resolve_script(script, root: Path | None = None) -> Path:
    """A script path as given, or relative to the root (``doublet`` → ``scripts/doublet.xml``)."""
    root = Path(root) if root is not None else jsbsim_root()
    p = Path(script)
    cands = [p, root / p, root / "scripts" / p, root / "scripts" / f"{p}.xml"]
    for c in cands:
        if c.is_file():
            return c.resolve()
    raise HingelineError(f"script: file not found: {script} (looked in . and {root / 'scripts'})")


def script_aircraft(path) -> str | None:
    """The aircraft a JSBSim script flies (``<use aircraft=…>``), or None if unreadable."""
    try:
        use = ET.parse(path).getroot().find("use")
    except (ET.ParseError, OSError):
        return None
    return use.get("aircraft") if use is not None else None
