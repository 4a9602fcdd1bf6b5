"""The error contract over every command: each bad value is one located ``gpvac: error:`` line.

A corpus of bad inputs, walked through every sub-command. Each one must end with exit code
2, exactly one line starting with ``gpvac: error:``, and no traceback. Most run in-process
through :func:`gpvac.cli.main` (fast); a few of the nastiest also in real subprocesses.
"""

from __future__ import annotations

import os
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import pytest

from gpvac.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _png_header(path: Path, width: int, height: int) -> None:
    """A PNG whose header says width x height (8-bit grey); its pixel data is a stub."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64))
                     + chunk(b"IEND", b""))


ROOM_OK = "##########\n#^.......#\n#........#\n##########\n"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("corpus")
    f = {"dir": d}

    def w(name, text, binary=False):
        p = d / name
        (p.write_bytes if binary else p.write_text)(text)
        f[name] = p
        return p

    fifo = d / "fifo"
    os.mkfifo(fifo)
    f["fifo"] = fifo
    f["fifo.txt"] = d / "fifo.txt"
    os.mkfifo(f["fifo.txt"])
    f["fifo.toml"] = d / "fifo.toml"
    os.mkfifo(f["fifo.toml"])
    f["fifo.json"] = d / "fifo.json"
    os.mkfifo(f["fifo.json"])
    w("room.txt", ROOM_OK)
    w("badchar.txt", "#####\n#^x.#\n#####\n")
    w("nostart.txt", "#####\n#...#\n#####\n")
    w("blank_inside.txt", "#####\n#^..#\n\n#...#\n#####\n")
    w("latin1.txt", b"#####\n#^\xe9.#\n#####\n", binary=True)
    w("empty.txt", "")
    w("walled.txt", "#####\n##^##\n#####\n")
    w("room.bmp", "not a room")
    w("prog_bad.txt", "forward(\n")
    w("prog_unknown.txt", "fly_to_the_moon\n")
    w("prog_empty.txt", "")
    w("prog_binary.txt", b"\xff\xfe\x00\x01", binary=True)
    w("prog_header.txt", "; primitive-set: vacuum-99\nforward\n")
    w("best_list.json", "[1, 2, 3]")
    w("best_noprog.json", '{"fitness": 1}')
    w("best_badprog.json", '{"program": "if_obstacle_ahead(forward)"}')
    w("best_pset.json", '{"program": "forward", "primitive_set": "nope"}')
    w("best_deep.json", "[" * 100_000 + "]" * 100_000)
    w("best_deep2.json", '{"program": ' + "[" * 100_000 + "]" * 100_000 + "}")
    w("best_trunc.json", '{"program": "forw')
    w("deep.toml", "a = " + "[" * 5000 + "]" * 5000 + "\n")
    w("badsyntax.toml", "[run\nname = 1\n")
    w("unknown_key.toml", "[run]\nnmae = 'x'\n")
    w("unknown_section.toml", "[runn]\nname = 'x'\n")
    w("wrong_type.toml", "[population]\nsize = 'big'\n")
    w("out_of_range.toml", "[population]\nsize = 1\n")
    w("nan.toml", "[variation]\ncrossover_probability = nan\n")
    w("bad_room.toml", "[rooms]\ntrain = ['no_such_room_anywhere']\n")
    w("cmp_bad.toml", "[compare]\nminutes = -1\n")
    w("cmp_unknown.toml", "[compare]\nminuets = 5\n")
    w("cmp_deep.toml", "[compare]\nrooms = " + "[" * 5000 + "]" * 5000 + "\n")
    for res in ("1e-9", "1e6", "1e300", "-1", ".nan", "'abc'", "0"):
        name = f"res_{res.strip('.').strip(chr(39))}.yaml"
        w(name, f"image: map.png\nresolution: {res}\norigin: [0, 0, 0]\nnegate: 0\n"
                f"occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    w("missing_keys.yaml", "image: map.png\n")
    w("dup_keys.yaml", "image: map.png\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                       "occupied_thresh: 0.65\nfree_thresh: 0.196\nresolution: 5\n")
    w("noimage.yaml", "image: nothere.png\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    w("badyaml.yaml", "image: [unclosed\n")
    w("deep.yaml", "a: " + "[" * 5000 + "]" * 5000 + "\n")
    w("fake.png", "this is no png")
    _png_header(d / "huge.png", 20000, 20000)
    f["huge.png"] = d / "huge.png"
    _png_header(d / "big.png", 12000, 12000)
    f["big.png"] = d / "big.png"
    w("a_file", "I am a file")
    run = d / "run_nock"
    run.mkdir()
    f["run_nock"] = run
    deep_ck = d / "run_deep"
    deep_ck.mkdir()
    (deep_ck / "checkpoint-000001.json").write_text("[" * 100_000 + "]" * 100_000)
    f["run_deep"] = deep_ck
    # outputs that must not be written: inputs, links, folders in the way, special places
    prog = d / "prog.txt"
    prog.write_text("if_obstacle_ahead(turn_right, forward)\n")
    f["prog.txt"] = prog
    (d / "victim.txt").write_text("a file a link points at\n")
    os.symlink(d / "victim.txt", d / "link.png")
    os.symlink(d / "victim.txt", d / "link.csv")
    f["link.png"], f["link.csv"] = d / "link.png", d / "link.csv"
    os.symlink(prog, d / "prog_link.txt")
    f["prog_link.txt"] = d / "prog_link.txt"
    lockdir = d / "run_lockdir"
    (lockdir / ".gpvac-lock").mkdir(parents=True)
    f["run_lockdir"] = lockdir
    ckdir = d / "run_ckdir"
    (ckdir / "checkpoint-000001.json").mkdir(parents=True)
    f["run_ckdir"] = ckdir
    foreign = d / "not_a_run"
    foreign.mkdir()
    (foreign / "best.json").write_text('{"my": "own notes"}\n')
    (foreign / "logbook.csv").write_text("date,expense\n")
    f["not_a_run"] = foreign
    big_room = d / "big_room.txt"
    big_room.write_text("#" * 1002 + "\n" + ("#^" + "." * 999 + "#\n") + ("#" + "." * 1000 + "#\n") * 998
                        + "#" * 1002 + "\n")
    f["big_room.txt"] = big_room
    return f


def _cases(f):
    """(id, argv) of every bad input; ``f`` maps fixture names to paths."""
    d = f["dir"]
    A = str(f["a_file"])
    long_name = "x" * 300
    c = []
    # ---- rooms
    c += [("rooms-show-missing", ["rooms", "show", "no_such_room"]),
          ("rooms-show-badchar", ["rooms", "show", f["badchar.txt"]]),
          ("rooms-show-nostart", ["rooms", "show", f["nostart.txt"]]),
          ("rooms-show-blank", ["rooms", "show", f["blank_inside.txt"]]),
          ("rooms-show-latin1", ["rooms", "show", f["latin1.txt"]]),
          ("rooms-show-empty", ["rooms", "show", f["empty.txt"]]),
          ("rooms-show-walled", ["rooms", "show", f["walled.txt"]]),
          ("rooms-show-suffix", ["rooms", "show", f["room.bmp"]]),
          ("rooms-show-devzero", ["rooms", "show", "/dev/zero"]),
          ("rooms-show-fifo", ["rooms", "show", f["fifo.txt"]]),
          ("rooms-show-folder", ["rooms", "show", d]),
          ("rooms-show-start99", ["rooms", "show", "living_room", "--start", "99"]),
          ("rooms-show-start-neg", ["rooms", "show", "living_room", "--start", "-1"]),
          ("rooms-show-scale0", ["rooms", "show", "living_room", "--scale", "0"]),
          ("rooms-show-scale-huge", ["rooms", "show", "living_room", "--scale", "100000"]),
          ("rooms-show-scale-text", ["rooms", "show", "living_room", "--scale", "big"]),
          ("rooms-show-png-missing-dir", ["rooms", "show", "living_room", "--png", d / "no" / "x.png"]),
          ("rooms-show-png-under-file", ["rooms", "show", "living_room", "--png", f"{A}/x.png"]),
          ("rooms-show-png-is-dir", ["rooms", "show", "living_room", "--png", d]),
          ("rooms-show-png-long", ["rooms", "show", "living_room", "--png", d / f"{long_name}.png"]),
          ("rooms-show-res-tiny", ["rooms", "show", f["huge.png"], "--resolution", "1e-9"]),
          ("rooms-show-res-big", ["rooms", "show", f["huge.png"], "--resolution", "1e6"]),
          ("rooms-show-res-1e300", ["rooms", "show", f["huge.png"], "--resolution", "1e300"]),
          ("rooms-show-res-nan", ["rooms", "show", f["huge.png"], "--resolution", "nan"]),
          ("rooms-show-res-neg", ["rooms", "show", f["huge.png"], "--resolution", "-0.05"]),
          ("rooms-show-huge-png", ["rooms", "show", f["huge.png"]]),
          ("rooms-show-big-png", ["rooms", "show", f["big.png"], "--resolution", "0.05"]),
          ("rooms-show-fake-png", ["rooms", "show", f["fake.png"], "--resolution", "0.05"]),
          ("rooms-show-ipa-escape", ["rooms", "show", "ipa:../../../../tmp/x"]),
          ("rooms-show-ipa-abs", ["rooms", "show", "ipa:/etc/passwd"]),
          ("rooms-show-ipa-missing", ["rooms", "show", "ipa:no_such_plan"]),
          ("rooms-show-cut-bad", ["rooms", "show", f"{f['room.txt']}#room=x"]),
          ("rooms-show-cut-missing", ["rooms", "show", "nothere.png#room=2"]),
          ("rooms-show-gen-kind", ["rooms", "show", "gen:castle:1"]),
          ("rooms-show-gen-seed", ["rooms", "show", "gen:home:x"]),
          ("rooms-show-gen-size", ["rooms", "show", "gen:home:1:99x99"]),
          ("rooms-show-yaml-missing", ["rooms", "show", f["missing_keys.yaml"]]),
          ("rooms-show-yaml-noimage", ["rooms", "show", f["noimage.yaml"]]),
          ("rooms-show-yaml-syntax", ["rooms", "show", f["badyaml.yaml"]]),
          ("rooms-show-yaml-deep", ["rooms", "show", f["deep.yaml"]]),
          ("rooms-show-yaml-duplicate-key", ["rooms", "show", f["dup_keys.yaml"]]),
          ("rooms-list-option", ["rooms", "list", "--bogus"])]
    for name in ("1e-9", "1e6", "1e300", "-1", "nan", "abc", "0"):
        c.append((f"rooms-show-yaml-res-{name}", ["rooms", "show", f[f"res_{name}.yaml"]]))
    # ---- run
    prog = str(ROOT / "experiments" / "programs" / "north_south.txt")
    c += [("run-missing-program", ["run", d / "nothere.txt"]),
          ("run-devzero", ["run", "/dev/zero"]),
          ("run-fifo", ["run", f["fifo"]]),
          ("run-fifo-json", ["run", f["fifo.json"]]),
          ("run-folder", ["run", d]),
          ("run-syntax", ["run", f["prog_bad.txt"]]),
          ("run-unknown-primitive", ["run", f["prog_unknown.txt"]]),
          ("run-empty-program", ["run", f["prog_empty.txt"]]),
          ("run-binary-program", ["run", f["prog_binary.txt"]]),
          ("run-bad-header", ["run", f["prog_header.txt"]]),
          ("run-best-list", ["run", f["best_list.json"]]),
          ("run-best-noprog", ["run", f["best_noprog.json"]]),
          ("run-best-badprog", ["run", f["best_badprog.json"]]),
          ("run-best-pset", ["run", f["best_pset.json"]]),
          ("run-best-deep", ["run", f["best_deep.json"]]),
          ("run-best-deep-program", ["run", f["best_deep2.json"]]),
          ("run-best-truncated", ["run", f["best_trunc.json"]]),
          ("run-budget-nan", ["run", prog, "--budget", "nan"]),
          ("run-budget-inf", ["run", prog, "--budget", "inf"]),
          ("run-budget-huge", ["run", prog, "--budget", "1e12"]),
          ("run-budget-neg", ["run", prog, "--budget", "-1"]),
          ("run-budget-zero", ["run", prog, "--budget", "0"]),
          ("run-noise-high", ["run", prog, "--noise", "1.5"]),
          ("run-noise-neg", ["run", prog, "--noise", "-0.5"]),
          ("run-noise-nan", ["run", prog, "--noise", "nan"]),
          ("run-seed-neg", ["run", prog, "--seed", "-1"]),
          ("run-seed-huge", ["run", prog, "--seed", str(2**70)]),
          ("run-start99", ["run", prog, "--room", "living_room", "--start", "99"]),
          ("run-room-missing", ["run", prog, "--room", "nowhere"]),
          ("run-room-devzero", ["run", prog, "--room", "/dev/zero"]),
          ("run-room-big-png", ["run", prog, "--room", f["big.png"]]),
          ("run-res-bad", ["run", prog, "--room", f["huge.png"], "--resolution", "1e300"]),
          ("run-png-missing-dir", ["run", prog, "--png", d / "no" / "x.png"]),
          ("run-png-under-file", ["run", prog, "--png", f"{A}/x.png"])]
    # ---- evolve / resume
    c += [("evolve-no-config", ["evolve"]),
          ("evolve-unknown-builtin", ["evolve", "quickstrat"]),
          ("evolve-missing-file", ["evolve", d / "nothere.toml"]),
          ("evolve-devzero", ["evolve", "/dev/zero"]),
          ("evolve-fifo", ["evolve", f["fifo.toml"]]),
          ("evolve-deep-toml", ["evolve", f["deep.toml"]]),
          ("evolve-bad-toml", ["evolve", f["badsyntax.toml"]]),
          ("evolve-unknown-key", ["evolve", f["unknown_key.toml"]]),
          ("evolve-unknown-section", ["evolve", f["unknown_section.toml"]]),
          ("evolve-wrong-type", ["evolve", f["wrong_type.toml"]]),
          ("evolve-out-of-range", ["evolve", f["out_of_range.toml"]]),
          ("evolve-nan", ["evolve", f["nan.toml"]]),
          ("evolve-bad-room", ["evolve", f["bad_room.toml"]]),
          ("evolve-set-unknown", ["evolve", "quickstart", "--set", "run.nmae=1"]),
          ("evolve-set-syntax", ["evolve", "quickstart", "--set", "run.generations"]),
          ("evolve-set-budget-huge", ["evolve", "quickstart", "--set", "fitness.budget_factor=1e12"]),
          ("evolve-set-budget-neg", ["evolve", "quickstart", "--set", "fitness.budget_factor=-1"]),
          ("evolve-set-budget-nan", ["evolve", "quickstart", "--set", "fitness.budget_factor=nan"]),
          ("evolve-set-noise", ["evolve", "quickstart", "--set", "fitness.sensor_noise=1.5"]),
          ("evolve-random-starts", ["evolve", "quickstart", "--set", "rooms.random_starts=100000000"]),
          ("evolve-set-deep", ["evolve", "quickstart", "--set", "rooms.train=" + "[" * 5000 + "]" * 5000]),
          ("evolve-name-nul", ["evolve", "quickstart", "--set", 'run.name="a\\u0000b"']),
          ("evolve-name-long", ["evolve", "quickstart", "--set", f"run.name={long_name}"]),
          ("evolve-output-under-file", ["evolve", "quickstart", "--set", f"run.output={A}"]),
          ("evolve-out-under-file", ["evolve", "quickstart", "--out", f"{A}/run"]),
          ("evolve-out-is-file", ["evolve", "quickstart", "--out", A]),
          ("evolve-out-long", ["evolve", "quickstart", "--out", d / long_name]),
          ("evolve-workers-0", ["evolve", "quickstart", "--workers", "0"]),
          ("evolve-workers-text", ["evolve", "quickstart", "--workers", "two"]),
          ("evolve-seed-neg", ["evolve", "quickstart", "--seed", "-3"]),
          ("resume-missing", ["resume", d / "no_run"]),
          ("resume-not-a-run", ["resume", f["run_nock"]]),
          ("resume-a-file", ["resume", A]),
          ("resume-deep-checkpoint", ["resume", f["run_deep"]]),
          ("resume-generations-neg", ["resume", f["run_nock"], "--generations", "-1"]),
          ("resume-workers-0", ["resume", f["run_nock"], "--workers", "0"])]
    # ---- simulate / deploy
    c += [("simulate-what", ["simulate", "no-such-strategy"]),
          ("simulate-start99", ["simulate", "north-south", "--start", "99"]),
          ("simulate-minutes-nan", ["simulate", "north-south", "--minutes", "nan"]),
          ("simulate-minutes-inf", ["simulate", "north-south", "--minutes", "inf"]),
          ("simulate-minutes-neg", ["simulate", "north-south", "--minutes", "-1"]),
          ("simulate-minutes-huge", ["simulate", "north-south", "--minutes", "1e12"]),
          ("simulate-seed-neg", ["simulate", "north-south", "--seed", "-1"]),
          ("simulate-model", ["simulate", "north-south", "--model", "roomba"]),
          ("simulate-room-devzero", ["simulate", "north-south", "--room", "/dev/zero"]),
          ("simulate-big-room", ["simulate", "north-south", "--room", f["big_room.txt"]]),
          ("simulate-program-devzero", ["simulate", "/dev/zero"]),
          ("simulate-png-missing-dir", ["simulate", "north-south", "--png", d / "no" / "x.png"]),
          ("simulate-png-under-file", ["simulate", "north-south", "--png", f"{A}/x.png"]),
          ("deploy-no-port", ["deploy", "north-south"]),
          ("deploy-minutes-nan", ["deploy", "north-south", "--port", "/dev/null", "--minutes", "nan"]),
          ("deploy-start99", ["deploy", "north-south", "--port", "/nonexistent/tty", "--room", "living_room",
                              "--start", "99"]),
          ("deploy-log-missing-dir", ["deploy", "north-south", "--port", "/nonexistent/tty",
                                      "--log", d / "no" / "x.jsonl"]),
          ("deploy-port-missing", ["deploy", "north-south", "--port", "/nonexistent/tty", "--minutes", "0.1"]),
          ("deploy-room-missing", ["deploy", "north-south", "--port", "/nonexistent/tty", "--room", "nowhere"])]
    # ---- emulate / robot
    c += [("emulate-tcp-high", ["emulate", "living_room", "--tcp", "70000"]),
          ("emulate-tcp-neg", ["emulate", "living_room", "--tcp", "-1"]),
          ("emulate-tcp-text", ["emulate", "living_room", "--tcp", "http"]),
          ("emulate-start99", ["emulate", "living_room", "--start", "99"]),
          ("emulate-speed-0", ["emulate", "living_room", "--speed", "0"]),
          ("emulate-speed-nan", ["emulate", "living_room", "--speed", "nan"]),
          ("emulate-speed-inf", ["emulate", "living_room", "--speed", "inf"]),
          ("emulate-room-missing", ["emulate", "nowhere"]),
          ("emulate-room-fifo", ["emulate", f["fifo.txt"]]),
          ("emulate-trace-under-file", ["emulate", "living_room", "--trace", f"{A}/t.json"]),
          ("emulate-trace-png-under-file", ["emulate", "living_room", "--trace-png", f"{A}/t.png"]),
          ("emulate-model", ["emulate", "living_room", "--model", "roomba"]),
          ("robot-info-port-missing", ["robot", "info", "--port", "/nonexistent/tty"]),
          ("robot-info-baud-0", ["robot", "info", "--port", "/dev/null", "--baud", "0"]),
          ("robot-info-no-port", ["robot", "info"]),
          ("robot-drive-max-speed", ["robot", "drive", "--port", "/dev/null", "--max-speed", "nan"]),
          ("robot-drive-not-a-tty", ["robot", "drive", "--port", "/nonexistent/tty"])]
    # ---- compare / effort
    c += [("compare-csv-missing-dir", ["compare", "north-south", "--csv", d / "no" / "runs.csv"]),
          ("compare-md-under-file", ["compare", "north-south", "--markdown", f"{A}/t.md"]),
          ("compare-minutes-nan", ["compare", "north-south", "--minutes", "nan"]),
          ("compare-seeds-0", ["compare", "north-south", "--seeds", "0"]),
          ("compare-marks-nan", ["compare", "north-south", "--marks", "5,nan"]),
          ("compare-room-missing", ["compare", "north-south", "--rooms", "nowhere", "--seeds", "1",
                                    "--minutes", "0.1", "--workers", "1", "--no-progress"]),
          ("compare-strategy", ["compare", "no-such-strategy", "--seeds", "1", "--minutes", "0.1",
                                "--workers", "1", "--no-progress"]),
          ("compare-config-bad", ["compare", f["cmp_bad.toml"]]),
          ("compare-config-unknown", ["compare", f["cmp_unknown.toml"]]),
          ("compare-config-deep", ["compare", f["cmp_deep.toml"]]),
          ("compare-config-devzero", ["compare", "/dev/zero.toml"]),
          ("compare-two-configs", ["compare", f["cmp_bad.toml"], f["cmp_bad.toml"]]),
          ("effort-z", ["effort", f["run_nock"], "--z", "1.5"]),
          ("effort-missing", ["effort", d / "no_run"]),
          ("effort-runs-0", ["effort", "--runs", "0", "quickstart.toml", "--out", d / "e"]),
          ("effort-runs-no-out", ["effort", "--runs", "2", str(ROOT / "experiments" / "lawnmower.toml")]),
          ("effort-out-under-file", ["effort", "--runs", "2", "x.toml", "--out", f"{A}/e"]),
          ("top-unknown-command", ["vacuum-the-moon"])]
    # ---- outputs: never an input, never through a link, never a special place (issue 23)
    P, R = f["prog.txt"], f["room.txt"]
    c += [("run-png-is-the-program", ["run", P, "--png", P]),
          ("run-png-is-the-program-via-link", ["run", f["prog_link.txt"], "--png", P]),
          ("run-png-is-the-room", ["run", prog, "--room", f["fake.png"], "--png", f["fake.png"]]),
          ("run-png-through-link", ["run", prog, "--png", f["link.png"]]),
          ("run-png-jpg", ["run", prog, "--png", d / "out.jpg"]),
          ("run-png-proc", ["run", prog, "--png", "/proc/gpvac.png"]),
          ("run-png-sys", ["run", prog, "--png", "/sys/gpvac.png"]),
          ("run-png-devnull", ["run", prog, "--png", "/dev/null"]),
          ("run-png-fifo", ["run", prog, "--png", f["fifo"]]),
          ("simulate-png-is-the-program", ["simulate", P, "--png", P]),
          ("simulate-trace-is-the-program", ["simulate", P, "--trace", P]),
          ("simulate-trace-is-the-room", ["simulate", "north-south", "--room", R, "--trace", R]),
          ("simulate-png-and-trace-one-file", ["simulate", "north-south", "--png", d / "x.png",
                                               "--trace", d / "x.png"]),
          ("rooms-show-png-is-the-room", ["rooms", "show", f["fake.png"], "--png", f["fake.png"]]),
          ("rooms-show-png-through-link", ["rooms", "show", "living_room", "--png", f["link.png"]]),
          ("compare-csv-is-the-program", ["compare", "north-south", P, "--csv", P]),
          ("compare-csv-through-link", ["compare", "north-south", "--csv", f["link.csv"]]),
          ("compare-csv-proc", ["compare", "north-south", "--csv", "/proc/runs.csv"]),
          ("compare-png-jpg", ["compare", "north-south", "--png", d / "plot.jpg"]),
          ("emulate-trace-is-the-room", ["emulate", R, "--trace", R]),
          ("deploy-log-is-the-program", ["deploy", P, "--port", "/nonexistent/tty", "--log", P]),
          ("evolve-out-proc", ["evolve", "quickstart", "--out", "/proc/gpvac-run"]),
          ("evolve-out-sys", ["evolve", "quickstart", "--out", "/sys/gpvac-run"]),
          ("evolve-output-proc", ["evolve", "quickstart", "--set", "run.output=/proc"]),
          ("evolve-lock-is-a-folder", ["evolve", "quickstart", "--out", f["run_lockdir"]]),
          ("evolve-checkpoint-is-a-folder", ["evolve", "quickstart", "--out", f["run_ckdir"]]),
          ("evolve-foreign-folder", ["evolve", "quickstart", "--out", f["not_a_run"]]),
          ("evolve-foreign-folder-force", ["evolve", "quickstart", "--out", f["not_a_run"], "--force"]),
          ("evolve-workers-100", ["evolve", "quickstart", "--set", "parallel.workers=100"]),
          ("evolve-workers-1000", ["evolve", "quickstart", "--workers", "1000"]),
          ("resume-lock-is-a-folder", ["resume", f["run_lockdir"]]),
          ("resume-workers-1000", ["resume", f["run_nock"], "--workers", "1000"]),
          ("resume-root", ["resume", "/"]),
          ("effort-out-proc", ["effort", "--runs", "2", str(ROOT / "experiments" / "lawnmower.toml"),
                               "--out", "/proc/e"]),
          ("effort-out-sys", ["effort", "--runs", "2", str(ROOT / "experiments" / "lawnmower.toml"),
                              "--out", "/sys/e"]),
          ("effort-jobs-1000", ["effort", "--runs", "2", str(ROOT / "experiments" / "lawnmower.toml"),
                                "--out", d / "e2", "--jobs", "1000"]),
          ("effort-target-nan", ["effort", f["run_nock"], "--target", "nan"]),
          ("compare-marks-abc", ["compare", "north-south", "--marks", "abc"]),
          ("compare-workers-1000", ["compare", "north-south", "--workers", "1000"]),
          ("compare-builtin-missing", ["compare", "no_such_builtin_config.toml"])]
    return c


def test_the_corpus_is_big_enough(files):
    cases = _cases(files)
    assert len(cases) >= 100, len(cases)
    assert len({cid for cid, _ in cases}) == len(cases)
    commands = {argv[0] for _, argv in cases}
    assert {"rooms", "run", "evolve", "resume", "simulate", "deploy", "emulate", "robot", "compare",
            "effort"} <= commands


def _check(cid, code, err):
    lines = [line for line in err.splitlines() if line.startswith("gpvac: error:")]
    assert "Traceback" not in err, f"{cid}: traceback\n{err}"
    assert code == 2, f"{cid}: exit {code}\n{err}"
    assert len(lines) == 1, f"{cid}: {len(lines)} error lines\n{err}"
    assert len(lines[0]) > len("gpvac: error: ") + 10, f"{cid}: {lines[0]}"


@pytest.mark.filterwarnings("ignore:skipping .*nested more than:RuntimeWarning")  # resume-deep-checkpoint
def test_every_bad_input_is_one_located_error_line(files, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # nothing a case might write lands in the checkout
    monkeypatch.setenv("GPVAC_MEMORY_LIMIT", "2")  # the same guard on every machine
    monkeypatch.setattr(sys, "stdin", open(os.devnull))  # robot drive: not a terminal
    failures = []
    before = _snapshot(files["dir"])
    for cid, argv in _cases(files):
        t0 = time.perf_counter()
        try:
            code = main([str(a) for a in argv])
        except SystemExit as stop:
            code = stop.code
        except BaseException as exc:  # noqa: BLE001 - a traceback is what we look for
            import traceback

            code, err = None, "Traceback\n" + "".join(traceback.format_exception(exc))
            capsys.readouterr()
            failures.append(f"{cid}: {err[-800:]}")
            continue
        out = capsys.readouterr()
        if os.environ.get("GPVAC_CORPUS_TIMES"):
            print(f"{time.perf_counter() - t0:7.2f} s  {cid}", file=sys.__stderr__)
        try:
            _check(cid, code, out.err)
        except AssertionError as fail:
            failures.append(str(fail)[:800])
    assert not failures, f"{len(failures)} bad inputs broke the contract:\n\n" + "\n\n".join(failures)
    assert not any(tmp_path.iterdir()), list(tmp_path.iterdir())  # no refused command wrote anything
    assert _snapshot(files["dir"]) == before  # ... and none lost or changed a file
    assert not os.path.lexists("/.gpvac-lock")  # resume / left nothing at the root


def _snapshot(folder: Path) -> dict:
    """Every entry under ``folder``: its kind and, for files, its bytes (links not followed)."""
    out = {}
    for root, dirs, names in os.walk(folder):
        for name in dirs + names:
            p = Path(root) / name
            if p.is_symlink():
                out[str(p)] = ("link", os.readlink(p))
            elif p.is_file() and not p.is_fifo():
                out[str(p)] = ("file", p.read_bytes())
            else:
                out[str(p)] = ("other", p.stat().st_mode)
    return out


WORDS = {  # what the one error line must say (issue 23's misleading messages, fixed)
    "rooms-show-folder": "is a folder",
    "rooms-show-fifo": "FIFO",
    "rooms-show-devzero": "device",
    "run-png-is-the-program": ".png",
    "run-png-is-the-room": "input",
    "run-png-through-link": "symbolic link",
    "run-png-jpg": ".png",
    "run-png-proc": "/proc",
    "run-png-sys": "/sys",
    "simulate-trace-is-the-program": "input",
    "simulate-png-and-trace-one-file": "its own name",
    "rooms-show-png-is-the-room": "input",
    "compare-csv-is-the-program": "input",
    "compare-csv-through-link": "symbolic link",
    "evolve-out-proc": "/proc",
    "evolve-lock-is-a-folder": "folder",
    "evolve-checkpoint-is-a-folder": "checkpoint",
    "evolve-foreign-folder": "not written by gpvac",
    "evolve-foreign-folder-force": "not written by gpvac",
    "evolve-workers-100": "at most",
    "evolve-workers-1000": "at most",
    "effort-out-sys": "/sys",
    "effort-target-nan": "finite number",
    "compare-marks-abc": "'abc' is not a number",
    "resume-root": "no checkpoint",
    "rooms-show-yaml-duplicate-key": "given twice",
}


def test_the_error_lines_say_what_is_wrong(files, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("GPVAC_MEMORY_LIMIT", "2")
    cases = dict(_cases(files))
    wrong = []
    for cid, words in WORDS.items():
        code = main([str(a) for a in cases[cid]])
        err = capsys.readouterr().err
        if code != 2 or words not in err:
            wrong.append(f"{cid}: exit {code}, wanted {words!r} in: {err.strip()}")
    assert not wrong, "\n".join(wrong)


def test_a_read_only_file_system_is_one_line(files, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(ro)],
                      capture_output=True).returncode != 0:
        pytest.skip("no mount here")
    try:
        for argv, words in ((["evolve", "quickstart", "--out", str(ro / "run")], "read-only"),
                            (["run", str(files["prog.txt"]), "--png", str(ro / "x.png")], "read-only"),
                            (["effort", "--runs", "2", str(ROOT / "experiments" / "lawnmower.toml"),
                              "--out", str(ro / "e")], "read-only")):
            proc = subprocess.run([sys.executable, "-m", "gpvac", *argv], capture_output=True, text=True,
                                  timeout=60, cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)))
            _check(" ".join(argv), proc.returncode, proc.stderr)
            assert words in proc.stderr, proc.stderr
    finally:
        subprocess.run(["umount", "-l", str(ro)], capture_output=True)


@pytest.mark.parametrize("argv", [
    ["run", "/dev/zero"],
    ["evolve", "{fifo}"],
    ["rooms", "show", "{huge}"],
    ["compare", "north-south", "--csv", "{dir}/no/runs.csv"],
], ids=["devzero", "fifo", "huge-png", "csv-folder"])
def test_in_a_real_process(files, argv, tmp_path):
    subs = {"fifo": files["fifo.toml"], "huge": files["huge.png"], "deep": files["best_deep.json"],
            "dir": files["dir"]}
    argv = [a.format(**subs) for a in argv]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", "gpvac", *argv], capture_output=True, text=True,
                          timeout=60, cwd=tmp_path, env=env)
    _check(" ".join(argv), proc.returncode, proc.stderr)


def test_a_warning_before_the_error_is_one_gpvac_line_too(files, tmp_path):
    """resume on a run whose only checkpoint is corrupt: the skipped checkpoint is one
    'gpvac: warning:' line (it had been Python's warning with its source file, line and code)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", "gpvac", "resume", str(files["run_deep"])],
                          capture_output=True, text=True, timeout=60, cwd=tmp_path, env=env)
    _check("resume deep checkpoint", proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert lines[0].startswith("gpvac: warning: skipping ") and "nested" in lines[0]
    assert all(line.startswith("gpvac: ") for line in lines), proc.stderr
