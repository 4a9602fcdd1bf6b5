"""gpvac study: sealed room sets, programs of record picked on validation, controls, resume."""

import json

import numpy as np
import pytest

from gpvac.cli import main
from gpvac.science.study import load_study_config, pick_record

EVO = """
[run]
generations = 1
[population]
size = 8
init_max_height = 4
[elitism]
hall_of_fame = 4
elites = 1
[selection]
tournament_size = 3
[fitness]
primitive_set = "vacuum-2"
function = "auc"
world = "robot"
robot_minutes = 0.3
robot_seeds = 2
robot_noise = true
[rooms]
train = ["empty_rectangle"]
[parallel]
workers = 1
"""

STUDY = """
[study]
config = "evo.toml"
runs = 2
[rooms]
train = ["empty_rectangle"]
validation = ["bedroom", "kitchen_island"]
test = ["living_room", "gen:room:8399001"]
[validation]
candidates = 3
[controls]
primitives = ["forward_until_obstacle", "turn_random"]
[test]
minutes = 0.4
seeds = 1
marks = [0.2]
strategies = ["random-bounce"]
workers = 1
"""


def _files(tmp_path, study=STUDY, evo=EVO):
    (tmp_path / "evo.toml").write_text(evo)
    path = tmp_path / "study.toml"
    path.write_text(study)
    return path


