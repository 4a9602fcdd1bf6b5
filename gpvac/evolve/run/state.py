"""A run's state as plain values: what a checkpoint holds and an Evolver resumes from; and what
a finished (or interrupted) run returns, a GP run's or a network run's."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from gpvac.errors import CheckpointError


def python_state_to_json(state) -> list:
    version, internal, gauss = state
    return [version, list(internal), gauss]


def python_state_from_json(data) -> tuple:
    version, internal, gauss = data
    return (int(version), tuple(int(x) for x in internal), gauss)


@dataclass
class RunOutcome:
    """What ``evolve``/``resume`` (and ``evolve_network``) return: the run folder, the last
    generation, the best so far, whether it was interrupted, the closing table, and (GP runs)
    the seconds per phase, and under racing its counts (``Racer.counts``)."""

    run_dir: Path
    generation: int
    best: dict | None
    interrupted: bool = False
    table: str = ""
    phases: dict = field(default_factory=dict)
    racing: dict | None = None


@dataclass(frozen=True)
class RunState:
    """Everything needed to continue a run, as plain values (the checkpoint's content)."""

    generation: int                       # the last finished generation; -1 before generation 0
    population: tuple[tuple[str, float], ...]
    hall_of_fame: tuple[tuple[str, float], ...]
    logbook: tuple[dict, ...]
    python_random: list
    numpy_random: dict
    evaluations: int = 0
    best: dict | None = None              # {"program", "fitness", "generation"}
    solved_generation: int | None = None
    # population and hall-of-fame entries are (text, fitness), and under world = "staged"
    # (text, grid fitness, robot fitness or None); robot_evaluations counts the robot runs
    robot_evaluations: int = 0

    def to_json(self) -> dict:
        return {"generation": self.generation,
                "population": [list(e) for e in self.population],
                "hall_of_fame": [list(e) for e in self.hall_of_fame],
                "logbook": [dict(r) for r in self.logbook],
                "random_state": {"python": self.python_random, "numpy": self.numpy_random},
                "evaluations": self.evaluations, "best": self.best,
                "solved_generation": self.solved_generation,
                **({"robot_evaluations": self.robot_evaluations} if self.robot_evaluations else {})}

    @classmethod
    def from_json(cls, data: dict) -> "RunState":
        try:
            return cls(int(data["generation"]),
                       tuple(_entry(e) for e in data["population"]),
                       tuple(_entry(e) for e in data["hall_of_fame"]),
                       tuple(dict(r) for r in data["logbook"]),
                       list(data["random_state"]["python"]), dict(data["random_state"]["numpy"]),
                       int(data["evaluations"]), data.get("best"), data.get("solved_generation"),
                       int(data.get("robot_evaluations", 0)))
        except (KeyError, TypeError, ValueError) as err:
            raise CheckpointError(f"run state is incomplete or malformed: {err!r}") from None


def _entry(e) -> tuple:
    """A checkpoint's population entry: [text, fitness] or [text, grid, robot or null]."""
    if len(e) == 2:
        return (str(e[0]), float(e[1]))
    text, grid, robot = e
    return (str(text), float(grid), None if robot is None else float(robot))
