"""The noise-free grid batch kernel: a program as a table from (where control stands, what
the robot reads) to its next action.

Between two actions the robot's state does not change, so the ifs that run between them all
read the same six sensor bits (obstacle ahead, left and right, cleaned ahead, passed
obstacle left, facing north). Which action runs next is therefore a function of the node
control stands on (a "row": the node after the last action, or the pass's first node) and
of that 6-bit reading (a "word"): 64 entries per node. An entry holds the action's opcode,
whether the pass ends after it, and the row it leaves control on. Entries are filled
lazily, the first time one is needed, by walking the ifs once (as
:func:`gpvac.sim._kernels.run_vacuum` does every time), and kept over all fitness cases of
the program: the batch runs program by program. An entry carries its program's stamp, so a
new program needs no clearing. An action is one table lookup where the interpreter walks a
chain of ifs whose outcomes the CPU mispredicts. The cycle skip's check at each pass start
is made in the same loop, where the pass before ends. Side by side with ``run_vacuum``'s
batch: 1.6x faster on random programs that run their whole budget (bench_grid 1 and 2,
cycle skip off), 1.35x on a paper-scale generation (evolved programs find new cells for
two thirds of their budget, so the cycle skip saves a third), as fast where the skip leaves
a few dozen actions per run.

vacuum-4's ``if_cleaned_left`` / ``_right`` are two more bits of the word (8 bits, 256 entries
per node), read only for a program that has one of them (``wide``), so that the other pools'
tables and speed stay as they were; ``lane_forward`` is ``_grid_goto.grid_walk``, vacuum-7's
``forward_to_opening`` the same walk with ``STOP_OPENING``; vacuum-7's bit of memory (``flip``,
``if_flag``) is one more bit of the word (512 entries per node) for a program that reads it,
and part of the state the cycle skip compares.

Results are identical to ``run_vacuum`` (and so to the Python reference): the same actions,
the same passes, the same cycle skip. With sensor noise every if draws from the case's
stream, so noisy evaluation stays with ``run_vacuum``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.sim._grid_goto import STOP_CLEANED, STOP_OPENING, goto_scratch, grid_goto, grid_walk, no_trace
from gpvac.sim._kernels import (CLEANED_BIT, cycle_check, FORWARD, GOTO, GOTO6, IF_AHEAD, IF_CLEANED_LEFT,
                                IF_CLEANED_RIGHT, IF_FLAG, FLIP, LANE, OPENING, RUN, RUN_CELLS, TURN_LEFT, case_seed,
                                plans, sense_table, thread_programs, xorshift32)

WORDS = 64            # 6 sensor bits
WIDE_WORDS = 256      # ... and vacuum-4's cleaned-left and cleaned-right bits
FLAG_WORDS = 512      # ... and vacuum-7's bit of memory
LEFT_BIT, RIGHT_BIT, FLAG_BIT = IF_CLEANED_LEFT - IF_AHEAD, IF_CLEANED_RIGHT - IF_AHEAD, IF_FLAG - IF_AHEAD
STAMP_SHIFT = 32      # a slot is (program + 1) << 32 | entry: other programs' entries are stale
STAMP_MASK = -1 << STAMP_SHIFT
ENTRY_MASK = (1 << STAMP_SHIFT) - 1
OP_MASK, PASS_ENDS, ROW_SHIFT = 15, 16, 5  # entry = row << 5 | pass_ends << 4 | opcode


@njit(cache=True, nogil=True, inline="always")
def _fill(tab, program, row, word):
    """The entry of (row, word): walk the ifs from the row's node (``a + row``) with that
    reading to the action they lead to; the entry's row is the node that runs after it
    (``root`` where the pass ends)."""
    table, stamp, words = tab
    codes, go, alt, a, root = program
    i = a + row
    while codes[i] >= IF_AHEAD:
        i = go[i] if (word >> (codes[i] - IF_AHEAD)) & 1 else alt[i]
    nxt = go[i]
    if nxt >= 0:
        e = ((nxt - a) << ROW_SHIFT) | codes[i]
    else:
        e = ((root - a) << ROW_SHIFT) | PASS_ENDS | codes[i]
    table[row * words + word] = stamp | e
    return e


@njit(cache=True, nogil=True, inline="always")
def run_table(tab, program, cases, case, rng, skip_cycles, goto, trace, seven):
    """One noise-free run, as ``run_vacuum`` without noise or path. ``tab`` = (table, stamp,
    words): the program's table, its stamp and the words per row (``WORDS``, or
    ``WIDE_WORDS`` for a program that reads vacuum-4's side bits). ``program`` = (codes, go,
    alt, a, root): the batch threaded, the program's first node and its root. ``cases`` =
    (grids, senses, seen): all cases' padded grids back to back, their sense tables, and
    scratch of the same size (this case's part zeroed); cells are indices into them.
    ``case`` = (steps, pos, h, budget): the case's four moves, start cell, heading and
    actions. ``goto`` is ``goto_uncleaned``'s scratch (``_grid_goto.goto_scratch``), ``trace``
    ``_grid_goto.no_trace()`` (nothing is recorded). ``seven``: the batch has one of vacuum-7's
    opcodes (``forward_to_opening``, ``flip``, ``if_flag``), a constant where it is inlined, so
    that in the other pools' loop those branches, the bit and the third row width fold away
    (with them in, a vacuum-1 batch ran about 7 % slower, measured against the loop before
    vacuum-7).
    Returns (cells cleaned, actions, bumps, turns, area under the cleaned-count curve)."""
    table, stamp, words = tab
    a, root = program[3], program[4]
    grids, senses, seen = cases
    steps, pos, h, budget = case
    room = (grids, seen, steps, 1)  # the width only turns a cell into a path row: none kept here
    seen[pos] = 1
    n_clean = 1
    actions, bumps, turns, auc = 0, 0, 0, 0
    # the cycle skip of run_vacuum, its check at every pass start made where the pass before
    # ends (the first pass's check, done here, sets the reference to the start)
    ref = (pos, h, n_clean, 0, 0, 0, 0, 1)
    passes = 1
    row = root - a
    flag = 0  # vacuum-7's bit of memory (the cycle skip's state holds it, as run_vacuum's)
    while budget > 0:
        # int(): without the JIT, uint8 arithmetic would wrap
        word = int(senses[pos * 4 + h] | (seen[pos + steps[h]] << CLEANED_BIT))
        if words != WORDS:  # vacuum-4: the cleaned cells left and right (vacuum-7: and the bit)
            word |= (int(seen[pos + steps[(h + 3) & 3]]) << LEFT_BIT) | (int(seen[pos + steps[(h + 1) & 3]]) << RIGHT_BIT)
            if seven and words == FLAG_WORDS:
                word |= int(np.uint8(flag)) << FLAG_BIT  # unsigned, as the word's other bits
        e = table[row * words + word]
        if e & STAMP_MASK == stamp:
            e &= ENTRY_MASK
        else:
            e = _fill(tab, program, row, word)
        op = e & OP_MASK
        if op == FORWARD:  # without a branch on bump or move, new cell or not
            blocked = word & 1  # the obstacle-ahead bit
            bumps += blocked
            pos += steps[h] * (1 - blocked)
            n_clean += 1 - int(seen[pos])
            seen[pos] = 1
            actions += 1
            auc += n_clean
        elif op == TURN_LEFT:
            h = (h + 3) & 3
            turns += 1
            actions += 1
            auc += n_clean
        elif op < RUN:  # turn_right
            h = (h + 1) & 3
            turns += 1
            actions += 1
            auc += n_clean
        elif op == RUN and not word & 1:  # one action per cell, as run_vacuum
            moved = 0
            while True:
                actions += 1
                pos += steps[h]
                if seen[pos] == 0:
                    seen[pos] = 1
                    n_clean += 1
                moved += 1
                auc += n_clean
                if actions >= budget or moved >= RUN_CELLS or grids[pos + steps[h]]:
                    break
        elif op == RUN:  # into an obstacle: a bump
            bumps += 1
            actions += 1
            auc += n_clean
        elif op == GOTO or op == GOTO6:
            pos, h, actions, bumps, turns, n_clean, auc = grid_goto(
                room, (pos, h, actions, bumps, turns, n_clean, auc), budget, goto, trace)
        elif op == LANE:
            pos, h, actions, bumps, turns, n_clean, auc = grid_walk(
                room, (pos, h, actions, bumps, turns, n_clean, auc), budget, trace, RUN_CELLS, STOP_CLEANED)
        elif seven and op == OPENING:  # vacuum-7
            pos, h, actions, bumps, turns, n_clean, auc = grid_walk(
                room, (pos, h, actions, bumps, turns, n_clean, auc), budget, trace, RUN_CELLS, STOP_OPENING)
        elif seven and op == FLIP:  # vacuum-7: one action, no move
            flag ^= 1
            actions += 1
            auc += n_clean
        else:  # TURN_RANDOM
            rng[0] = xorshift32(rng[0])
            k = (rng[0] * 3) >> 32  # 0 left, 1 right, 2 around
            h = (h + (3 if k == 0 else k)) & 3
            turns += 1
            skip_cycles = False
            actions += 1
            auc += n_clean
        row = e >> ROW_SHIFT
        if actions >= budget:
            break
        if skip_cycles and e & PASS_ENDS:  # a pass starts: the check of run_vacuum
            skip_cycles, actions, bumps, turns, auc, ref = cycle_check(
                pos, h + 4 * flag if seven else h, n_clean, actions, bumps, turns, auc, budget, passes, ref)
            if not skip_cycles and actions >= budget:
                break
            passes += 1
    auc += (budget - actions) * n_clean
    return n_clean, actions, bumps, turns, auc


@njit(cache=True, nogil=True)
def case_senses(grids, grid_offsets, shapes):
    """The sense tables of all cases' grids, back to back as the grids are (computed once per
    evaluator: they depend on the grids only)."""
    senses = np.empty(4 * grids.shape[0], dtype=np.uint8)
    for j in range(shapes.shape[0]):
        a = grid_offsets[j]
        rows, width = shapes[j, 0], shapes[j, 1]
        senses[4 * a:4 * (a + rows * width)] = sense_table(grids[a:a + rows * width].reshape((rows, width)))
    return senses


@njit(cache=True, nogil=True, inline="always")
def _noise_free(batch, cases, seed, skip_cycles, out, seven):
    """The body of ``evaluate_noise_free_batch``: ``batch`` = (codes, ends, offsets), ``cases`` =
    (grids, senses, grid_offsets, shapes, starts, budgets); ``seven``: the batch has vacuum-7's
    opcodes."""
    codes, ends, offsets = batch
    grids, senses, grid_offsets, shapes, starts, budgets = cases
    n_prog = offsets.shape[0] - 1
    n_case = starts.shape[0]
    go, alt, roots = thread_programs(codes, ends, offsets)
    steps = np.empty((n_case, 4), dtype=np.int64)
    for j in range(n_case):
        width = shapes[j, 1]
        steps[j, 0], steps[j, 1], steps[j, 2], steps[j, 3] = -width, 1, width, -1
    seen = np.empty(grids.shape[0], dtype=np.uint8)
    longest = 0
    for k in range(n_prog):
        longest = max(longest, offsets[k + 1] - offsets[k])
    side = (codes == IF_CLEANED_LEFT) | (codes == IF_CLEANED_RIGHT)  # vacuum-4's side bits
    memory = codes == IF_FLAG  # vacuum-7's bit
    table = np.zeros(longest * (FLAG_WORDS if seven and memory.any() else WIDE_WORDS if side.any() else WORDS),
                     dtype=np.int64)
    rng = np.zeros(1, dtype=np.int64)
    goto = goto_scratch(grids.shape[0] if plans(codes) else 1)
    trace = no_trace()
    for k in range(n_prog):
        stamp = (k + 1) << STAMP_SHIFT
        # with seven a False constant, words is one of two constants, as before vacuum-7 (a
        # third value here, even one never taken, made the loop about 6 % slower)
        words = (FLAG_WORDS if seven and memory[offsets[k]:offsets[k + 1]].any()
                 else WIDE_WORDS if side[offsets[k]:offsets[k + 1]].any() else WORDS)
        for j in range(n_case):
            g = grid_offsets[j]
            width = shapes[j, 1]
            seen[g:g + shapes[j, 0] * width] = 0
            rng[0] = case_seed(seed, j)
            res = run_table((table, stamp, words), (codes, go, alt, offsets[k], roots[k]), (grids, senses, seen),
                            (steps[j], g + starts[j, 0] * width + starts[j, 1], starts[j, 2], budgets[j]),
                            rng, skip_cycles, goto, trace, seven)
            for q in range(5):
                out[k, j, q] = res[q]


@njit(cache=True, nogil=True)
def evaluate_noise_free_batch(codes, ends, offsets, grids, senses, grid_offsets, shapes, starts,
                              budgets, seed, skip_cycles, out):
    """``evaluate_vacuum_batch`` without noise (same arguments, less ``noise``, plus the grids'
    ``case_senses``): program by program, each one's table kept over all its cases. For a
    batch without vacuum-7's opcodes (``noise_free_kernel`` picks): in this one their branches
    are compiled out, and a forward_to_opening would run as a turn_random."""
    _noise_free((codes, ends, offsets), (grids, senses, grid_offsets, shapes, starts, budgets), seed, skip_cycles,
                out, False)


@njit(cache=True, nogil=True)
def evaluate_noise_free_batch_seven(codes, ends, offsets, grids, senses, grid_offsets, shapes, starts,
                                    budgets, seed, skip_cycles, out):
    """``evaluate_noise_free_batch`` for a batch with vacuum-7's opcodes (compiled on its first
    use, so that the other pools' first run does not wait for it)."""
    _noise_free((codes, ends, offsets), (grids, senses, grid_offsets, shapes, starts, budgets), seed, skip_cycles,
                out, True)


def noise_free_kernel(codes: np.ndarray):
    """The noise-free batch kernel for a batch's opcodes: ``evaluate_noise_free_batch``, or
    ``evaluate_noise_free_batch_seven`` where one of vacuum-7's opcodes is in it (numpy.isin
    took 0.33 ms, 4 % of a 500-program batch's kernel time)."""
    seven = ((codes == OPENING) | (codes == FLIP) | (codes == IF_FLAG)).any()  # 13 us for 32,000 codes
    return evaluate_noise_free_batch_seven if seven else evaluate_noise_free_batch
