"""Numba kernels of the grid simulator: pure functions over arrays and scalars.

Strategy: a program is a prefix opcode array with subtree ends; it runs with an explicit
stack of pending siblings (a prog node goes on into its first child, an if into its branch). The root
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
RUN, TURN_RANDOM, RUN_CELLS = V.FORWARD_UNTIL_OBSTACLE, V.TURN_RANDOM, V.RUN_CELLS  # vacuum-2
MOTOR_BELOW = V.MOTOR_OPCODES_BELOW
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
def run_vacuum(codes, ends, start, grid, r0, c0, h0, budget, noise, rng,
               cleaned, stack, record, path, curve, skip_cycles):
    """Run one program on one fitness case.

    ``grid``: uint8 (rows+2, cols+2), 1 = obstacle, padded. ``cleaned``: uint8 scratch of the
    same shape (zeroed here). ``stack``: int32 scratch at least as long as the program.
    ``(r0, c0)`` are padded coordinates. With ``record``, ``path`` (budget+1, 2) receives the
    cell after every action (row 0 = start) and ``curve`` (budget+1,) the cleaned count.
    Returns (cells cleaned, actions, bumps, turns, area under the cleaned-count curve).

    The walk keeps the current node in ``i`` and pushes only pending siblings: a control node
    continues into its first child, an if into the chosen branch; every leaf is a motor, so
    the stack is popped only after an action. Cells are addressed by their flat index in the
    padded grid, so a move is one addition.

    With ``skip_cycles`` (only valid without noise and without ``record``), a run whose
    passes have fallen into a cycle is fast-forwarded: at the start of a pass the whole state
    is (cell, heading, cleaned set), and the cleaned set only grows, so the same cell and
    heading with the same cleaned count as a reference pass means the same state. The passes
    between then repeat until the budget runs out, so their counts are added in one step and
    only the last partial cycle is simulated. Brent's doubling moves the reference pass, so
    any cycle length is found. Results are identical to simulating every action. A
    ``turn_random`` draws from ``rng``, which is then part of the state: the first one
    switches the fast-forward off for the rest of the run.

    vacuum-2's ``forward_until_obstacle`` is a loop of forwards (one action, and one path
    row, per cell) that stops before an obstacle, after ``RUN_CELLS`` cells or when the
    budget is spent; into an obstacle it is a bump, as ``forward``. ``turn_random`` draws the
    case stream once: three equal ranges of the 32-bit value give left, right, around.
    """
    width = grid.shape[1]
    flat = grid.ravel()
    seen = cleaned.ravel()
    seen[:] = 0
    step = np.empty(4, dtype=np.int64)
    step[0] = -width
    step[1] = 1
    step[2] = width
    step[3] = -1
    pos = r0 * width + c0
    h = h0
    seen[pos] = 1
    n_clean = 1
    actions = 0
    bumps = 0
    turns = 0
    auc = 0
    if record:
        path[0, 0] = r0
        path[0, 1] = c0
        curve[0] = 1
    spent = budget <= 0
    ref_pos, ref_h, ref_clean = -1, -1, -1
    ref_actions, ref_bumps, ref_turns = 0, 0, 0
    passes, ref_pass, window = 0, 0, 1
    while not spent:
        if skip_cycles:
            if pos == ref_pos and h == ref_h and n_clean == ref_clean:
                period = actions - ref_actions
                if period > 0:
                    cycles = (budget - actions) // period
                    auc += cycles * period * n_clean
                    bumps += cycles * (bumps - ref_bumps)
                    turns += cycles * (turns - ref_turns)
                    actions += cycles * period
                skip_cycles = False
                if actions >= budget:
                    break
            elif n_clean != ref_clean or passes - ref_pass >= window:
                window = 1 if n_clean != ref_clean else window * 2
                ref_pos, ref_h, ref_clean = pos, h, n_clean
                ref_actions, ref_bumps, ref_turns = actions, bumps, turns
                ref_pass = passes
        passes += 1
        i = start
        sp = 0
        while True:
            op = codes[i]
            if op < MOTOR_BELOW:
                if op == RUN and not flat[pos + step[h]]:
                    moved = 0
                    while True:  # one action (and one path row) per cell
                        actions += 1
                        pos += step[h]
                        if seen[pos] == 0:
                            seen[pos] = 1
                            n_clean += 1
                        moved += 1
                        auc += n_clean
                        if record:
                            path[actions, 0] = pos // width
                            path[actions, 1] = pos % width
                            curve[actions] = n_clean
                        if actions >= budget or moved >= RUN_CELLS or flat[pos + step[h]]:
                            break
                else:
                    actions += 1
                    if op == FORWARD or op == RUN:  # a run into an obstacle is a bump
                        nxt = pos + step[h]
                        if flat[nxt]:
                            bumps += 1
                        else:
                            pos = nxt
                            if seen[pos] == 0:
                                seen[pos] = 1
                                n_clean += 1
                    elif op == TURN_LEFT:
                        h = (h + 3) & 3
                        turns += 1
                    elif op == TURN_RIGHT:
                        h = (h + 1) & 3
                        turns += 1
                    else:  # TURN_RANDOM
                        rng[0] = xorshift32(rng[0])
                        k = (rng[0] * 3) >> 32  # 0 left, 1 right, 2 around
                        h = (h + (3 if k == 0 else k)) & 3
                        turns += 1
                        skip_cycles = False
                    auc += n_clean
                    if record:
                        path[actions, 0] = pos // width
                        path[actions, 1] = pos % width
                        curve[actions] = n_clean
                if actions >= budget:
                    spent = True
                    break
                if sp == 0:
                    break
                sp -= 1
                i = stack[sp]
            elif op == PROG2:
                stack[sp] = ends[i + 1]
                sp += 1
                i += 1
            elif op == PROG3:
                c2 = ends[i + 1]
                stack[sp] = ends[c2]
                stack[sp + 1] = c2
                sp += 2
                i += 1
            else:
                if op == IF_AHEAD:
                    cond = flat[pos + step[h]] != 0
                elif op == IF_LEFT:
                    cond = flat[pos + step[(h + 3) & 3]] != 0
                elif op == IF_RIGHT:
                    cond = flat[pos + step[(h + 1) & 3]] != 0
                elif op == IF_CLEANED:
                    cond = seen[pos + step[h]] != 0
                elif op == IF_PASSED:
                    left = pos + step[(h + 3) & 3]
                    cond = flat[left] == 0 and flat[left + step[(h + 2) & 3]] != 0
                else:  # IF_NORTH
                    cond = h == 0
                if noise > 0.0:
                    rng[0] = xorshift32(rng[0])
                    if rng[0] * 2.3283064365386963e-10 < noise:
                        cond = not cond
                if cond:
                    i += 1
                else:
                    i = ends[i + 1]
    auc += (budget - actions) * n_clean
    return n_clean, actions, bumps, turns, auc


@njit(cache=True, nogil=True)
def evaluate_vacuum_batch(codes, ends, offsets, grids, grid_offsets, shapes, starts,
                          budgets, noise, seed, skip_cycles, out):
    """Every program on every fitness case.

    ``grids`` holds all padded case grids flattened back to back (``grid_offsets``, ``shapes``
    (n_cases, 2) padded rows/cols); ``starts`` (n_cases, 3) padded row, col, heading;
    ``budgets`` (n_cases,). ``out`` (n_programs, n_cases, 5) int64 receives
    (cleaned, actions, bumps, turns, auc). ``skip_cycles`` fast-forwards runs caught in a
    cycle (see ``run_vacuum``; ignored with noise).
    """
    n_prog = offsets.shape[0] - 1
    n_case = starts.shape[0]
    skip = skip_cycles and noise == 0.0
    dummy_path = np.zeros((1, 2), dtype=np.int32)
    dummy_curve = np.zeros(1, dtype=np.int32)
    rng = np.zeros(1, dtype=np.int64)
    longest = 1
    for k in range(n_prog):
        longest = max(longest, offsets[k + 1] - offsets[k])
    stack = np.empty(longest + 1, dtype=np.int32)
    for j in range(n_case):
        rows = shapes[j, 0]
        cols = shapes[j, 1]
        grid = grids[grid_offsets[j]:grid_offsets[j] + rows * cols].reshape((rows, cols))
        scratch = np.zeros((rows, cols), dtype=np.uint8)
        s = case_seed(seed, j)
        for k in range(n_prog):
            rng[0] = s
            res = run_vacuum(codes, ends, offsets[k], grid, starts[j, 0], starts[j, 1],
                             starts[j, 2], budgets[j], noise, rng, scratch, stack, False, dummy_path, dummy_curve,
                             skip)
            for q in range(5):
                out[k, j, q] = res[q]
