"""The network controller's shape, its inputs and outputs, and its genome (a flat weight vector).

Strategy: a small network maps what the Pioneer senses in one 100 ms cycle straight to a
velocity command, the classic controller of evolutionary robotics (Floreano & Mondada's
Khepera experiments). Its inputs, for a robot with S sonars and L light modules:

- S sonar proximities ``1 - min(range, max_range) / max_range`` (0: no echo, 1: touching);
- L light bits (0 or 1);
- the stall flag (1 when either wheel is stalled);
- the measured speed and turn rate as fractions of the body's limits.

One hidden layer of ``hidden`` tanh units (an Elman layer when ``recurrent``: each unit also
sees the hidden layer of the previous cycle) feeds two tanh outputs, read as the commanded
speed and turn rate as fractions of the body's limits. The genome is the weights in one flat
vector, in this order: input weights (hidden x inputs, row by row), hidden biases, the
recurrent weights (hidden x hidden, only when recurrent), output weights (2 x hidden), output
biases. :func:`check_weights` refuses a vector of any other length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gpvac.errors import GpvacError

#: Outputs: speed and turn rate.
N_OUTPUTS = 2
#: Inputs beside the sonars and lights: stall, speed, turn rate.
N_EXTRA_INPUTS = 3
#: The genome's kind in best.json and in a run config's [genome] section.
KIND = "network"


@dataclass(frozen=True)
class NetworkShape:
    """How many inputs, hidden units and whether the hidden layer is recurrent."""

    inputs: int
    hidden: int = 8
    recurrent: bool = True

    def __post_init__(self):
        for name, low in (("inputs", 1), ("hidden", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise GpvacError(f"network {name} must be a whole number >= {low}, got {value!r}")
        object.__setattr__(self, "inputs", int(self.inputs))
        object.__setattr__(self, "hidden", int(self.hidden))
        object.__setattr__(self, "recurrent", bool(self.recurrent))

    @classmethod
    def for_body(cls, body, hidden: int = 8, recurrent: bool = True) -> "NetworkShape":
        """The shape whose inputs fit ``body`` (its sonars and light modules)."""
        return cls(len(body.sonar_poses) + len(body.light_poses) + N_EXTRA_INPUTS, hidden, recurrent)

    @property
    def n_weights(self) -> int:
        h, i = self.hidden, self.inputs
        return h * i + h + (h * h if self.recurrent else 0) + N_OUTPUTS * h + N_OUTPUTS

    @property
    def label(self) -> str:
        kind = "recurrent" if self.recurrent else "feed-forward"
        return f"{kind} {self.inputs}-{self.hidden}-{N_OUTPUTS}, {self.n_weights} weights"

    def as_array(self) -> np.ndarray:
        """(inputs, hidden, recurrent) as int64, for the kernels."""
        return np.array([self.inputs, self.hidden, int(self.recurrent)], dtype=np.int64)


def check_weights(shape: NetworkShape, weights, where: str = "network genome") -> np.ndarray:
    """``weights`` as a float64 vector of ``shape.n_weights`` finite numbers, or a GpvacError
    that names ``where``, the length found and the length needed."""
    try:
        w = np.asarray(weights, dtype=np.float64)
    except (TypeError, ValueError):
        raise GpvacError(f"{where}: weights must be a list of numbers") from None
    if w.ndim != 1:
        raise GpvacError(f"{where}: weights must be a flat list of numbers, got an array of shape {w.shape}")
    if w.shape[0] != shape.n_weights:
        raise GpvacError(f"{where}: {w.shape[0]} weights, but a {shape.label.split(',')[0]} network needs "
                         f"{shape.n_weights}; the genome belongs to another network shape (check inputs, "
                         f"hidden and recurrent) or the file is damaged")
    if not np.all(np.isfinite(w)):
        raise GpvacError(f"{where}: weights must be finite numbers (found NaN or infinity)")
    return w


def check_body(shape: NetworkShape, body, where: str = "network genome") -> None:
    """Refuse a network whose inputs do not fit ``body``'s sensors."""
    need = NetworkShape.for_body(body, shape.hidden, shape.recurrent).inputs
    if shape.inputs != need:
        raise GpvacError(f"{where}: the network has {shape.inputs} inputs, but this robot gives {need} "
                         f"({len(body.sonar_poses)} sonars, {len(body.light_poses)} light modules, "
                         f"{N_EXTRA_INPUTS} more); run it on the robot model it was evolved for")


def genome_dict(shape: NetworkShape, weights) -> dict:
    """The ``genome`` entry of a best.json (weights as exact floats)."""
    w = check_weights(shape, weights)
    return {"kind": KIND, "inputs": shape.inputs, "hidden": shape.hidden, "recurrent": shape.recurrent,
            "outputs": N_OUTPUTS, "weights": [float(x) for x in w]}


def genome_from_dict(entry, where: str = "network genome") -> tuple[NetworkShape, np.ndarray]:
    """(shape, weights) from a best.json ``genome`` entry; a GpvacError names what is wrong."""
    if not isinstance(entry, dict) or entry.get("kind") != KIND:
        raise GpvacError(f"{where}: not a network genome (expected \"kind\": \"{KIND}\")")
    missing = [k for k in ("inputs", "hidden", "recurrent", "weights") if k not in entry]
    if missing:
        raise GpvacError(f"{where}: the network genome lacks {', '.join(missing)}")
    if entry.get("outputs", N_OUTPUTS) != N_OUTPUTS:
        raise GpvacError(f"{where}: outputs = {entry.get('outputs')!r}; gpvac's network has {N_OUTPUTS} "
                         f"(speed, turn rate)")
    if not isinstance(entry["recurrent"], bool):
        raise GpvacError(f"{where}: recurrent must be true or false, got {entry['recurrent']!r}")
    try:
        shape = NetworkShape(entry["inputs"], entry["hidden"], entry["recurrent"])
    except GpvacError as err:
        raise GpvacError(f"{where}: {err}") from None
    return shape, check_weights(shape, entry["weights"], where)


def initial_scale(shape: NetworkShape) -> float:
    """A weight scale that keeps the tanh units off saturation at the start: 1/sqrt(fan-in)."""
    return 1.0 / math.sqrt(shape.inputs + 1)
