"""Numba kernels of the grid simulator: pure functions over arrays and scalars.

Strategy: a program is a prefix opcode array with subtree ends. Before it runs, one pass
threads it (``thread_programs``): where execution goes after each motor node and after each
if's two outcomes is fixed by the tree's shape, so it is written down once per program, and
prog nodes, which only pass control on, are never visited while running. The root runs
again and again until the action budget is spent, or until a whole pass executes no motor
primitive (Koza's semantics). The grid is padded with one ring of obstacle, so a move
never leaves the array. Sensor noise flips a reading with probability ``noise``, drawn from
a 32-bit xorshift stream seeded per fitness case, identical in the Python reference.

Every kernel has a plain-Python twin in ``gpvac/sim/reference.py``; tests require identical
results.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives import vacuum as V
from gpvac.sim._grid_goto import (STOP_CLEANED, STOP_OBSTACLE, STOP_OPENING, goto_scratch, grid_goto, grid_walk,
                                  no_trace)

FORWARD, TURN_LEFT, TURN_RIGHT = V.FORWARD, V.TURN_LEFT, V.TURN_RIGHT
RUN, TURN_RANDOM, RUN_CELLS = V.FORWARD_UNTIL_OBSTACLE, V.TURN_RANDOM, V.RUN_CELLS  # vacuum-2
GOTO = V.GOTO_UNCLEANED  # vacuum-3
GOTO6 = V.GOTO_RETRYING  # vacuum-6: on the grid the same move (the grid has no blocked cells)
LANE, IF_CLEANED_LEFT, IF_CLEANED_RIGHT = V.LANE_FORWARD, V.IF_CLEANED_LEFT, V.IF_CLEANED_RIGHT  # vacuum-4
OPENING, FLIP, IF_FLAG = V.FORWARD_TO_OPENING, V.FLIP, V.IF_FLAG  # vacuum-7
MOTOR_BELOW = V.MOTOR_OPCODES_BELOW
IF_AHEAD, IF_LEFT, IF_RIGHT = V.IF_OBSTACLE_AHEAD, V.IF_OBSTACLE_LEFT, V.IF_OBSTACLE_RIGHT
IF_CLEANED, IF_PASSED, IF_NORTH = V.IF_CLEANED_AHEAD, V.IF_PASSED_OBSTACLE_LEFT, V.IF_FACING_NORTH
PROG2, PROG3 = V.PROG2, V.PROG3

#: A sensor ``op`` is bit ``op - IF_AHEAD`` of a cell's :func:`sense_table` entry (the
#: sensors' opcodes are consecutive). ``if_cleaned_ahead`` changes as the robot works, so its
#: bit comes from the cleaned map while running.
CLEANED_BIT = IF_CLEANED - IF_AHEAD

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
def sense_table(grid):
    """What every fixed sensor reads in every cell and heading: uint8 (cells * 4), entry
    ``cell * 4 + heading``, bit ``op - IF_AHEAD`` for sensor ``op`` (the obstacle ahead, left
    and right, the passed-obstacle trigger, facing north; 0 in the cleaned bit). The outer
    ring of the padded grid is obstacle and never stood on: its entries stay 0."""
    rows, width = grid.shape
    flat = grid.ravel()
    step = np.array([-width, 1, width, -1], dtype=np.int64)
    out = np.zeros(rows * width * 4, dtype=np.uint8)
    for r in range(1, rows - 1):
        for c in range(1, width - 1):
            pos = r * width + c
            for h in range(4):
                left = pos + step[(h + 3) & 3]
                bits = 0
                if flat[pos + step[h]]:
                    bits |= 1 << (IF_AHEAD - IF_AHEAD)
                if flat[left]:
                    bits |= 1 << (IF_LEFT - IF_AHEAD)
                if flat[pos + step[(h + 1) & 3]]:
                    bits |= 1 << (IF_RIGHT - IF_AHEAD)
                if flat[left] == 0 and flat[left + step[(h + 2) & 3]] != 0:
                    bits |= 1 << (IF_PASSED - IF_AHEAD)
                if h == 0:
                    bits |= 1 << (IF_NORTH - IF_AHEAD)
                out[pos * 4 + h] = bits
    return out


@njit(cache=True, nogil=True)
def plans(codes):
    """Whether a batch has a ``goto_uncleaned`` (either opcode): it needs the plan's scratch."""
    for c in codes:
        if c == GOTO or c == GOTO6:
            return True
    return False


