"""An evolution run and a later joblib.Parallel (gpvac compare) share loky's worker processes."""

import joblib

from gpvac.evolve import evolve, load_config
from gpvac.paths import experiments_dir


def test_joblib_parallel_still_works_after_an_evolution_run_in_the_same_process(tmp_path):
    cfg = load_config(experiments_dir() / "quickstart.toml",
                      ["run.generations=1", "population.size=30", "parallel.workers=2",
                       "rooms.held_out_robot_minutes=0.3"])
    outcome = evolve(cfg, tmp_path / "run", force=True, quiet=True)
    assert (outcome.run_dir / "best.json").is_file()
    squares = joblib.Parallel(n_jobs=2, backend="loky")(joblib.delayed(pow)(i, 2) for i in range(6))
    assert squares == [0, 1, 4, 9, 16, 25]
