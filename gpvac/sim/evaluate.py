"""The Python layer over the grid kernels: fitness cases, batch evaluation, fitness functions.

A fitness case is a room and one of its start poses. ``GridEvaluator`` packs its cases once
(padded grids back to back) and evaluates a whole batch of programs on all of them in one
kernel call; it is a plain object of numpy arrays, so it pickles cheaply to worker processes.
Without sensor noise a batch runs on ``_grid_table``'s per-program tables, with noise on
``_kernels.run_vacuum``; both give the Python reference's numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from gpvac.errors import SimError
from gpvac.primitives.encode import EncodedBatch, encode_programs
from gpvac.primitives.text import Program
from gpvac.sim import DEFAULT_BUDGET_FACTOR
from gpvac.sim import _grid_goto as G
from gpvac.sim import _grid_table as TK
from gpvac.sim import _kernels as K
from gpvac.sim import _lawn_kernels as LK
from gpvac.sim.room import Pose, Room

#: The kernels a noise-free grid evaluation calls (their numba cache decides a cold start).
NOISE_FREE_KERNELS = (TK.case_senses, TK.evaluate_noise_free_batch)

FITNESS_FUNCTIONS = ("coverage", "auc")
STATS = ("cleaned", "actions", "bumps", "turns", "auc")


@dataclass(frozen=True, eq=False)
class FitnessCase:
    """A room and the index of one of its start poses."""

    room: Room
    start: int = 0

    @property
    def pose(self) -> Pose:
        return self.room.starts[self.start]

    @property
    def reachable(self) -> int:
        return self.room.reachable_cells(self.start)

    @property
    def label(self) -> str:
        return f"{self.room.name}#{self.start}"


def cases_for(rooms: Sequence[Room]) -> list[FitnessCase]:
    """One fitness case per start pose of every room."""
    return [FitnessCase(room, k) for room in rooms for k in range(len(room.starts))]


def padded_grid(room: Room) -> np.ndarray:
    grid = np.ones((room.rows + 2, room.cols + 2), dtype=np.uint8)
    grid[1:-1, 1:-1] = room.grid
    return grid


@dataclass(frozen=True)
class GridResults:
    """Per program and case: cells cleaned, actions, bumps, turns, curve area; and coverage."""

    cleaned: np.ndarray
    actions: np.ndarray
    bumps: np.ndarray
    turns: np.ndarray
    auc: np.ndarray
    reachable: np.ndarray  # (n_cases,)
    budgets: np.ndarray    # (n_cases,)

    @property
    def coverage(self) -> np.ndarray:
        return self.cleaned / self.reachable

    @property
    def coverage_auc(self) -> np.ndarray:
        """Mean coverage over the action budget (1.0 = everything cleaned at once)."""
        return self.auc / (self.budgets * self.reachable)

    def fitness(self, function: str = "coverage", bump_penalty: float = 0.0) -> np.ndarray:
        return fitness_values(self, function, bump_penalty)


def fitness_values(results: GridResults, function: str = "coverage", bump_penalty: float = 0.0) -> np.ndarray:
    """Fitness per program, averaged over cases.

    ``coverage``: the final fraction of reachable floor vacuumed. ``auc``: the mean coverage
    over the action budget, which rewards vacuuming early. A bump costs ``bump_penalty``
    cells' worth of coverage.
    """
    if function == "coverage":
        per_case = results.coverage
    elif function == "auc":
        per_case = results.coverage_auc
    else:
        raise SimError(f"unknown fitness function {function!r}; choose one of {', '.join(FITNESS_FUNCTIONS)}")
    if bump_penalty:
        per_case = per_case - bump_penalty * results.bumps / results.reachable
    return per_case.mean(axis=1)


class GridEvaluator:
    """Evaluates batches of vacuum programs on fixed fitness cases with the numba kernel.

    ``skip_cycles`` (default on) fast-forwards a noise-free run once its passes repeat a
    state: identical results, far less work for programs stuck in a loop.
    """

    def __init__(self, cases: Sequence[FitnessCase], budget_factor: float = DEFAULT_BUDGET_FACTOR,
                 noise: float = 0.0, seed: int = 0, skip_cycles: bool = True):
        if not cases:
            raise SimError("a GridEvaluator needs at least one fitness case")
        if not 0.0 <= noise < 0.5:
            raise SimError(f"sensor noise must be in [0, 0.5), got {noise}")
        if budget_factor <= 0:
            raise SimError(f"budget factor must be positive, got {budget_factor}")
        self.labels = [c.label for c in cases]
        self.noise = float(noise)
        self.skip_cycles = bool(skip_cycles)
        self.seed = int(seed) & 0xFFFFFFFF
        grids = [padded_grid(c.room) for c in cases]
        self.shapes = np.array([g.shape for g in grids], dtype=np.int64)
        self.grid_offsets = np.zeros(len(grids), dtype=np.int64)
        self.grid_offsets[1:] = np.cumsum([g.size for g in grids])[:-1]
        self.grids = np.concatenate([g.ravel() for g in grids])
        self.starts = np.array([(c.pose.row + 1, c.pose.col + 1, c.pose.heading) for c in cases], dtype=np.int64)
        self.reachable = np.array([c.reachable for c in cases], dtype=np.int64)
        self.budgets = np.maximum(1, np.round(budget_factor * self.reachable)).astype(np.int64)
        self._senses = None

    @property
    def n_cases(self) -> int:
        return len(self.labels)

    def evaluate(self, programs: Sequence[Program] | EncodedBatch) -> GridResults:
        batch = programs if isinstance(programs, EncodedBatch) else encode_programs(programs)
        out = np.zeros((batch.n_programs, self.n_cases, 5), dtype=np.int64)
        if self.noise == 0.0:  # a table per program (gpvac.sim._grid_table)
            if self._senses is None:  # the grids' sense tables, once
                self._senses = TK.case_senses(self.grids, self.grid_offsets, self.shapes)
            TK.noise_free_kernel(batch.codes)(batch.codes, batch.ends, batch.offsets, self.grids, self._senses,
                                              self.grid_offsets, self.shapes, self.starts, self.budgets,
                                              self.seed, self.skip_cycles, out)
        else:
            K.evaluate_vacuum_batch(batch.codes, batch.ends, batch.offsets, self.grids, self.grid_offsets,
                                    self.shapes, self.starts, self.budgets, self.noise, self.seed,
                                    self.skip_cycles, out)
        return GridResults(out[:, :, 0], out[:, :, 1], out[:, :, 2], out[:, :, 3], out[:, :, 4],
                           self.reachable, self.budgets)


@dataclass(frozen=True)
class RunResult:
    """One program on one room and start, with its path and coverage curve."""

    room: str
    reachable_cells: int
    cells_cleaned: int
    actions: int
    bumps: int
    turns: int
    budget: int
    path: np.ndarray      # (actions + 1, 2) row, col (unpadded)
    curve: np.ndarray     # (actions + 1,) cleaned cells after each action
    cleaned: np.ndarray   # bool (rows, cols)

    @property
    def coverage(self) -> float:
        return self.cells_cleaned / self.reachable_cells

    def as_dict(self) -> dict:
        return {"room": self.room, "reachable_cells": self.reachable_cells,
                "cells_cleaned": self.cells_cleaned, "coverage": round(self.coverage, 6),
                "actions": self.actions, "bumps": self.bumps, "turns": self.turns}


def run_program(program: Program, room: Room, start: int = 0, budget_factor: float = DEFAULT_BUDGET_FACTOR,
                noise: float = 0.0, seed: int = 0, case_index: int = 0) -> RunResult:
    """Run one vacuum program and keep its path (for pictures and the CLI)."""
    if program.pset.name != "vacuum":
        raise SimError(f"run_program runs vacuum programs; this one is for {program.pset.id}")
    if not 0 <= start < len(room.starts):
        raise SimError(f"room {room.name} has {len(room.starts)} start poses; start {start} does not exist")
    case = FitnessCase(room, start)
    batch = encode_programs([program])
    grid = padded_grid(room)
    budget = max(1, int(round(budget_factor * case.reachable)))
    path = np.zeros((budget + 1, 2), dtype=np.int32)
    curve = np.zeros(budget + 1, dtype=np.int32)
    scratch = np.zeros_like(grid)
    rng = np.array([K.case_seed(int(seed) & 0xFFFFFFFF, case_index)], dtype=np.int64)
    p = case.pose
    go, alt, roots = K.thread_programs(batch.codes, batch.ends, batch.offsets)
    cleaned, actions, bumps, turns, _ = K.run_vacuum(
        (batch.codes, go, alt, roots[0]), (grid, K.sense_table(grid), p.row + 1, p.col + 1, p.heading, budget),
        (float(noise), rng), False, (scratch, G.goto_scratch(grid.size)), (True, path, curve))
    return RunResult(room.name, case.reachable, int(cleaned), int(actions), int(bumps), int(turns), budget,
                     path[: actions + 1] - 1, curve[: actions + 1].copy(), scratch[1:-1, 1:-1].astype(bool))


class LawnEvaluator:
    """Koza's lawnmower: a toroidal lawn, one run of the program, move and turn limits."""

    def __init__(self, rows: int = 8, cols: int = 8, max_moves: int = 100, max_turns: int = 100):
        if rows < 1 or cols < 1:
            raise SimError(f"lawn must be at least 1x1, got {rows}x{cols}")
        self.rows, self.cols = int(rows), int(cols)
        self.max_moves, self.max_turns = int(max_moves), int(max_turns)

    @property
    def squares(self) -> int:
        return self.rows * self.cols

    def evaluate(self, programs: Sequence[Program] | EncodedBatch) -> np.ndarray:
        """(n_programs, 3): squares mowed, moves, turns."""
        batch = programs if isinstance(programs, EncodedBatch) else encode_programs(programs)
        out = np.zeros((batch.n_programs, 3), dtype=np.int64)
        LK.evaluate_lawnmower_batch(batch.codes, batch.ends, batch.consts, batch.offsets, self.rows, self.cols,
                                    self.max_moves, self.max_turns, out)
        return out