@njit(cache=True, nogil=True)
def thread_programs(codes, ends, offsets):
    """Where control goes next, for every node of every program: (go, alt, roots).

    For a motor node ``go`` is the node that runs after it, or -1 when the pass ends; for an
    if, ``go`` is the first node of its then-branch and ``alt`` of its else-branch. A node
    "that runs" is never a prog: entering a prog is entering its first child. ``roots[k]`` is
    the first node program k runs in a pass. Two passes per program: backwards for where
    entering a node leads, forwards for what follows each node (parents before children).
    """
    n = codes.shape[0]
    go = np.empty(n, dtype=np.int32)   # a prog's entries are never read
    alt = np.empty(n, dtype=np.int32)
    entry = np.empty(n + 1, dtype=np.int32)
    after = np.empty(n, dtype=np.int32)  # the node that runs when the subtree here is done
    roots = np.empty(offsets.shape[0] - 1, dtype=np.int32)
    for k in range(offsets.shape[0] - 1):
        a, b = offsets[k], offsets[k + 1]
        for i in range(b - 1, a - 1, -1):
            entry[i] = entry[i + 1] if codes[i] >= PROG2 else i  # a select, not a branch
        roots[k] = entry[a]
        after[a] = -1
        for i in range(a, b):
            op = codes[i]
            if op >= PROG2:
                c1 = i + 1
                c2 = ends[c1]
                after[c1] = entry[c2]
                if op == PROG3:
                    c3 = ends[c2]
                    after[c2] = entry[c3]
                    after[c3] = after[i]
                else:
                    after[c2] = after[i]
            elif op >= IF_AHEAD:
                c1 = i + 1
                c2 = ends[c1]
                after[c1] = after[i]
                after[c2] = after[i]
                go[i] = entry[c1]
                alt[i] = entry[c2]
            else:
                go[i] = after[i]
    return go, alt, roots


@njit(cache=True, nogil=True, inline="always")
def cycle_check(pos, h, n_clean, actions, bumps, turns, auc, budget, passes, ref):
    """The cycle skip, checked where a pass starts (run_vacuum and the table kernel share it).
    ``ref`` = (pos, h, cleaned, actions, bumps, turns, pass, window) of the reference pass. The
    cleaned set only grows, so the same cell, heading and cleaned count as the reference means
    the passes since repeat exactly: they are fast-forwarded to the budget and the skip ends.
    Otherwise the reference moves on when something was cleaned or after ``window`` passes
    (doubling, so that long periods are found too). Returns (skip still on, actions, bumps,
    turns, auc, ref)."""
    ref_pos, ref_h, ref_clean, ref_actions, ref_bumps, ref_turns, ref_pass, window = ref
    if pos == ref_pos and h == ref_h and n_clean == ref_clean:
        period = actions - ref_actions
        if period > 0:
            cycles = (budget - actions) // period
            auc += cycles * period * n_clean
            bumps += cycles * (bumps - ref_bumps)
            turns += cycles * (turns - ref_turns)
            actions += cycles * period
        return False, actions, bumps, turns, auc, ref
    if n_clean != ref_clean or passes - ref_pass >= window:
        window = 1 if n_clean != ref_clean else window * 2
        ref = (pos, h, n_clean, actions, bumps, turns, passes, window)
    return True, actions, bumps, turns, auc, ref


