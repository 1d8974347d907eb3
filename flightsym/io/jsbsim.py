"""JSBSim aircraft import: public entry points.

``load_jsbsim_model("c172x")`` builds the bundled JSBSim aircraft of that name (needs the ``jsbsim``
package for its aircraft folder); ``load_jsbsim_model("/path/to/plane.xml")`` works without JSBSim.
``flightsym.load_model("jsbsim:c172x")`` dispatches here.  See :mod:`flightsym.io.jsbsim_model` for what
is read, the frames, the property mapping and the inputs (the flight-control system is bypassed).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

from flightsym.errors import ModelNotFoundError
from flightsym.io.jsbsim_model import AircraftDefinition, build_model, read_aircraft
from flightsym.model import Model

__all__ = ["jsbsim_available", "jsbsim_root", "jsbsim_aircraft_names", "aircraft_path", "load_jsbsim_model"]


def jsbsim_available() -> bool:
    """True when the ``jsbsim`` package can be imported (checked without importing it)."""
    return importlib.util.find_spec("jsbsim") is not None


def jsbsim_root() -> Path:
    """The folder of the installed ``jsbsim`` package's data (``jsbsim.get_default_root_dir()``)."""
    if not jsbsim_available():
        raise ModelNotFoundError("the 'jsbsim' package is not installed; give a path to an aircraft XML file")
    spec = importlib.util.find_spec("jsbsim")
    assert spec is not None and spec.origin is not None
    # the bundled data sit next to the package (jsbsim.get_default_root_dir()); found without importing
    return Path(spec.origin).resolve().parent


def jsbsim_aircraft_names() -> list[str]:
    """Names of the aircraft bundled with the ``jsbsim`` package (folders holding ``<name>/<name>.xml``).

    Lists file names only (no parsing); empty when ``jsbsim`` is not installed.
    """
    if not jsbsim_available():
        return []
    folder = jsbsim_root() / "aircraft"
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file())


def aircraft_path(name_or_path: str | Path) -> Path:
    """The XML file of a bundled aircraft name, or the given path if it is a file."""
    p = Path(name_or_path)
    if p.suffix == ".xml" or p.is_file():
        if not p.is_file():
            raise ModelNotFoundError(f"no JSBSim aircraft file {p}")
        return p
    names = jsbsim_aircraft_names()
    if str(name_or_path) not in names:
        raise ModelNotFoundError(
            f"no bundled JSBSim aircraft called {name_or_path!r}; available: {', '.join(names) or 'none'}"
        )
    return jsbsim_root() / "aircraft" / str(name_or_path) / f"{name_or_path}.xml"


def read(name_or_path: str | Path) -> AircraftDefinition:
    """Parse a bundled aircraft (by name) or an aircraft file."""
    return read_aircraft(aircraft_path(name_or_path))


def load_jsbsim_model(name_or_path: str | Path, **options: Any) -> Model:
    """Build the flightsym model of a JSBSim aircraft (bundled name or XML path).

    ``options`` go to :func:`flightsym.io.jsbsim_model.build_model` (``thrust=``, ``thrust_function=``,
    ``extra_inputs=``, ``property_values=``, ``fixed_inputs=``, ``name=``).
    """
    return build_model(read(name_or_path), **options)
