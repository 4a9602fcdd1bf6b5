"""Science: compare strategies across rooms, and Koza's computational effort over run folders.

- :mod:`~gpvac.science.compare` -- :func:`run_comparison` (continuous world) and
  :func:`run_grid_comparison` (grid programs), :func:`load_compare_config`
- :mod:`~gpvac.science.effort` -- Koza's computational effort statistic
- :mod:`~gpvac.science.effort_runs` -- :func:`effort_of_runs` over finished run folders and
  :func:`run_batch` (K seeded runs of one config)

Names load on first use, so a compare worker imports only what it runs.
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "Effort": "effort", "computational_effort": "effort", "runs_needed": "effort",
    "first_success": "effort",
    "CompareConfig": "_compare_config", "load_compare_config": "_compare_config",
    "compare_config_from_dict": "_compare_config",
    "Comparison": "compare", "run_comparison": "compare", "run_grid_comparison": "compare",
    "RunsEffort": "effort_runs", "effort_of_runs": "effort_runs", "run_batch": "effort_runs",
    "format_effort": "effort_runs",
    "format_csv": "_compare_table", "format_json": "_compare_table", "format_markdown": "_compare_table",
    "format_text": "_compare_table",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