@njit(cache=True, nogil=True)
def run_vacuum(program, case, sensing, skip_cycles, scratch, trace):
    """Run one program on one fitness case.

    ``program`` = (codes, go, alt, root): the program threaded by :func:`thread_programs`.
    ``case`` = (grid, sense, r0, c0, h0, budget): ``grid`` uint8 (rows+2, cols+2), 1 =
    obstacle, padded; ``sense`` its :func:`sense_table`; ``(r0, c0)`` the start in padded
    coordinates, ``h0`` the heading; ``budget`` the actions. ``sensing`` = (noise, rng): the
    flip probability and the case's stream. ``scratch`` = (cleaned, goto): ``cleaned`` uint8
    of the grid's shape (zeroed here), ``goto`` ``goto_uncleaned``'s scratch. ``trace`` =
    (record, path, curve) (``_grid_goto.no_trace`` to record nothing): with ``record``,
    ``path`` (budget+1, 2) receives the cell after every action (row 0 = start) and ``curve``
    (budget+1,) the cleaned count.
    Returns (cells cleaned, actions, bumps, turns, area under the cleaned-count curve).

    The walk keeps the current node in ``i``: a motor node acts and goes on to ``go[i]`` (the
    pass ends at -1), an if goes to ``go[i]`` or ``alt[i]``. A sensor is one bit of the
    cell's sense-table entry for the heading (the cleaned bit from the cleaned map). Cells are addressed by their
    flat index in the padded grid, so a move is one addition.

    With ``skip_cycles`` (only valid without noise and without ``record``), a run whose
    passes have fallen into a cycle is fast-forwarded: at the start of a pass the whole state
    is (cell, heading, cleaned set), and the cleaned set only grows, so the same cell and
    heading with the same cleaned count as a reference pass means the same state. The passes
    between then repeat until the budget runs out, so their counts are added in one step and
    only the last partial cycle is simulated. Brent's doubling moves the reference pass, so
    any cycle length is found. Results are identical to simulating every action. A
    ``turn_random`` draws from ``rng``, which is then part of the state: the first one
    switches the fast-forward off for the rest of the run.

    ``forward``, vacuum-2's ``forward_until_obstacle`` (one action, and one path row, per
    cell; it stops before an obstacle, after ``RUN_CELLS`` cells or when the budget is spent;
    into an obstacle it is a bump) and vacuum-4's ``lane_forward`` are
    ``_grid_goto.grid_walk``. ``turn_random`` draws the case stream once: three equal ranges
    of the 32-bit value give left, right, around. vacuum-3's ``goto_uncleaned`` is
    ``_grid_goto.grid_goto`` (its turns and moves, one action and one path row each); it
    reads the cleaned set, which the cycle skip's state holds (``goto`` of at least the grid's
    size when the program has one; of any size otherwise). vacuum-4's ``if_cleaned_left`` /
    ``_right`` read the cleaned map beside the robot (the two cells across the heading).
    vacuum-7's ``forward_to_opening`` is ``grid_walk`` with ``STOP_OPENING``; its ``flip`` flips a
    bit of memory that ``if_flag`` reads (no noise) and the cycle skip's state holds.
    """
    codes, go, alt, root = program
    grid, sense, r0, c0, h0, budget = case
    noise, rng = sensing
    cleaned, goto = scratch
    record, path, curve = trace
    width = grid.shape[1]
    flat = grid.ravel()
    seen = cleaned.ravel()
    seen[:] = 0
    step = np.empty(4, dtype=np.int64)
    step[0] = -width
    step[1] = 1
    step[2] = width
    step[3] = -1
    room = (flat, seen, step, width)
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
    ref = (-1, -1, -1, 0, 0, 0, 0, 1)  # cycle_check's reference: pos, h, cleaned, actions, bumps, turns, pass, window
    passes = 0
    flag = 0  # vacuum-7's bit of memory, part of the state the cycle skip compares
    while not spent:
        if skip_cycles:
            skip_cycles, actions, bumps, turns, auc, ref = cycle_check(
                pos, h + 4 * flag, n_clean, actions, bumps, turns, auc, budget, passes, ref)
            if not skip_cycles and actions >= budget:
                break
        passes += 1
        i = root
        while True:
            op = codes[i]
            if op < MOTOR_BELOW:
                if op == RUN:
                    pos, h, actions, bumps, turns, n_clean, auc = grid_walk(
                        room, (pos, h, actions, bumps, turns, n_clean, auc), budget, trace, RUN_CELLS, STOP_OBSTACLE)
                elif op == GOTO or op == GOTO6:
                    pos, h, actions, bumps, turns, n_clean, auc = grid_goto(
                        room, (pos, h, actions, bumps, turns, n_clean, auc), budget, goto, trace)
                elif op == LANE:
                    pos, h, actions, bumps, turns, n_clean, auc = grid_walk(
                        room, (pos, h, actions, bumps, turns, n_clean, auc), budget, trace, RUN_CELLS, STOP_CLEANED)
                elif op == OPENING:
                    pos, h, actions, bumps, turns, n_clean, auc = grid_walk(
                        room, (pos, h, actions, bumps, turns, n_clean, auc), budget, trace, RUN_CELLS, STOP_OPENING)
                elif op == FORWARD:  # a walk of one cell (into an obstacle, a bump)
                    pos, h, actions, bumps, turns, n_clean, auc = grid_walk(
                        room, (pos, h, actions, bumps, turns, n_clean, auc), budget, trace, 1, STOP_OBSTACLE)
                else:  # a turn, or vacuum-7's flip (no move, no turn)
                    actions += 1
                    if op == FLIP:
                        flag ^= 1
                    else:
                        if op == TURN_LEFT:
                            h = (h + 3) & 3
                        elif op == TURN_RIGHT:
                            h = (h + 1) & 3
                        else:  # TURN_RANDOM
                            rng[0] = xorshift32(rng[0])
                            k = (rng[0] * 3) >> 32  # 0 left, 1 right, 2 around
                            h = (h + (3 if k == 0 else k)) & 3
                            skip_cycles = False
                        turns += 1
                    auc += n_clean
                    if record:
                        path[actions, 0] = pos // width
                        path[actions, 1] = pos % width
                        curve[actions] = n_clean
                if actions >= budget:
                    spent = True
                    break
                i = go[i]
                if i < 0:
                    break
            else:
                # bit op - IF_AHEAD of: if_obstacle_ahead, _left, _right (the grid), if_cleaned_ahead
                # (the cleaned map), if_passed_obstacle_left (the grid), if_facing_north (heading)
                if op == IF_FLAG:  # vacuum-7: memory, which noise never flips
                    i = go[i] if flag else alt[i]
                    continue
                if op >= IF_CLEANED_LEFT:  # vacuum-4: the cleaned map beside the robot
                    cond = seen[pos + step[(h + (3 if op == IF_CLEANED_LEFT else 1)) & 3]] != 0
                else:
                    word = sense[pos * 4 + h] | (seen[pos + step[h]] << CLEANED_BIT)
                    cond = ((word >> (op - IF_AHEAD)) & 1) != 0
                if noise > 0.0:
                    rng[0] = xorshift32(rng[0])
                    if rng[0] * 2.3283064365386963e-10 < noise:
                        cond = not cond
                i = go[i] if cond else alt[i]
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
    trace = no_trace()
    rng = np.zeros(1, dtype=np.int64)
    go, alt, roots = thread_programs(codes, ends, offsets)
    largest = 0
    for j in range(n_case):
        largest = max(largest, shapes[j, 0] * shapes[j, 1])
    goto = goto_scratch(largest if plans(codes) else 0)
    for j in range(n_case):
        rows = shapes[j, 0]
        cols = shapes[j, 1]
        grid = grids[grid_offsets[j]:grid_offsets[j] + rows * cols].reshape((rows, cols))
        scratch = np.zeros((rows, cols), dtype=np.uint8)
        sense = sense_table(grid)
        s = case_seed(seed, j)
        for k in range(n_prog):
            rng[0] = s
            res = run_vacuum((codes, go, alt, roots[k]), (grid, sense, starts[j, 0], starts[j, 1], starts[j, 2],
                                                           budgets[j]), (noise, rng), skip, (scratch, goto), trace)
            for q in range(5):
                out[k, j, q] = res[q]
