"""``gpvac study CONFIG``: independent runs, validation picks, controls, the sealed test."""

from __future__ import annotations

import shutil
from pathlib import Path

from gpvac.cli import add_command

EXAMPLES = """\
  gpvac study study-quickstart                       a whole study at toy scale (minutes; by name)
  gpvac study study-quickstart --no-test             runs, controls and validation only
  gpvac study study-quickstart --record record.json  and copy its program of record
  gpvac study study-quickstart --out studies         the study folder goes to studies/NAME

CONFIG is a study config file (e.g. experiments/study-reactive-scale.toml in a checkout; IPA
rooms need ../shared/maps/ipa beside it or GPVAC_IPA_MAPS) or a built-in one's name.
A study config names an evolution config ([study] config, with set = ["key=value", ...] and
optional [study.variants] name = [...overrides]), runs (independent seeds, at least 2) and
three disjoint room sets: [rooms] train (fitness), validation (picks each run's program of
record and the study's) and test (reported only). Each run is a normal run folder under
STUDY/runs/ (resumable); the controls run at equal evaluations: random search (as many random
programs of the pool as each run evaluated; raced as racing runs are with [controls]
random_search_racing = true), the best of generation 0, every one-primitive
program, the best hand-written program of the pool; all are picked on the validation rooms
and then, with the hand strategies, run on the test rooms on SimRobot ([test] minutes, seeds).
The study folder gets summary.md (median and IQR over runs, room-level Wilcoxon with Holm,
A12, a bootstrap CI of the median difference, TOST +-1 point), test_rooms.md, runs.csv,
test_curve.png (an nsga2 run also leaves front.json and front.png). Running it again resumes what is unfinished; a
changed config is refused. --record copies the study's program of record (validation-picked)
to a file.

A peer method runs beside the GP runs on the same rooms and settings, picked and tested the
same way: [peers.NAME] config = "neuro.toml" (a network genome, CMA-ES), set = [...], runs = N.
A study may gain a peer after it ran; nothing it ran before is run again.
"""


def register(sub) -> None:
    p = add_command(sub, "study", help="a study: independent runs, sealed test rooms, controls, statistics",
                    description="Run or resume a study of evolution against its controls on sealed test rooms.",
                    examples=EXAMPLES)
    p.add_argument("config", help="the study config (TOML), or a built-in one by name, e.g. study-quickstart")
    p.add_argument("--out", metavar="DIR", help="folder that holds the study folder (default [study] output)")
    p.add_argument("--no-test", action="store_true", help="stop after the runs, controls and validation picks")
    p.add_argument("--record", metavar="FILE", help="copy the study's program of record (JSON) here")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=_study)


def _study(args) -> int:
    import dataclasses

    from gpvac.cli._evolve import _release_workers, _sigterm_as_interrupt
    from gpvac.errors import ConfigError
    from gpvac.paths import resolve_config
    from gpvac.science.study import load_study_config, run_study

    study = load_study_config(resolve_config(args.config, "study", "study"))
    if args.out:
        study = dataclasses.replace(study, study=dataclasses.replace(study.study, output=args.out))
    if args.record and Path(args.record).exists() and Path(args.record).is_dir():
        raise ConfigError(f"--record {args.record}: is a folder; name a file, e.g. evolved_record.json")
    try:  # Ctrl-C or SIGTERM: the runs checkpoint, and the busy workers are ended, not waited for
        with _sigterm_as_interrupt():
            run_study(study, progress=False if args.no_progress else None, test=not args.no_test)
    finally:
        _release_workers()
    folder = study.folder
    first = study.variants[0][0]
    if args.record:
        shutil.copyfile(folder / f"record-{first}.json", args.record)
        print(f"program of record ({first}, picked on the validation rooms): {args.record}")
    if not args.no_test:
        print((folder / "summary.md").read_text())
    print(f"study folder: {folder}")
    return 0
