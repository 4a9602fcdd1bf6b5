"""Numba kernel for Koza's lawnmower on a toroidal lawn.

Strategy: every lawnmower function evaluates all its arguments left to right and then acts,
so a post-order walk is exactly Koza's evaluation order. The walk runs with an explicit
frame stack (node, next child) and a value stack of vectors. Once the mower has used its
move limit or its turn limit, every further action is ignored (the mower has stopped).
A program with ADFs (a ``branches`` root) runs in ``_lawn_adf_kernel``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives import lawnmower as L
from gpvac.primitives.adf import ROOT_OPCODE as ROOT
from gpvac.sim._lawn_adf_kernel import run_lawnmower_adf
from gpvac.sim._lawn_moves import mower_act, mower_start

LEFT, MOW, FROG, V8A, PROGN2, VEC = L.LEFT, L.MOW, L.FROG, L.V8A, L.PROGN2, L.VEC


@njit(cache=True, nogil=True)
def run_lawnmower(codes, ends, consts, start, stop, rows, cols, max_moves, max_turns, mowed):
    """Run one lawnmower program once. Returns (squares mowed, moves, turns)."""
    r, c = mower_start(mowed, rows, cols)
    h = 0
    n_mowed = 1
    moves = 0
    turns = 0
    n = stop - start
    frame_node = np.empty(n + 1, dtype=np.int64)
    frame_child = np.empty(n + 1, dtype=np.int64)
    vx = np.empty(n + 1, dtype=np.int64)
    vy = np.empty(n + 1, dtype=np.int64)
    fp = 0
    vp = 0
    frame_node[0] = start
    frame_child[0] = start + 1
    fp = 1
    while fp > 0:
        i = frame_node[fp - 1]
        op = codes[i]
        end = ends[i]
        nxt = frame_child[fp - 1]
        if op != LEFT and op != MOW and op != VEC and nxt < end:
            # descend into the next child
            frame_child[fp - 1] = ends[nxt]
            frame_node[fp] = nxt
            frame_child[fp] = nxt + 1
            fp += 1
            continue
        fp -= 1
        stopped = moves >= max_moves or turns >= max_turns
        if op == LEFT or op == MOW:
            if not stopped:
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
        elif op == FROG:
            if not stopped:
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
        if codes[offsets[k]] == ROOT:  # a program with ADFs
            res = run_lawnmower_adf(codes, ends, consts, offsets[k], offsets[k + 1], rows, cols,
                                    max_moves, max_turns, mowed)
        else:
            res = run_lawnmower(codes, ends, consts, offsets[k], offsets[k + 1], rows, cols,
                                max_moves, max_turns, mowed)
        out[k, 0] = res[0]
        out[k, 1] = res[1]
        out[k, 2] = res[2]
