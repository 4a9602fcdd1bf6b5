"""Studies: independent runs, sealed test rooms, controls at equal evaluations, room-level tests.

- :mod:`~gpvac.science.study.config` -- ``experiments/study*.toml`` -> :class:`StudyConfig`
  (:func:`load_study_config`)
- :mod:`~gpvac.science.study.runs` -- the run folders of a study (run or resumed)
- :mod:`~gpvac.science.study.scoring` -- programs on the validation (or test) rooms, robot world;
  :func:`pick_record` (validation-best within a collision budget)
- :mod:`~gpvac.science.study.controls` -- random search, generation 0, one-primitive and
  hand-written programs
- :mod:`~gpvac.science.study.peers` -- peer methods (a network genome) on the same rooms
- :mod:`~gpvac.science.study.testing` -- SimRobot on the test rooms, cached
- :mod:`~gpvac.science.study.report` -- tables and statistics
- :mod:`~gpvac.science.study.orchestrate` -- :func:`run_study`, the whole study
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "config": ("StudyConfig", "load_study_config", "study_config_from_dict", "HAND_STRATEGIES"),
    "runs": ("plan_runs", "RunPlan"),
    "scoring": ("RoomSetScorer", "pick_record"),
    "peers": ("Peer", "plan_peer_runs"),
    "orchestrate": ("run_study",),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
