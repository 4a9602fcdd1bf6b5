"""DEAP's tournaments in one numba pass, drawing from Python's own Mersenne Twister state.

Rules:
- CPython's ``random.Random`` is MT19937: ``getrandbits(k)`` for k <= 32 is the next 32-bit
  output shifted right by 32 - k, and ``random()`` is two outputs a, b combined as
  ``((a >> 5) * 67108864.0 + (b >> 6)) / 9007199254740992.0``; ``_randbelow(n)`` draws
  ``getrandbits(n.bit_length())`` until the value is below n (``random.choice`` is
  ``seq[_randbelow(len(seq))]``).
- :func:`select_indices` takes the generator's state (``getstate``), makes a whole
  selection's draws with that arithmetic in numba, and puts the advanced state back
  (``setstate``): the same draws in the same order as DEAP's ``selTournament`` and
  ``selDoubleTournament`` make through ``random``, the same choices, and the same state after.
- It answers only for a generator whose draws it has checked against CPython's on a probe
  (exactly ``random.Random``, with its own ``_randbelow``); otherwise it returns None and the
  caller draws through ``random`` (``toolbox._tournament``, ``toolbox._double_tournament``).
- Fitness keys are the individuals' ``wvalues`` (one row each), compared as tuples are.
"""

from __future__ import annotations

import random

import numpy as np
from numba import njit

_N, _M = 624, 397
#: Selection kinds: selTournament, selDoubleTournament fitness first / size first.
TOURNAMENT, FITNESS_FIRST, SIZE_FIRST = 0, 1, 2


@njit(cache=True, inline="always")
def _next(mt, pos):
    """The next 32-bit output of the MT19937 state ``mt`` (int64 words), at ``pos[0]``."""
    i = pos[0]
    if i >= _N:
        for kk in range(_N):
            y = (mt[kk] & 0x80000000) | (mt[(kk + 1) % _N] & 0x7FFFFFFF)
            v = mt[(kk + _M) % _N] ^ (y >> 1)
            if y & 1:
                v ^= 0x9908B0DF
            mt[kk] = v
        i = 0
    y = mt[i]
    pos[0] = i + 1
    y ^= y >> 11
    y ^= (y << 7) & 0x9D2C5680
    y ^= (y << 15) & 0xEFC60000
    y ^= y >> 18
    return y & 0xFFFFFFFF


@njit(cache=True, inline="always")
def _below(mt, pos, n, bits):
    r = _next(mt, pos) >> (32 - bits)
    while r >= n:
        r = _next(mt, pos) >> (32 - bits)
    return r


@njit(cache=True, inline="always")
def _uniform(mt, pos):
    a = _next(mt, pos) >> 5
    b = _next(mt, pos) >> 6
    return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0)


@njit(cache=True, inline="always")
def _greater(keys, i, j):
    """``keys[i] > keys[j]`` as tuples of floats compare."""
    for c in range(keys.shape[1]):
        if keys[i, c] > keys[j, c]:
            return True
        if keys[i, c] < keys[j, c]:
            return False
    return False


@njit(cache=True, inline="always")
def _fittest(mt, pos, keys, n, bits, size):
    best = _below(mt, pos, n, bits)
    for _ in range(size - 1):
        j = _below(mt, pos, n, bits)
        if _greater(keys, j, best):
            best = j
    return best


@njit(cache=True, inline="always")
def _smaller(mt, pos, sizes, a, b, half):
    prob = half
    if sizes[a] > sizes[b]:
        a, b = b, a
    elif sizes[a] == sizes[b]:
        prob = 0.5
    return a if _uniform(mt, pos) < prob else b


@njit(cache=True)
def _select(mt, pos, keys, sizes, k, kind, fitness_size, half, bits):
    n = keys.shape[0]
    out = np.empty(k, dtype=np.int64)
    for c in range(k):
        if kind == TOURNAMENT:
            out[c] = _fittest(mt, pos, keys, n, bits, fitness_size)
        elif kind == FITNESS_FIRST:
            a = _fittest(mt, pos, keys, n, bits, fitness_size)
            b = _fittest(mt, pos, keys, n, bits, fitness_size)
            out[c] = _smaller(mt, pos, sizes, a, b, half)
        else:
            a = _below(mt, pos, n, bits)
            b = _below(mt, pos, n, bits)
            best = _smaller(mt, pos, sizes, a, b, half)
            for _ in range(fitness_size - 1):
                a = _below(mt, pos, n, bits)
                b = _below(mt, pos, n, bits)
                j = _smaller(mt, pos, sizes, a, b, half)
                if _greater(keys, j, best):
                    best = j
            out[c] = best
    return out


@njit(cache=True)
def _probe(mt, pos, n, bits, count):
    out = np.empty(2 * count)
    for i in range(count):
        out[2 * i] = _below(mt, pos, n, bits)
        out[2 * i + 1] = _uniform(mt, pos)
    return out


def _draws(rng: random.Random, fn, *args):
    """``fn(mt, pos, *args)`` on ``rng``'s state, which then advances as the draws did."""
    version, internal, gauss = rng.getstate()
    mt = np.array(internal[:_N], dtype=np.int64)
    pos = np.array([internal[_N]], dtype=np.int64)
    out = fn(mt, pos, *args)
    rng.setstate((version, tuple(mt.tolist()) + (int(pos[0]),), gauss))
    return out


_CHECKED: list = []


def _inline_ok() -> bool:
    """Whether the numba draws equal CPython's on a probe (once per process)."""
    if not _CHECKED:
        rng = random.Random(2024)
        rng.random()
        ok = False
        try:
            for n in (1, 2, 7, 500, 1000):  # 700 values each: through a regeneration of the state
                expected = []
                copy = random.Random()
                copy.setstate(rng.getstate())
                for _ in range(700):
                    expected += [copy._randbelow(n), copy.random()]
                got = _draws(rng, _probe, n, n.bit_length(), 700)
                ok = got.tolist() == expected and rng.getstate() == copy.getstate()
                if not ok:
                    break
        except Exception:  # a Python whose state is not MT19937's 624 words
            ok = False
        _CHECKED.append(ok)
    return _CHECKED[0]


def select_indices(individuals, k: int, kind: int, fitness_size: int, parsimony_size: float = 2.0):
    """The chosen individuals' indices (int64), drawn from ``random``'s state as DEAP's
    tournament ``kind`` draws, or None where the draws must go through ``random`` itself."""
    rng = random.choice.__self__
    if type(rng) is not random.Random or type(rng)._randbelow is not random.Random._randbelow_with_getrandbits:
        return None
    if not _inline_ok():
        return None
    n = len(individuals)
    try:
        keys = np.array([ind.fitness.wvalues for ind in individuals], dtype=np.float64)
    except ValueError:  # fitnesses of different lengths: compared by Python
        return None
    if keys.ndim != 2 or keys.shape[1] == 0:
        return None
    sizes = np.fromiter(map(len, individuals), dtype=np.int64, count=n)
    return _draws(rng, _select, keys, sizes, int(k), int(kind), int(fitness_size), parsimony_size / 2.,
                  n.bit_length())
