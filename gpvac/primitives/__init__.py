"""Primitive pools, program text (parse/format, no eval) and the tree -> opcode encoding."""

from gpvac.primitives._table import (
    CONTROL, MOTOR, SENSOR, VALUE, ConstantSpec, Primitive, PrimitiveSet,
    get_primitive_set, primitive_set_ids,
)
from gpvac.primitives.lawnmower import LAWNMOWER
from gpvac.primitives.text import (
    MAX_DEPTH, Node, Program, format_program, load_program_file, parse_program, program_file_text,
)
from gpvac.primitives.vacuum import VACUUM

__all__ = [
    "CONTROL", "MOTOR", "SENSOR", "VALUE", "ConstantSpec", "Primitive", "PrimitiveSet",
    "get_primitive_set", "primitive_set_ids", "LAWNMOWER", "VACUUM",
    "MAX_DEPTH", "Node", "Program", "format_program", "load_program_file", "parse_program",
    "program_file_text",
]
