"""Numba kernel for Koza's lawnmower on a toroidal lawn, with or without ADFs.

Strategy: every lawnmower function evaluates all its arguments left to right and then acts,
so a post-order walk is exactly Koza's evaluation order. The walk runs with an explicit
frame stack (node, next child) and a value stack of vectors. Once the mower has used its
move limit or its turn limit, nothing can change the lawn any more, so the run stops there.

A program with ADFs (a ``branches(...)`` root) runs in the same walk, with ADF calls on the
explicit stacks. A call node first evaluates its arguments (call by value, left to right, as
Koza and ECJ's ADF do); then it moves their vectors from the value stack to an argument
stack, marks its own frame as "in call" and pushes a frame for the body of the called
branch. When that body's frame finishes, its value is on the value stack; the call frame pops
its arguments and is done. ``argJ`` reads the argument stack from the base of the innermost
call. A single tree is a program of one branch, its result-producing one, with no calls.

No branch calls itself or a later one, so each node is on the frame stack at most once and
every stack fits in the program's node count.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives import adf as B
from gpvac.primitives import lawnmower as L
from gpvac.sim._lawn_moves import mower_act, mower_start

LEFT, MOW, FROG, V8A, PROGN2, VEC = L.LEFT, L.MOW, L.FROG, L.V8A, L.PROGN2, L.VEC
ROOT, CALL, ARG = B.ROOT_OPCODE, B.CALL_OPCODE, B.ARG_OPCODE
NCALL, NARG = B.MAX_ADFS, B.MAX_ARGS
IN_CALL = -1


@njit(cache=True, nogil=True)
def run_lawnmower(codes, ends, consts, start, stop, rows, cols, max_moves, max_turns, mowed):
    """Run one lawnmower program once (a single tree or a ``branches(...)`` root).
    Returns (squares mowed, moves, turns)."""
    r, c = mower_start(mowed, rows, cols)
    h = 0
    n_mowed = 1
    moves = 0
    turns = 0
    n = stop - start
    adf = codes[start] == ROOT
    n_args = n * NARG + 1 if adf else 1
    # one allocation, cut into the stacks: frames (node, next child, the argument base to
    # restore when a call returns), values (x, y), arguments (x, y), and where each branch
    # body starts (the root's children; a single tree: the whole program)
    work = np.empty(5 * (n + 1) + 2 * n_args + NCALL + 1, dtype=np.int64)
    frame_node = work[:n + 1]
    frame_child = work[n + 1:2 * (n + 1)]
    frame_base = work[2 * (n + 1):3 * (n + 1)]
    vx = work[3 * (n + 1):4 * (n + 1)]
    vy = work[4 * (n + 1):5 * (n + 1)]
    ax = work[5 * (n + 1):5 * (n + 1) + n_args]
    ay = work[5 * (n + 1) + n_args:5 * (n + 1) + 2 * n_args]
    body = work[5 * (n + 1) + 2 * n_args:]
    nb = 0
    if adf:
        j = start + 1
        while j < stop and nb <= NCALL:
            body[nb] = j
            nb += 1
            j = ends[j]
    else:
        body[0] = start
        nb = 1
    vp = 0
    asp = 0
    abase = 0
    frame_node[0] = body[nb - 1]  # the result-producing branch
    frame_child[0] = body[nb - 1] + 1
    fp = 1
    while fp > 0:
        if moves >= max_moves or turns >= max_turns:
            break
        i = frame_node[fp - 1]
        op = codes[i]
        nxt = frame_child[fp - 1]
        if nxt == IN_CALL:  # the called body finished; its value is on top
            asp = abase
            abase = frame_base[fp - 1]
            fp -= 1
            continue
        end = ends[i]
        if op != LEFT and op != MOW and op != VEC and nxt < end:
            # descend into the next child
            frame_child[fp - 1] = ends[nxt]
            frame_node[fp] = nxt
            frame_child[fp] = nxt + 1
            fp += 1
            continue
        if op >= CALL and op < CALL + NCALL:
            k = op - CALL
            a = 0  # its arity: the number of its children
            q = i + 1
            while q < end:
                a += 1
                q = ends[q]
            frame_base[fp - 1] = abase
            frame_child[fp - 1] = IN_CALL
            vp -= a
            for q in range(a):
                ax[asp + q] = vx[vp + q]
                ay[asp + q] = vy[vp + q]
            abase = asp
            asp += a
            b = body[k]
            frame_node[fp] = b
            frame_child[fp] = b + 1
            fp += 1
            continue
        fp -= 1
        if op == LEFT or op == MOW:
            h, r, c, new = mower_act(op, h, r, c, 0, 0, rows, cols, mowed)
            n_mowed += new
            if op == LEFT:
                turns += 1
            else:
                moves += 1
            vx[vp] = 0
            vy[vp] = 0
            vp += 1
        elif op == VEC:
            vx[vp] = consts[i, 0]
            vy[vp] = consts[i, 1]
            vp += 1
        elif op >= ARG and op < ARG + NARG:
            vx[vp] = ax[abase + op - ARG]
            vy[vp] = ay[abase + op - ARG]
            vp += 1
        elif op == FROG:
            h, r, c, new = mower_act(op, h, r, c, vx[vp - 1], vy[vp - 1], rows, cols, mowed)
            n_mowed += new
            moves += 1
        elif op == V8A:
            vp -= 1
            vx[vp - 1] = (vx[vp - 1] + vx[vp]) % 8
            vy[vp - 1] = (vy[vp - 1] + vy[vp]) % 8
        else:  # PROGN2: keep the second value
            vp -= 1
            vx[vp - 1] = vx[vp]
            vy[vp - 1] = vy[vp]
    return n_mowed, moves, turns


@njit(cache=True, nogil=True)
def evaluate_lawnmower_batch(codes, ends, consts, offsets, rows, cols, max_moves, max_turns, out):
    """``out`` (n_programs, 3) int64 receives (mowed, moves, turns)."""
    mowed = np.zeros((rows, cols), dtype=np.uint8)
    for k in range(offsets.shape[0] - 1):
        res = run_lawnmower(codes, ends, consts, offsets[k], offsets[k + 1], rows, cols, max_moves, max_turns,
                            mowed)
        out[k, 0] = res[0]
        out[k, 1] = res[1]
        out[k, 2] = res[2]
