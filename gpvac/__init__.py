"""gpvac: evolve vacuuming-robot controllers by genetic programming and run them on a Pioneer."""

__version__ = "0.1.0"
