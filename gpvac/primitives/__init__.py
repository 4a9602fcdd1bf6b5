"""Primitive pools, program text (parse/format, no eval) and the tree -> opcode encoding.

Names load on first use (gpvac._lazy).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "_table": ("CONTROL", "MOTOR", "SENSOR", "VALUE", "ConstantSpec", "GUARDS", "Primitive", "PrimitiveSet", "check_guard"),
    "registry": ("get_primitive_set", "primitive_set_ids"),
    "lawnmower": ("LAWNMOWER",),
    "text": ("MAX_DEPTH", "Node", "Program", "format_program", "load_program_file", "parse_program",
        "prefix_height", "program_file_text"),
    "vacuum": ("VACUUM", "VACUUM2", "VACUUM3", "VACUUM4", "VACUUM5", "VACUUM6", "VACUUM7"),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
