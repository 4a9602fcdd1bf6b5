"""Numba kernels of the grid simulator: pure functions over arrays and scalars.

Strategy: a program is a prefix opcode array with subtree ends; it runs with an explicit
index stack (prog nodes push their children in reverse, an if pushes one branch). The root
runs again and again until the action budget is spent, or until a whole pass executes no
motor primitive (Koza's semantics). The grid is padded with one ring of obstacle, so a move
never leaves the array. Sensor noise flips a reading with probability ``noise``, drawn from
a 32-bit xorshift stream seeded per fitness case, identical in the Python reference.

Every kernel has a plain-Python twin in ``gpvac/sim/reference.py``; tests require identical
results.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives import vacuum as V

FORWARD, TURN_LEFT, TURN_RIGHT = V.FORWARD, V.TURN_LEFT, V.TURN_RIGHT
IF_AHEAD, IF_LEFT, IF_RIGHT = V.IF_OBSTACLE_AHEAD, V.IF_OBSTACLE_LEFT, V.IF_OBSTACLE_RIGHT
IF_CLEANED, IF_PASSED, IF_NORTH = V.IF_CLEANED_AHEAD, V.IF_PASSED_OBSTACLE_LEFT, V.IF_FACING_NORTH
PROG2, PROG3 = V.PROG2, V.PROG3

DROW = np.array([-1, 0, 1, 0], dtype=np.int64)
DCOL = np.array([0, 1, 0, -1], dtype=np.int64)
MASK32 = 0xFFFFFFFF


@njit(cache=True, inline="always")
def xorshift32(x):
    x ^= (x << 13) & MASK32
    x ^= x >> 17
    x ^= (x << 5) & MASK32
    return x


@njit(cache=True)
def case_seed(seed, case):
    """A non-zero 32-bit stream seed for one fitness case (splitmix-style mixing)."""
    z = (seed * 0x9E3779B1 + case * 0x85EBCA77 + 0x165667B1) & MASK32
    z ^= z >> 15
    z = (z * 0x2C1B3C6D) & MASK32
    z ^= z >> 12
    z = (z * 0x297A2D39) & MASK32
    z ^= z >> 15
    if z == 0:
        z = 0x6D2B79F5
    return z


@njit(cache=True, nogil=True)
def run_vacuum(codes, ends, start, stop, grid, r0, c0, h0, budget, noise, rng,
               cleaned, record, path, curve):
    """Run one program on one fitness case.

    ``grid``: uint8 (rows+2, cols+2), 1 = obstacle, padded. ``cleaned``: uint8 scratch of the
    same shape (zeroed here). ``(r0, c0)`` are padded coordinates. With ``record``, ``path``
    (budget+1, 2) receives the cell after every action (row 0 = start) and ``curve`` (budget+1,)
    the cleaned count after every action.
    Returns (cells cleaned, actions, bumps, turns, area under the cleaned-count curve).
    """
    cleaned[:, :] = 0
    r, c, h = r0, c0, h0
    cleaned[r, c] = 1
    n_clean = 1
    actions = 0
    bumps = 0
    turns = 0
    auc = 0
    if record:
        path[0, 0] = r
        path[0, 1] = c
        curve[0] = 1
    stack = np.empty(stop - start + 2, dtype=np.int32)
    while actions < budget:
        motor = False
        stack[0] = start
        sp = 1
        while sp > 0 and actions < budget:
            sp -= 1
            i = stack[sp]
            op = codes[i]
            if op <= TURN_RIGHT:
                motor = True
                actions += 1
                if op == FORWARD:
                    nr = r + DROW[h]
                    nc = c + DCOL[h]
                    if grid[nr, nc]:
                        bumps += 1
                    else:
                        r = nr
                        c = nc
                        if cleaned[r, c] == 0:
                            cleaned[r, c] = 1
                            n_clean += 1
                elif op == TURN_LEFT:
                    h = (h + 3) & 3
                    turns += 1
                else:
                    h = (h + 1) & 3
                    turns += 1
                auc += n_clean
                if record:
                    path[actions, 0] = r
                    path[actions, 1] = c
                    curve[actions] = n_clean
            elif op == PROG2:
                c1 = i + 1
                stack[sp] = ends[c1]
                stack[sp + 1] = c1
                sp += 2
            elif op == PROG3:
                c1 = i + 1
                c2 = ends[c1]
                stack[sp] = ends[c2]
                stack[sp + 1] = c2
                stack[sp + 2] = c1
                sp += 3
            else:
                if op == IF_AHEAD:
                    cond = grid[r + DROW[h], c + DCOL[h]] != 0
                elif op == IF_LEFT:
                    hl = (h + 3) & 3
                    cond = grid[r + DROW[hl], c + DCOL[hl]] != 0
                elif op == IF_RIGHT:
                    hr = (h + 1) & 3
                    cond = grid[r + DROW[hr], c + DCOL[hr]] != 0
                elif op == IF_CLEANED:
                    cond = cleaned[r + DROW[h], c + DCOL[h]] != 0
                elif op == IF_PASSED:
                    hl = (h + 3) & 3
                    hb = (h + 2) & 3
                    lr = r + DROW[hl]
                    lc = c + DCOL[hl]
                    cond = grid[lr, lc] == 0 and grid[lr + DROW[hb], lc + DCOL[hb]] != 0
                else:  # IF_NORTH
                    cond = h == 0
                if noise > 0.0:
                    rng[0] = xorshift32(rng[0])
                    if rng[0] * 2.3283064365386963e-10 < noise:
                        cond = not cond
                if cond:
                    stack[sp] = i + 1
                else:
                    stack[sp] = ends[i + 1]
                sp += 1
        if not motor:
            break
    auc += (budget - actions) * n_clean
    return n_clean, actions, bumps, turns, auc


@njit(cache=True, nogil=True)
def evaluate_vacuum_batch(codes, ends, offsets, grids, grid_offsets, shapes, starts,
                          budgets, noise, seed, out):
    """Every program on every fitness case.

    ``grids`` holds all padded case grids flattened back to back (``grid_offsets``, ``shapes``
    (n_cases, 2) padded rows/cols); ``starts`` (n_cases, 3) padded row, col, heading;
    ``budgets`` (n_cases,). ``out`` (n_programs, n_cases, 5) int64 receives
    (cleaned, actions, bumps, turns, auc).
    """
    n_prog = offsets.shape[0] - 1
    n_case = starts.shape[0]
    dummy_path = np.zeros((1, 2), dtype=np.int32)
    dummy_curve = np.zeros(1, dtype=np.int32)
    rng = np.zeros(1, dtype=np.int64)
    for j in range(n_case):
        rows = shapes[j, 0]
        cols = shapes[j, 1]
        grid = grids[grid_offsets[j]:grid_offsets[j] + rows * cols].reshape((rows, cols))
        scratch = np.zeros((rows, cols), dtype=np.uint8)
        s = case_seed(seed, j)
        for k in range(n_prog):
            rng[0] = s
            res = run_vacuum(codes, ends, offsets[k], offsets[k + 1], grid, starts[j, 0], starts[j, 1],
                             starts[j, 2], budgets[j], noise, rng, scratch, False, dummy_path, dummy_curve)
            for q in range(5):
                out[k, j, q] = res[q]
