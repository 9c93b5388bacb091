"""Find the tool chain and compile the kernel into the cache (``python -m ...accel build``).

The kernel (``kernel.cpp`` beside this file) is compiled against the headers and
libraries of the *installed* Pinocchio, so it matches that build exactly. What it needs:

- a C++17 compiler (``$CXX``, else ``c++``, ``g++`` or ``clang++`` on ``PATH``);
- the Pinocchio, Boost and (for the wheels) cmeel prefix: found from the ``pinocchio``
  package's own location (``<prefix>/lib/pythonX.Y/site-packages/pinocchio``), which is
  the layout of the PyPI wheels (``cmeel.prefix``), conda and robotpkg;
- Eigen's headers (``<prefix>/include/eigen3``; with the wheels: ``pip install
  cmeel-eigen``, in the ``accel`` extra, which installs them there), NumPy's headers and
  ``Python.h``.

The module goes to ``<cache>/<key>/`` with ``key`` a hash of the source, the compile
command, and the Pinocchio, NumPy and Python versions: a new Pinocchio builds a new
kernel instead of loading one of another ABI. The file is written under a temporary name
and renamed into place, so concurrent builds (test workers) never see a partial file.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from ..exceptions import AccelBuildError

__all__ = [
    "MODULE_NAME",
    "SOURCE",
    "Toolchain",
    "build_kernel",
    "cache_dir",
    "find_toolchain",
    "kernel_path",
]

#: Name of the compiled extension module (``BOOST_PYTHON_MODULE`` in ``kernel.cpp``).
MODULE_NAME = "_slotine_li_kernel"
#: The C++ source, shipped as package data.
SOURCE = Path(__file__).with_name("kernel.cpp")

# Pinocchio's own interface definitions (its CMake target's INTERFACE_COMPILE_DEFINITIONS):
# Boost.MPL/Fusion limits for the joint variant, and the explicit instantiations of
# libpinocchio_default (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION) the Python binding runs.
_DEFINES = (
    "NDEBUG",
    "BOOST_MPL_LIMIT_LIST_SIZE=30",
    "BOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "BOOST_FUSION_INVOKE_MAX_ARITY=12",
    "PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
)
_FLAGS = ("-O3", "-std=c++17", "-fPIC", "-shared", "-fvisibility=hidden", "-w")


def cache_dir() -> Path:
    """Root of the kernel cache: ``$REGRESSOR_CTRL_CACHE_DIR``, else the user cache.

    The user cache is ``$XDG_CACHE_HOME/regressor_ctrl`` (default
    ``~/.cache/regressor_ctrl``).
    """
    root = os.environ.get("REGRESSOR_CTRL_CACHE_DIR")
    if root:
        return Path(root)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "regressor_ctrl"


@dataclass(frozen=True)
class Toolchain:
    """What the compile uses (paths are absolute).

    Attributes
    ----------
    compiler : str
        The C++ compiler.
    prefix : pathlib.Path
        The Pinocchio install prefix (``include/pinocchio``, ``lib/libpinocchio_default``).
    include_dirs : tuple[pathlib.Path, ...]
        Pinocchio/Boost, Eigen, NumPy and Python header directories.
    libraries : tuple[str, ...]
        Linked libraries (``-l`` names), found in ``prefix/lib``.
    pinocchio_version, numpy_version : str
        The versions the kernel is built for.
    """

    compiler: str
    prefix: Path
    include_dirs: tuple[Path, ...]
    libraries: tuple[str, ...]
    pinocchio_version: str
    numpy_version: str

    def command(self, source: Path, output: Path) -> list[str]:
        """Return the compile-and-link command line for ``source`` into ``output``."""
        lib = self.prefix / "lib"
        return [
            self.compiler,
            *_FLAGS,
            *(f"-D{d}" for d in _DEFINES),
            *(f"-I{d}" for d in self.include_dirs),
            str(source),
            "-o",
            str(output),
            f"-L{lib}",
            *(f"-l{name}" for name in self.libraries),
            f"-Wl,-rpath,{lib}",
        ]


def _pinocchio_prefix() -> Path:
    import pinocchio

    pkg = Path(pinocchio.__file__).resolve().parent  # <prefix>/lib/pythonX.Y/site-packages/
    for prefix in pkg.parents:
        if (prefix / "include" / "pinocchio" / "algorithm" / "regressor.hpp").is_file():
            return prefix
    raise AccelBuildError(
        "pinocchio-headers",
        f"no include/pinocchio above {pkg}: the kernel needs the headers of the installed "
        "Pinocchio (the PyPI wheel `pin` and conda ship them)",
    )


def _find_eigen(prefix: Path) -> Path:
    # the pin wheel's prefix is the cmeel prefix, where cmeel-eigen installs its headers
    candidates = [prefix / "include" / "eigen3"]
    candidates += [
        Path(sys.prefix) / "include" / "eigen3",
        Path("/usr/local/include/eigen3"),
        Path("/usr/include/eigen3"),
    ]
    candidates = list(dict.fromkeys(candidates))
    for path in candidates:
        if (path / "Eigen" / "Core").is_file():
            return path
    raise AccelBuildError(
        "eigen-headers",
        "Eigen's headers were not found (looked in "
        + ", ".join(str(c) for c in candidates)
        + "): `pip install cmeel-eigen` (or `pip install 'regressor_ctrl[accel]'`)",
    )


def _find_compiler() -> str:
    for name in (os.environ.get("CXX"), "c++", "g++", "clang++"):
        if name and shutil.which(name):
            return str(shutil.which(name))
    raise AccelBuildError(
        "compiler",
        "no C++ compiler found ($CXX, c++, g++, clang++): install one, e.g. "
        "`apt-get install g++`",
    )


def find_toolchain() -> Toolchain:
    """Locate compiler, headers and libraries; raise :class:`AccelBuildError` on a gap."""
    import numpy as np
    import pinocchio as pin

    prefix = _pinocchio_prefix()
    python_include = Path(sysconfig.get_paths()["include"])
    if not (python_include / "Python.h").is_file():
        raise AccelBuildError(
            "python-headers",
            f"Python.h is not in {python_include}: install the Python development "
            "headers (e.g. `apt-get install python3-dev`)",
        )
    boost_python = f"boost_python{sys.version_info.major}{sys.version_info.minor}"
    libraries = ("pinocchio_default", boost_python)
    for name in libraries:
        if not any((prefix / "lib").glob(f"lib{name}.*")):
            raise AccelBuildError(
                "libraries", f"lib{name} is not in {prefix / 'lib'} (the Pinocchio install)"
            )
    return Toolchain(
        compiler=_find_compiler(),
        prefix=prefix,
        include_dirs=(
            prefix / "include",
            _find_eigen(prefix),
            Path(np.get_include()),
            python_include,
        ),
        libraries=libraries,
        pinocchio_version=str(pin.__version__),
        numpy_version=str(np.__version__),
    )


def kernel_path() -> Path:
    """Where the kernel for the installed Pinocchio, NumPy and Python lives in the cache.

    The directory is a hash (16 hex digits) of the source, the compile flags, the
    Pinocchio prefix and the Pinocchio, NumPy and Python versions; the file may not exist
    yet. Needs no compiler (loading a built kernel does not).
    """
    import numpy as np
    import pinocchio as pin

    h = hashlib.sha256()
    for part in (
        SOURCE.read_text(),
        " ".join(_FLAGS + _DEFINES),
        str(_pinocchio_prefix()),
        str(pin.__version__),
        str(np.__version__),
        sys.version,
        str(sysconfig.get_config_var("EXT_SUFFIX")),
    ):
        h.update(part.encode())
        h.update(b"\0")
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    return cache_dir() / h.hexdigest()[:16] / f"{MODULE_NAME}{suffix}"


def build_kernel(*, force: bool = False, verbose: bool = False) -> Path:
    """Compile the kernel into the cache (unless it is there) and return its path.

    Takes about a minute (one translation unit of Pinocchio templates).

    Raises
    ------
    AccelBuildError
        A missing tool or header (the message says what to install), or a failed
        compile (the compiler's output is attached).
    """
    toolchain = find_toolchain()
    target = kernel_path()
    if target.is_file() and not force:
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, suffix=".so.tmp")
    os.close(fd)
    tmp = Path(tmp_name)
    cmd = toolchain.command(SOURCE, tmp)
    if verbose:
        print(" ".join(cmd), flush=True)
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise AccelBuildError(
                "compile",
                f"the compiler failed (exit {proc.returncode}); its output:\n"
                + (proc.stderr or proc.stdout)[-4000:],
            )
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    if verbose:
        print(f"built {target} in {time.perf_counter() - t0:.0f} s", flush=True)
    return target
