"""Primitive pools, program text (parse/format, no eval) and the tree -> opcode encoding.

Names load on first use (gpvac._lazy).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "CONTROL": "_table", "MOTOR": "_table", "SENSOR": "_table", "VALUE": "_table",
    "ConstantSpec": "_table", "Primitive": "_table", "PrimitiveSet": "_table",
    "get_primitive_set": "registry", "primitive_set_ids": "registry",
    "LAWNMOWER": "lawnmower",
    "MAX_DEPTH": "text", "Node": "text", "Program": "text", "format_program": "text",
    "load_program_file": "text", "parse_program": "text", "prefix_height": "text", "program_file_text": "text",
    "VACUUM": "vacuum", "VACUUM2": "vacuum", "VACUUM3": "vacuum", "VACUUM4": "vacuum",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
