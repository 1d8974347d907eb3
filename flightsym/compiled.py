"""Compiling CasADi expression graphs into Functions, optionally just-in-time to machine code.

The analyses (trim, linearization) compile their Jacobian functions through :func:`casadi_function` so that
JIT compilation is one explicit, documented opt-in (``jit=True``) in one place, with one on-disk cache of
compiled shared objects (:func:`jit_cache_dir`, overridable with ``$FLIGHTSYM_CACHE_DIR``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from flightsym._files import atomic_write_bytes
from flightsym.errors import SpecificationError

__all__ = [
    "casadi_function",
    "jit_compile",
    "BufferedFunction",
    "EvaluationFailed",
    "bind_buffers",
    "jit_cache_dir",
    "CACHE_DIR_ENV",
]


def bind_buffers(fun: ca.Function, args: list[np.ndarray], res: list[np.ndarray]) -> tuple[Any, Any]:
    """``(buffer, trigger)`` of ``fun`` reading ``args`` and writing ``res`` (contiguous float arrays).

    CasADi keeps raw pointers: the caller must keep the arrays (and the buffer) alive while it calls
    ``trigger()``.
    """
    buf, trigger = fun.buffer()
    for i, a in enumerate(args):
        buf.set_arg(i, a.data)
    for i, r in enumerate(res):
        buf.set_res(i, r.data)
    return buf, trigger


class EvaluationFailed(RuntimeError):
    """A CasADi Function evaluated through its buffers reported failure (e.g. a singular linear solve)."""


class BufferedFunction:
    """Repeated numeric calls of a CasADi Function with dense outputs, through its memory buffers.

    ``Function.buffer()`` evaluates on preallocated numpy memory, avoiding the ~50-90 µs per call that the
    generic Python call spends converting arguments.  The outputs of one call are views of one fresh array
    (one copy per call, so the buffer may be reused); matrix outputs come back as ``(rows, cols)`` arrays
    (Fortran-ordered views of CasADi's column-major storage).  Thread-safe: each thread gets its own
    buffers (created on its first call), so one compiled Function serves any number of threads without a
    lock.
    """

    def __init__(self, fun: ca.Function):
        for i in range(fun.n_out()):
            if not fun.sparsity_out(i).is_dense():
                raise ValueError(f"output {i} of {fun.name()} must be dense (densify it)")
        self.function = fun
        slices, start = [], 0
        for i in range(fun.n_out()):
            size = fun.nnz_out(i)
            slices.append((start, start + size, fun.size1_out(i), fun.size2_out(i)))
            start += size
        self._slices = tuple(slices)
        self._n_res = start
        self._local = threading.local()

    def _memory(self) -> tuple[list[np.ndarray], np.ndarray, Any, Any]:
        fun = self.function
        args = [np.zeros(fun.nnz_in(i)) for i in range(fun.n_in())]
        flat = np.zeros(self._n_res)
        res = [flat[a:b] for a, b, _, _ in self._slices]
        buf, trigger = bind_buffers(fun, args, res)
        mem = (args, flat, buf, trigger)  # the buffer keeps raw pointers: keep the arrays alive with it
        self._local.mem = mem
        return mem

    def __call__(self, *args: Any) -> list[np.ndarray]:
        """Evaluate; raises :class:`EvaluationFailed` when CasADi reports a failed evaluation (the buffer
        call does not raise by itself, and its outputs are then meaningless)."""
        mem = getattr(self._local, "mem", None) or self._memory()
        bufs, flat, buffer, trigger = mem
        for buf, a in zip(bufs, args, strict=True):
            buf[:] = a
        trigger()
        if buffer.ret():
            raise EvaluationFailed(f"CasADi evaluation of {self.function.name()!r} failed")
        out = flat.copy()
        # CasADi storage is column-major: an (n1, n2) matrix is the C-ordered (n2, n1) array transposed
        return [out[a:b] if n2 == 1 else out[a:b].reshape(n2, n1).T for a, b, n1, n2 in self._slices]

    def __getstate__(self) -> dict[str, Any]:
        return {"fun": self.function}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["fun"])  # type: ignore[misc]


#: Environment variable naming the directory of the on-disk JIT cache (overrides the default).
CACHE_DIR_ENV = "FLIGHTSYM_CACHE_DIR"

# -O2: the F-16 linearization 1.37 -> 1.20 µs a call (-O1), its compile 0.55 -> 0.75 s
_JIT_FLAGS = ("-O2", "-shared", "-fPIC")


def jit_cache_dir(directory: str | os.PathLike[str] | None = None) -> Path:
    """Where JIT-compiled shared objects are kept.

    ``directory`` if given, else ``$FLIGHTSYM_CACHE_DIR``, else ``$XDG_CACHE_HOME/flightsym/jit``
    (``~/.cache/flightsym/jit`` when ``XDG_CACHE_HOME`` is unset).
    """
    if directory is not None:
        return Path(directory)
    env = os.environ.get(CACHE_DIR_ENV)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "flightsym" / "jit"


def _jit_key(funs: list[ca.Function], compiler: str) -> str:
    h = hashlib.sha256()
    parts = [ca.CasadiMeta.version(), compiler, " ".join(_JIT_FLAGS), sys.platform]
    parts += [f.serialize() for f in funs]
    for part in parts:
        h.update(str(part).encode())
        h.update(b"\0")
    return h.hexdigest()[:40]


def _compile(funs: list[ca.Function], compiler: str, target: Path, tmp: str) -> Path:
    """Generate C for ``funs`` (one file; shared dependencies once) in ``tmp`` and compile it to a shared
    object; returns its path in ``tmp``."""
    source = f"{funs[0].name()}.c"
    gen = ca.CodeGenerator(source, {"with_header": False})
    for fun in funs:
        gen.add(fun)
    gen.generate(tmp + os.sep)
    so = Path(tmp) / f"{target.stem}.so"
    cmd = [compiler, *_JIT_FLAGS, "-o", str(so), str(Path(tmp) / source)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        names = ", ".join(repr(f.name()) for f in funs)
        raise SpecificationError(
            f"jit=True: compiling {names} with {compiler} failed: {done.stderr.strip()[-2000:]}"
        )
    return so


def jit_compile(
    funs: list[ca.Function], *, cache_dir: str | os.PathLike[str] | None = None
) -> list[ca.Function]:
    """Machine-code versions of ``funs`` from one shared object, compiled once per machine and cached.

    The functions are generated into one C file (code they share, such as a trim residual that a compiled
    Newton loop calls, appears once) and compiled by one compiler run; the shared object is kept in the JIT
    cache directory (:func:`jit_cache_dir`) under the SHA-256 of the serialized functions (which cover the
    model's equations), the CasADi version, the compiler and its flags.  Names must be distinct.

    Raises
    ------
    SpecificationError
        No C compiler is found, or compilation fails.
    """
    names = [f.name() for f in funs]
    if len(set(names)) != len(names):
        raise SpecificationError(f"jit_compile: function names must be distinct, got {names}")
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        raise SpecificationError(f"jit=True for {names} needs a C compiler (gcc or cc on PATH); none found")
    directory = jit_cache_dir(cache_dir)
    target = directory / f"{names[0]}-{_jit_key(funs, compiler)}.so"
    if target.is_file():
        try:
            return [ca.external(n, str(target)) for n in names]
        except RuntimeError:  # a truncated or foreign file: compile again below
            pass
    with tempfile.TemporaryDirectory(prefix="flightsym_jit_") as tmp:
        so = _compile(funs, compiler, target, tmp)
        try:
            directory.mkdir(parents=True, exist_ok=True)
            # atomic (the one writer, flightsym._files): concurrent compilers of one function write the same bytes
            atomic_write_bytes(target, so.read_bytes(), what="JIT cache file")
            return [ca.external(n, str(target)) for n in names]
        except OSError:  # the cache is not writable: use the object from the temporary directory
            return [ca.external(n, str(so)) for n in names]


def casadi_function(
    name: str,
    inputs: list,
    outputs: list,
    input_names: list[str] | None = None,
    output_names: list[str] | None = None,
    *,
    jit: bool = False,
    cache_dir: str | os.PathLike[str] | None = None,
    cse: bool = False,
) -> ca.Function:
    """A ``casadi.Function``, optionally JIT-compiled to machine code (explicit opt-in), cached on disk.

    With ``cse=True`` (SX outputs) identical subexpressions built separately -- the same table axis looked
    up by several tables, ``sin(alpha)`` computed by several force terms, the nominal values a Jacobian
    shares with its function -- are merged first (``casadi.cse``, which also identifies algebraically
    equal forms, so results agree with the unmerged graph's to rounding: ~2e-16 relative on the bundled
    F-16's f).  The merged graph has fewer instructions (the F-16's packed Jacobian: 8041 -> 6053).

    With ``jit=True`` CasADi generates C for the expression graph (interpolant nodes included), the system C
    compiler builds a shared object (``cc -O2 -shared -fPIC``) in a private temporary directory, and the
    result is kept in the JIT cache directory (:func:`jit_cache_dir`: ``cache_dir``, else
    ``$FLIGHTSYM_CACHE_DIR``, else ``~/.cache/flightsym/jit``) under the SHA-256 of the serialized function
    (which covers the model's equations), the CasADi version, the compiler and its flags.  A function
    compiles once per machine; later calls load the shared object in milliseconds.  An unwritable cache
    directory only disables the reuse.  Results are identical to the interpreted function up to
    floating-point rounding.

    Raises
    ------
    SpecificationError
        ``jit=True`` but no C compiler is found, or compilation fails.
    """
    if input_names is None:
        input_names = [f"i{k}" for k in range(len(inputs))]
    if output_names is None:
        output_names = [f"o{k}" for k in range(len(outputs))]
    if cse:
        outputs = ca.cse(list(outputs))
    fun = ca.Function(name, inputs, outputs, input_names, output_names)
    if not jit:
        return fun
    return jit_compile([fun], cache_dir=cache_dir)[0]
