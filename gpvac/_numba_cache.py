"""Where numba keeps gpvac's compiled kernels: one folder per state of the kernels' sources.

numba's on-disk cache (``cache=True``) checks only the file that defines a kernel. A kernel
that calls a kernel of another file, or freezes a constant imported from one (the situated
kernel takes the behaviours' constants), keeps its old machine code after that other file
changes -- after a ``git pull`` or a branch switch -- and then gives wrong floats or a
``SystemError`` from numba's runtime. So gpvac points numba at a cache folder named by a digest
of the modification times and sizes of every source a kernel can reach (gpvac's top-level
modules and the sim, robot, primitives and evolve/gp packages): any change there starts an
empty folder, and the kernels compile once more. ``NUMBA_CACHE_DIR``, when the user sets it,
is left alone. Costs about a millisecond at import (file stats, no reads).
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
#: The packages whose sources numba kernels call or read constants from (besides gpvac/*.py).
KERNEL_PACKAGES = ("sim", "robot", "primitives", "evolve/gp")
#: Marks a NUMBA_CACHE_DIR that gpvac set (a child process of another gpvac tree recomputes it).
_OURS = "GPVAC_NUMBA_CACHE_DIR"


def sources_digest(root: Path = ROOT) -> str:
    """A digest of the (relative path, mtime, size) of every source a kernel can reach."""
    files = list(root.glob("*.py"))
    for package in KERNEL_PACKAGES:
        files.extend((root / package).rglob("*.py"))
    h = hashlib.blake2b(digest_size=8)
    for path in sorted(files):
        st = path.stat()
        h.update(f"{path.relative_to(root).as_posix()}:{st.st_mtime_ns}:{st.st_size}\n".encode())
    return h.hexdigest()


def cache_root() -> Path:
    """The folder holding one cache folder per digest (under XDG_CACHE_HOME or ~/.cache)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "gpvac" / "numba"


def use_keyed_cache() -> None:
    """Point numba at the cache folder of the current sources (unless NUMBA_CACHE_DIR is set)."""
    given = os.environ.get("NUMBA_CACHE_DIR")
    if given and given != os.environ.get(_OURS):  # set by the user, not by a gpvac parent process
        return
    try:
        folder = str(cache_root() / sources_digest())
    except OSError:  # a source we cannot stat: leave numba's own cache placement
        return
    os.environ["NUMBA_CACHE_DIR"] = os.environ[_OURS] = folder  # numba reads it at import; workers inherit it
    config = getattr(sys.modules.get("numba"), "config", None)
    if config is not None:  # numba was imported first: its config has read the variable already
        config.CACHE_DIR = folder