def _refused(capsys, args, *words):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("gpvac: error: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err, err
    return err


@pytest.mark.parametrize("old, new, words", [
    ("runs = 2", "runs = 1", ["runs = 1", "at least 2"]),
    ('validation = ["bedroom", "kitchen_island"]', 'validation = ["bedroom", "living_room"]',
     ["'living_room'", "validation and test", "disjoint"]),
    ('train = ["empty_rectangle"]\nvalidation', 'train = ["bedroom"]\nvalidation', ["'bedroom'", "train and validation"]),
    ('test = ["living_room", "gen:room:8399001"]', "test = []", ["test is empty"]),
    ('primitives = ["forward_until_obstacle", "turn_random"]', 'primitives = ["goto_uncleaned"]',
     ["'goto_uncleaned'", "not a terminal of vacuum-2"]),
    ('primitives = ["forward_until_obstacle", "turn_random"]',
     'primitives = ["turn_random"]\nprograms = ["GOTO"]', ["goto_uncleaned.txt", "pool vacuum-2"]),
    ('strategies = ["random-bounce"]', 'strategies = ["roomba"]', ["'roomba'", "hand strategy"]),
    ('runs = 2', 'runs = 2\nset = ["selection.method=nsga2", "selection.objectives=[\\"fitness\\"]"]',
     ["nsga2", "one objective"]),
    ("[controls]\n", "[controls]\nrandom_search_racing = true\n", ["random_search_racing", "robot_racing is off"]),
], ids=["one-run", "validation-and-test", "train-and-validation", "empty-test", "unknown-primitive",
        "program-of-another-pool", "unknown-strategy", "nsga2-one-objective", "raced-search-unraced-runs"])
def test_bad_studies_are_refused_before_anything_runs(tmp_path, capsys, old, new, words):
    from gpvac.paths import programs_dir

    text = STUDY.replace(old, new).replace("GOTO", str(programs_dir() / "goto_uncleaned.txt"))
    assert text != STUDY
    _refused(capsys, ["study", str(_files(tmp_path, text)), "--out", str(tmp_path / "out")], *words)
    assert not (tmp_path / "out").exists()


def test_a_start_pose_the_robot_does_not_fit_is_refused_before_anything_runs(tmp_path, capsys):
    """With robot_starts = 2 every training and validation room must hold the robot at start 1
    too; the study says which room does not, before a run spends minutes on it."""
    text = STUDY.replace('validation = ["bedroom", "kitchen_island"]', 'validation = ["bedroom", "gen:home:8800001"]')
    text = text.replace("runs = 2", 'runs = 2\nset = ["fitness.robot_starts=2"]')
    _refused(capsys, ["study", str(_files(tmp_path, text)), "--out", str(tmp_path / "out")],
             "[rooms] validation", "'gen:home:8800001'", "start 1", "robot_starts")
    assert not (tmp_path / "out").exists()


def test_collision_budget_none_met_names_the_closest():
    rec = pick_record(["a", "b", "c"], [0.9, 0.8, 0.7], [3.0, 1.5, 2.0], budget=1.0)
    assert rec["program"] == "b" and not rec["within_budget"]
    assert "no candidate meets the collision budget of 1" in rec["note"] and "1.50" in rec["note"]
    rec = pick_record(["a", "b", "c"], [0.9, 0.8, 0.7], [3.0, 1.5, 0.5], budget=2.0)
    assert rec["program"] == "b" and rec["within_budget"] and not rec["note"]  # best within budget
    assert pick_record(["a", "b"], [0.9, 0.8], [3.0, 1.5], budget=0)["program"] == "a"  # no budget


def test_a_small_study_end_to_end_and_resumed(tmp_path, capsys):
    path = _files(tmp_path)
    out_dir = ["--out", str(tmp_path / "out")]
    assert main(["study", str(path), "--no-progress", "--record", str(tmp_path / "rec.json"), *out_dir]) == 0
    out = capsys.readouterr().out
    # each stage says what it starts on, for a log read without a progress bar
    stages = ["validation: each run's best", "controls: random search,", "controls: the best of generation 0",
              "validation: the record of main is", "test: 2 sealed test rooms"]
    assert all(line in out for line in stages), out
    assert [out.index(line) for line in stages] == sorted(out.index(line) for line in stages)
    folder = tmp_path / "out" / "study"
    for name in ("summary.md", "summary.json", "test_rooms.md", "runs.csv", "test_curve.png",
                 "validation.json", "runs/main-run00/best.json", "runs/main-run01/checkpoint-000000.json"):
        assert (folder / name).is_file(), name
    assert "Room-level tests" in out and "random-bounce" in out
    val = json.loads((folder / "validation.json").read_text())
    # each run's record is the validation-best of its candidates
    for rec in val["runs"].values():
        best = max(rec["candidates"], key=lambda c: c["validation_fitness"])
        assert rec["validation_fitness"] == best["validation_fitness"]
    # the study's record is the validation-best run record, and --record holds it
    study_rec = val["records"]["main"]
    assert study_rec["validation_fitness"] == max(r["validation_fitness"] for r in val["runs"].values())
    saved = json.loads((tmp_path / "rec.json").read_text())
    assert saved["program"] == study_rec["program"] and saved["chosen_on"] == "validation rooms"
    assert saved["validation_rooms"] == ["bedroom", "kitchen_island"]
    # random search had the evaluations of its run
    state = json.loads((folder / "runs/main-run00/checkpoint-000001.json").read_text())
    rs = json.loads((folder / "controls/random-00.json").read_text())
    assert rs["evaluations"] == state["evaluations"]
    # the test ran on the test rooms only, room-level tests over both
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["test_rooms_run"] == ["gen:room:8399001", "living_room"]
    assert {c["versus"] for c in summary["comparisons"]} >= {"random-search", "generation-0", "random-bounce"}
    assert all(c["rooms"] == 2 for c in summary["comparisons"])
    first = (folder / "summary.json").read_bytes()
    # resumed: nothing reruns, the same numbers
    assert main(["study", str(path), "--no-progress", *out_dir]) == 0
    assert "finished earlier" in capsys.readouterr().out
    assert (folder / "summary.json").read_bytes() == first
    # the same configs in another folder (another checkout, an installed wheel) resume it too
    moved = tmp_path / "elsewhere"
    moved.mkdir()
    assert main(["study", str(_files(moved)), "--no-progress", *out_dir]) == 0
    assert "finished earlier" in capsys.readouterr().out
    assert (folder / "summary.json").read_bytes() == first
    # a changed config is refused, naming the change; nothing is lost
    _refused(capsys, ["study", str(_files(tmp_path, STUDY.replace("seeds = 1", "seeds = 2"))), *out_dir],
             "another config", "test.seeds: 1 -> 2")
    assert (folder / "summary.json").read_bytes() == first


def test_study_configs_in_experiments_load():
    from gpvac.paths import experiments_dir
    from gpvac.science.study import plan_runs

    paths = sorted(experiments_dir().glob("study*.toml"))  # the study of record, the reactive study, the pilots
    assert {"study.toml", "study-reactive.toml", "study-guard.toml"} <= {p.name for p in paths}
    for path in paths:
        study = load_study_config(path)
        assert len(study.rooms.test) >= (4 if path.stem == "study-quickstart" else 30)  # the toy one
        assert not set(study.rooms.test) & (set(study.rooms.train) | set(study.rooms.validation))
        plans = plan_runs(study, study.folder)
        assert len(plans) == study.study.runs * len(study.variants)


NEURO = EVO.replace("[elitism]", "[genome]\nkind = \"network\"\nhidden = 2\nrecurrent = false\nsigma = 0.5\n[elitism]")
PEER = '\n[peers.network]\nconfig = "neuro.toml"\nset = ["population.size=4"]\n'


@pytest.mark.parametrize("peer, words", [
    ('\n[peers.network]\nconfig = "evo.toml"\n', ["[peers.network]", "network genome"]),
    ('\n[peers.network]\nconfig = "neuro.toml"\nruns = 1\n', ["[peers.network]", "runs = 1", "at least 2"]),
    ('\n[peers.network]\nconfig = "neuro.toml"\nseed = 3\n', ["[peers.network]", "unknown key 'seed'"]),
    ('\n[peers.main]\nconfig = "neuro.toml"\n', ["[peers.main]", "already has that name"]),
    ('\n[peers.network]\nconfig = "nope.toml"\n', ["[peers.network]", "'nope.toml'", "no such file"]),
], ids=["gp-config", "one-run", "unknown-key", "name-taken", "missing-config"])
def test_bad_peers_are_refused_before_anything_runs(tmp_path, capsys, peer, words):
    (tmp_path / "neuro.toml").write_text(NEURO)
    _refused(capsys, ["study", str(_files(tmp_path, STUDY + peer)), "--out", str(tmp_path / "out")], *words)
    assert not (tmp_path / "out").exists()


def test_a_study_gains_a_network_peer_on_the_same_rooms_without_rerunning_anything(tmp_path, capsys):
    out_dir = ["--out", str(tmp_path / "out")]
    folder = tmp_path / "out" / "study"
    assert main(["study", str(_files(tmp_path)), "--no-progress", *out_dir]) == 0
    capsys.readouterr()
    gp_test = {p.name: p.read_bytes() for p in (folder / "test").glob("*.json")}
    (tmp_path / "neuro.toml").write_text(NEURO)
    assert main(["study", str(_files(tmp_path, STUDY + PEER)), "--no-progress", *out_dir]) == 0
    out = capsys.readouterr().out
    assert out.count("finished earlier") == 2 and "network-run00: ran" in out and "network-run01: ran" in out
    # the GP runs' test runs were reused as they were
    assert all((folder / "test" / n).read_bytes() == b for n, b in gp_test.items())
    val = json.loads((folder / "validation.json").read_text())
    peers = val["peer_runs"]
    assert set(peers) == {"network-run00", "network-run01"}
    rec = val["peer_records"]["network"]
    assert rec["validation_fitness"] == max(r["validation_fitness"] for r in peers.values())
    assert all(r["evaluations"] == 4 * 2 for r in peers.values())  # population 4 x generations 0..1
    summary = json.loads((folder / "summary.json").read_text())
    labels = {r["strategy"] for r in summary["strategies"]}
    assert {"network-run00", "network-run01"} <= labels
    # GP's record against the network's, and the network's against the hand strategies
    gp = summary["records"]["main"]["run"]
    pairs = {(c["record"], c["versus"]) for c in summary["comparisons"]}
    assert (gp, rec["run"]) in pairs and (rec["run"], "random-bounce") in pairs
    assert "network (peer)" in (folder / "summary.md").read_text()
    # resumed: nothing reruns, the same numbers
    first = (folder / "summary.json").read_bytes()
    assert main(["study", str(tmp_path / "study.toml"), "--no-progress", *out_dir]) == 0
    assert capsys.readouterr().out.count("finished earlier") == 4
    assert (folder / "summary.json").read_bytes() == first
    # the peer's settings changed: refused, naming its run folder; nothing is lost
    _refused(capsys, ["study", str(_files(tmp_path, STUDY + PEER.replace("size=4", "size=5"))), *out_dir],
             "network-run00", "different run", "[peers.network]")
    assert (folder / "summary.json").read_bytes() == first


def test_a_control_that_is_also_the_best_primitive_keeps_its_own_row(tmp_path, capsys):
    """The best hand-written program and the best primitive are the same program here: it runs
    once on the test rooms, and both controls get their row, each test room counted once."""
    (tmp_path / "fuo.txt").write_text("; primitive-set: vacuum-2\nforward_until_obstacle\n")
    text = STUDY.replace('primitives = ["forward_until_obstacle", "turn_random"]',
                         'primitives = ["forward_until_obstacle"]\nprograms = ["fuo.txt"]')
    assert main(["study", str(_files(tmp_path, text)), "--no-progress", "--out", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    summary = json.loads((tmp_path / "out" / "study" / "summary.json").read_text())
    rows = {r["strategy"]: r for r in summary["strategies"]}
    assert rows["best-hand-written"]["reached_90"].endswith("/2")
    assert rows["primitive:forward_until_obstacle"]["reached_90"].endswith("/2")
    assert {c["versus"] for c in summary["comparisons"]} >= {"best-hand-written", "primitive:forward_until_obstacle"}


def test_raced_random_search_scores_what_goes_on_as_in_full(tmp_path, monkeypatch):
    """[controls] random_search_racing: the first chunk on every case, later chunks on half the
    cases first; a program that goes on has the float it has without racing, one that stops
    keeps its first-case mean (two cases here), and fewer cases are simulated."""
    from gpvac.evolve import load_config
    from gpvac.science.study import controls as C

    (tmp_path / "evo.toml").write_text(EVO.replace("robot_noise = true", "robot_noise = true\nrobot_racing = true"))
    cfg = load_config(tmp_path / "evo.toml")
    monkeypatch.setattr(C, "RANDOM_CHUNK", 6)  # three chunks of the 18 programs
    full = dict(C.random_search(cfg, 18, 0, 1, tmp_path / "full.json"))
    raced = dict(C.random_search(cfg, 18, 0, 1, tmp_path / "raced.json", racing=True))
    assert set(raced) == set(full) and len(full) > 12
    saved = json.loads((tmp_path / "raced.json").read_text())
    counts = saved["racing_counts"]
    assert saved["racing"] and counts["stopped"] > 0 and counts["case_runs"] < counts["case_runs_full"]
    went_on = [t for t in full if raced[t] == full[t]]
    assert len(went_on) >= len(full) - counts["stopped"]
    # a program that stopped keeps its score on the first round's case (case 0 of the two)
    from gpvac.evolve import EvaluationPool, Problem
    from gpvac.primitives import parse_program

    stopped = [t for t in full if raced[t] != full[t]]
    assert stopped
    problem = Problem(cfg)
    with EvaluationPool(problem.spec, 1) as pool:
        first = pool.evaluate([parse_program(t, cfg.primitive_set) for t in stopped], 0, "robot", cases=(0,))
    assert [raced[t] for t in stopped] == [float(np.mean(row)) for row in first]
    best = max(full, key=full.get)
    assert raced[best] == full[best] and max(raced, key=raced.get) == best
    # the cache knows which it holds: the unraced file is not taken for a raced search
    assert not json.loads((tmp_path / "full.json").read_text()).get("racing")


def test_a_random_search_stopped_part_way_goes_on_from_its_last_chunk_to_the_same_floats(tmp_path, monkeypatch):
    """Ctrl-C during a random search (here: raised by its progress bar after the second chunk)
    keeps the chunks scored; the search goes on from there and ends as one that ran on,
    racing threshold and counters included, and its partial file goes."""
    from gpvac.evolve import load_config
    from gpvac.science.study import controls as C

    (tmp_path / "evo.toml").write_text(EVO.replace("robot_noise = true", "robot_noise = true\nrobot_racing = true"))
    cfg = load_config(tmp_path / "evo.toml")
    monkeypatch.setattr(C, "RANDOM_CHUNK", 6)  # three chunks of the 18 programs
    whole = C.random_search(cfg, 18, 0, 1, tmp_path / "whole.json", racing=True)

    class StopAfter:
        def __init__(self, chunks):
            self.left, self.seen = chunks, 0

        def update(self, n):
            self.seen += n
            self.left -= 1
            if self.left == 0:
                raise KeyboardInterrupt

    stopped = tmp_path / "controls" / "stopped.json"  # a study's first search: its folder is not there yet
    with pytest.raises(KeyboardInterrupt):
        C.random_search(cfg, 18, 0, 1, stopped, StopAfter(2), racing=True)
    partial = tmp_path / "controls" / "stopped.partial.json"
    assert len(json.loads(partial.read_text())["values"]) == 12 and not stopped.exists()
    bar = StopAfter(-1)
    assert C.random_search(cfg, 18, 0, 1, stopped, bar, racing=True) == whole
    assert bar.seen == 18  # the bar starts at the programs already scored
    saved = [json.loads(f.read_text()) for f in (tmp_path / "whole.json", stopped)]
    assert saved[0] == saved[1] and not partial.exists()
