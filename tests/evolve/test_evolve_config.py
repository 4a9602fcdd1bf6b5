"""Run configs: every refusal names the file, section, key and the nearest valid key."""

from pathlib import Path

import pytest

from gpvac.errors import ConfigError
from gpvac.evolve import config_from_dict, load_config
from gpvac.evolve.config.run_config import parse_override

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"

GOOD = """
[run]
name = "tiny"
seed = 3
generations = 2

[population]
size = 20

[rooms]
train = ["empty_rectangle"]
held_out = ["bedroom"]
"""


def write(tmp_path, text, name="cfg.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def refusal(tmp_path, text, *overrides) -> str:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load_config(path, overrides)
    return str(err.value)


def test_good_config_loads_with_defaults_filled(tmp_path):
    cfg = load_config(write(tmp_path, GOOD))
    assert cfg.run.name == "tiny" and cfg.run.seed == 3 and cfg.population.size == 20
    assert cfg.variation.max_height == 17 and cfg.parallel.workers == 2 and cfg.parallel.backend == "loky"
    assert cfg.fitness.function == "coverage" and cfg.fitness.primitive_set == "vacuum-1"


def test_unknown_key_names_key_section_file_and_nearest(tmp_path):
    msg = refusal(tmp_path, GOOD.replace("size = 20", "sise = 20"))
    assert "cfg.toml" in msg and "[population]" in msg and "'sise'" in msg and "did you mean 'size'" in msg


def test_unknown_section_is_refused_with_nearest(tmp_path):
    msg = refusal(tmp_path, GOOD + "\n[selektion]\ntournament_size = 3\n")
    assert "[selektion]" in msg and "did you mean 'selection'" in msg


@pytest.mark.parametrize("line, words", [
    ('size = "big"', ["[population]", "size", "expected an integer"]),
    ("size = 1", ["[population]", "size", "at least 2"]),
    ("size = 2.5", ["size", "expected an integer"]),
    ("size = true", ["size", "expected an integer"]),
])
def test_wrong_type_or_range_in_population(tmp_path, line, words):
    msg = refusal(tmp_path, GOOD.replace("size = 20", line))
    assert "cfg.toml" in msg
    for w in words:
        assert w in msg


@pytest.mark.parametrize("section, line, words", [
    ("variation", "crossover_probability = 1.5", ["crossover_probability", "at most 1.0"]),
    ("variation", 'crossover = "two_point"', ["crossover", "one_point", "leaf_biased"]),
    ("variation", 'mutation = ["uniform", "shrinc"]', ["mutation", "'shrinc'", "did you mean 'shrink'"]),
    ("fitness", "sensor_noise = 0.5", ["sensor_noise", "below 0.5"]),
    ("fitness", 'function = "mowed"', ["function", "does not apply", "vacuum-1"]),
    ("fitness", 'primitive_set = "vacum"', ["primitive_set", "unknown primitive set"]),
    ("selection", "fitness_first = 1", ["fitness_first", "true or false"]),
    ("selection", "parsimony_size = 2.5", ["parsimony_size", "at most 2.0"]),
    ("parallel", 'backend = "dask"', ["address", "dask scheduler"]),
    ("elitism", "elites = 20", ["elites", "below [population] size"]),
])
def test_value_refusals(tmp_path, section, line, words):
    msg = refusal(tmp_path, GOOD + f"\n[{section}]\n{line}\n")
    for w in words:
        assert w in msg, msg


def test_cross_checks(tmp_path):
    assert "init_min_height" in refusal(tmp_path, GOOD.replace("size = 20", "size = 20\ninit_min_height = 7"))
    no_rooms = GOOD.replace('train = ["empty_rectangle"]', "train = []")
    assert "no training rooms" in refusal(tmp_path, no_rooms)
    lawn_with_rooms = GOOD + '\n[fitness]\nprimitive_set = "lawnmower"\n'
    assert "does not apply" in refusal(tmp_path, lawn_with_rooms)


def test_unknown_room_is_refused_when_the_run_starts(tmp_path):
    from gpvac.evolve import Problem

    cfg = load_config(write(tmp_path, GOOD.replace('"bedroom"', '"bedrom"')))
    with pytest.raises(ConfigError) as err:
        Problem(cfg)
    assert "held_out" in str(err.value) and "bedroom" in str(err.value)


def test_set_overrides_any_key_and_is_checked(tmp_path):
    path = write(tmp_path, GOOD)
    cfg = load_config(path, ["population.size=50", "run.name=other", "variation.crossover=leaf_biased",
                             'rooms.train=["living_room", "bedroom"]', "fitness.sensor_noise=0.05"])
    assert cfg.population.size == 50 and cfg.run.name == "other" and cfg.variation.crossover == "leaf_biased"
    assert cfg.rooms.train == ("living_room", "bedroom") and cfg.fitness.sensor_noise == 0.05
    msg = refusal(tmp_path, GOOD, "population.sise=50")
    assert "--set population.sise=50" in msg and "did you mean 'size'" in msg
    assert "expected an integer" in refusal(tmp_path, GOOD, "population.size=many")
    assert "section.key=value" in refusal(tmp_path, GOOD, "population.size")
    assert parse_override("run.target_fitness=none") == ("run", "target_fitness", "none")


def test_room_files_resolve_against_the_config_folder(tmp_path):
    (tmp_path / "rooms").mkdir()
    (tmp_path / "rooms" / "box.txt").write_text("#####\n#^..#\n#...#\n#####\n")
    cfg = load_config(write(tmp_path, GOOD.replace('"empty_rectangle"', '"rooms/box.txt"')))
    assert cfg.rooms.train == (str((tmp_path / "rooms" / "box.txt").resolve()),)


def test_resolved_config_text_loads_back_identically(tmp_path):
    cfg = load_config(write(tmp_path, GOOD), ["run.target_fitness=0.9"])
    again = load_config(write(tmp_path, cfg.toml_text("a header"), "resolved.toml"))
    assert again.to_dict() == cfg.to_dict()
    assert config_from_dict(cfg.to_dict()).to_dict() == cfg.to_dict()


@pytest.mark.parametrize("name", ["quickstart", "vacuum", "lawnmower", "situated"])
def test_shipped_configs_load(name):
    cfg = load_config(EXPERIMENTS / f"{name}.toml")
    assert cfg.run.name == name


def test_paper_scale_config_is_paper_scale():
    from gpvac.evolve.evaluation.problem import room_specs

    cfg = load_config(EXPERIMENTS / "vacuum.toml")
    assert cfg.population.size >= 300 and cfg.run.generations >= 50
    train = room_specs(cfg, 0)
    assert len(train) >= 12 and any(s.startswith("gen:") for s in train)
    assert room_specs(cfg, 1)


def test_lawnmower_config_has_kozas_settings():
    cfg = load_config(EXPERIMENTS / "lawnmower.toml")
    assert cfg.fitness.primitive_set == "lawnmower-1" and cfg.fitness.function == "mowed"
    assert (cfg.lawn.rows, cfg.lawn.cols, cfg.lawn.max_moves, cfg.lawn.max_turns) == (8, 8, 100, 100)
    assert cfg.variation.max_height == 17 and cfg.run.generations == 50
    assert (cfg.population.init_min_height, cfg.population.init_max_height) == (2, 6)


@pytest.mark.parametrize("name, pool", [("situated.toml", "vacuum-2"), ("situated-vacuum1.toml", "vacuum-1")])
def test_situated_configs_score_every_program_on_the_robot(name, pool):
    cfg = load_config(EXPERIMENTS / name)
    assert cfg.fitness.world == "robot" and cfg.primitive_set.id == pool
    assert cfg.population.size >= 100 and cfg.rooms.held_out and cfg.rooms.held_out_robot_minutes > 0


def test_situated_paper_config_is_paper_scale_in_the_robots_own_world():
    cfg = load_config(EXPERIMENTS / "situated-paper.toml")
    assert (cfg.population.size, cfg.run.generations) == (500, 60)
    assert cfg.fitness.world == "robot" and cfg.primitive_set.id == "vacuum-3"
    assert cfg.fitness.robot_noise and cfg.fitness.robot_minutes == 10.0 and len(cfg.rooms.train) == 12


def test_a_robot_runs_digest_text_is_unchanged_by_the_early_stop_keys_left_off():
    from gpvac.evolve.evaluation.problem import RobotSpec

    assert repr(RobotSpec(10.0, 1, 1, False, "auc", 0.01, 1)) == (
        "RobotSpec(minutes=10.0, seeds=1, starts=1, noise=False, function='auc', bump_penalty=0.01, base_seed=1)")
    assert "early_stop='window'" in repr(RobotSpec(10.0, 1, 1, False, "auc", 0.0, 1, "window", 30.0))
