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
    "effort": ("Effort", "computational_effort", "runs_needed", "first_success"),
    "_compare_config": ("CompareConfig", "load_compare_config", "compare_config_from_dict"),
    "compare": ("Comparison", "run_comparison", "run_grid_comparison"),
    "effort_runs": ("RunsEffort", "effort_of_runs", "run_batch", "format_effort"),
    "_compare_table": ("format_csv", "format_json", "format_markdown", "format_text"),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
