"""gpvac: evolve vacuuming-robot controllers by genetic programming and run them on a Pioneer."""

__version__ = "0.1.0"

from gpvac._numba_cache import use_keyed_cache as _use_keyed_cache

_use_keyed_cache()
