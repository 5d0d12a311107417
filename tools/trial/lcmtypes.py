"""Where the generated Python LCM types (package `wallbrace`) come from.

The build generates them with lcm-gen into build/host/lcmtypes/python; tests and other checkouts
point elsewhere with WB_LCMTYPES_PYTHON. Resolving the path in one place keeps every analysis
module decoding with the same bindings as the C++ side that wrote the log.
"""
from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[2]
ENV = "WB_LCMTYPES_PYTHON"


class TypesNotFound(ImportError):
    """The generated `wallbrace` Python package is not where we looked (the message says where)."""


def candidates() -> list[Path]:
    """Directories that may hold the `wallbrace` package, in the order they are tried."""
    out = []
    if os.environ.get(ENV):
        out.append(Path(os.environ[ENV]))
    out.append(ROOT / "build" / "host" / "lcmtypes" / "python")
    return out


def load() -> ModuleType:
    """Imports and returns the `wallbrace` module, putting its directory on sys.path first."""
    tried = []
    for d in candidates():
        tried.append(str(d))
        if (d / "wallbrace" / "__init__.py").is_file():
            if str(d) not in sys.path:
                sys.path.insert(0, str(d))
            return importlib.import_module("wallbrace")
    raise TypesNotFound("generated Python LCM types (package wallbrace) not found in "
                        + ", ".join(tried) + f"; build the host or set {ENV}")


def by_fingerprint() -> dict[bytes, type]:
    """Every generated type by its 8-byte LCM fingerprint (what each encoded message starts
    with): decodes a channel whatever its name (tools/trial/export_mcap.py, live_rerun.py)."""
    wb = load()
    out = {}
    for name in dir(wb):
        cls = getattr(wb, name)
        if isinstance(cls, type) and hasattr(cls, "_get_packed_fingerprint"):
            out[cls._get_packed_fingerprint()] = cls
    return out
