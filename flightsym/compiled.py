"""Compiling CasADi expression graphs into Functions, optionally just-in-time to machine code.

The analyses (trim, linearization) compile their Jacobian functions through :func:`casadi_function` so that
JIT compilation is one explicit, documented opt-in (``jit=True``) in one place.
"""

from __future__ import annotations

import os
import shutil
import tempfile

import casadi as ca

from flightsym.errors import SpecificationError

__all__ = ["casadi_function"]


def casadi_function(
    name: str,
    inputs: list,
    outputs: list,
    input_names: list[str] | None = None,
    output_names: list[str] | None = None,
    *,
    jit: bool = False,
) -> ca.Function:
    """A ``casadi.Function``, optionally JIT-compiled to machine code (explicit opt-in).

    With ``jit=True`` CasADi generates C for the expression graph (interpolant nodes included) and compiles
    it with the system C compiler (``cc -O2`` through CasADi's ``shell`` compiler) in a private temporary
    directory that is removed as soon as the shared object is loaded.  Compilation costs roughly 0.5-1.5 s
    per function for the F-16; evaluation is then 3-20x faster.  Results are identical to the interpreted
    function up to floating-point rounding.

    Raises
    ------
    SpecificationError
        ``jit=True`` but no C compiler is found, or compilation fails.
    """
    if input_names is None:
        input_names = [f"i{k}" for k in range(len(inputs))]
    if output_names is None:
        output_names = [f"o{k}" for k in range(len(outputs))]
    if not jit:
        return ca.Function(name, inputs, outputs, input_names, output_names)
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        raise SpecificationError(f"jit=True for {name!r} needs a C compiler (gcc or cc on PATH); none found")
    with tempfile.TemporaryDirectory(prefix="flightsym_jit_") as tmp:
        opts = {
            "jit": True,
            "compiler": "shell",
            "jit_cleanup": False,  # the directory is removed below, once the shared object is loaded
            "jit_options": {
                "compiler": compiler,
                "flags": ["-O2"],
                "directory": tmp + os.sep,
                "cleanup": False,
            },
        }
        try:
            return ca.Function(name, inputs, outputs, input_names, output_names, opts)
        except RuntimeError as exc:
            raise SpecificationError(f"jit=True: compiling {name!r} with {compiler} failed: {exc}") from exc
