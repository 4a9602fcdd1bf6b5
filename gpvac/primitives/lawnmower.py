"""Koza's lawnmower set (Genetic Programming II, ch. 8) on the same engine, as a GP check.

A toroidal lawn (8 x 8 by default). The program runs once; the mower stops after 100 moves
(``mow`` or ``frog``) or 100 ``left`` turns, whichever comes first. Every function evaluates
all its arguments left to right, then acts; values are vectors mod 8.
"""

from gpvac.primitives._table import CONTROL, MOTOR, VALUE, ConstantSpec, Primitive, PrimitiveSet

LEFT, MOW, FROG, V8A, PROGN2, VEC = 0, 1, 2, 3, 4, 5

LAWNMOWER = PrimitiveSet(
    name="lawnmower",
    version=1,
    doc="Koza's lawnmower: left, mow, frog, v8a, progn2 and random vector constants.",
    primitives=(
        Primitive("left", 0, LEFT, MOTOR, "Turn 90 degrees left; returns (0,0).", "Turn in place +90 degrees."),
        Primitive("mow", 0, MOW, MOTOR, "Move one square ahead (wrapping) and mow it; returns (0,0).",
                  "Drive one cell ahead."),
        Primitive("frog", 1, FROG, MOTOR,
                  "Jump by the argument vector, taken relative to the heading (x to the right, y ahead), "
                  "and mow the landing square; returns the argument.",
                  "No robot meaning (a teleport): lawnmower programs run only in the grid simulator."),
        Primitive("v8a", 2, V8A, VALUE, "Vector addition modulo 8.", "None."),
        Primitive("progn2", 2, PROGN2, CONTROL, "Run both arguments; return the second's value.", "Sequencing."),
    ),
    constant=ConstantSpec("vec", 2, 0, 7, VEC, "A random constant vector (i, j), 0 <= i, j <= 7."),
)
