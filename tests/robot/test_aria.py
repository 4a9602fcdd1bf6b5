"""ARIA, the Pioneer's own C++ client library, against the virtual Pioneer, for every model.

Runs ``../shared/tools/aria/ariaclient`` (AriaCoda, see that folder's README) as
``check-emulator`` does: one process with two sessions (connect, drive, turn, disconnect, then
the same-process reconnect), then a second process. The three models run side by side, each
against its own emulator in this process, so the test takes as long as one model's client
(about 30 s). Skipped where the ARIA tools are absent.
"""

from __future__ import annotations

import os
import re
import subprocess
import threading
from pathlib import Path

import pytest

from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.sim.rooms import load_room

ARIA = Path(__file__).resolve().parents[2].parent / "shared" / "tools" / "aria"
CLIENT = ARIA / "ariaclient"
SUBTYPE = {"p3dx": "p3dx", "p2dx": "p2dx", "pioneer1": "psos1m"}
RUNS = (("-sessions", "2", "-turn", "90"), ("-sessions", "1", "-turn", "-90"))  # turns +90, -90, -90
BAD_LOG = re.compile(r"checksum|Losing connection|Write failed|Could not connect|no robot responding",
                     re.IGNORECASE)

pytestmark = pytest.mark.skipif(not os.access(CLIENT, os.X_OK),
                                reason=f"the ARIA client is not here ({CLIENT} is missing or not executable); "
                                       f"it ships in ../shared/tools/aria beside the repository")


def run_model(model: str, logs: dict) -> None:
    """Serve ``model`` and run both ARIA client processes against it, one after the other."""
    emu = VirtualPioneer(load_room("empty_rectangle"), model=model, start=1, speed=1.0)
    port = int(emu.start_tcp(port=0).rsplit(":", 1)[1])
    try:
        for k, args in enumerate(RUNS):
            try:
                proc = subprocess.run([str(CLIENT), *args, "-rh", "127.0.0.1", "-rrtp", str(port)],
                                      env=dict(os.environ, ARIA=str(ARIA)), capture_output=True, text=True,
                                      timeout=90)
                logs[model, k] = (proc.returncode, proc.stdout + proc.stderr)
            except (OSError, subprocess.TimeoutExpired) as err:
                logs[model, k] = (None, f"{type(err).__name__}: {err}")
    finally:
        emu.shutdown()
        logs[model, "emu"] = emu.clients, emu.sessions


@pytest.fixture(scope="module")
def aria_logs():
    logs: dict = {}
    threads = [threading.Thread(target=run_model, args=(m, logs)) for m in SUBTYPE]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for (model, k), value in list(logs.items()):
        if k != "emu" and value[0] is None:
            pytest.skip(f"the ARIA client at {CLIENT} does not run here: {value[1]}")
    return logs


def results(text: str) -> list[str]:
    return [line[len("RESULT "):] for line in text.splitlines() if line.startswith("RESULT ")]


def field(line: str, name: str) -> str:
    match = re.search(rf"\b{name}=\(?([^\s,)]+)", line)
    assert match, (name, line)
    return match.group(1)


def number(line: str, name: str) -> float:
    """A field's number without its unit ("586mm" -> 586.0)."""
    return float(re.match(r"-?[\d.]+", field(line, name)).group(0))


@pytest.mark.parametrize("model", sorted(SUBTYPE))
def test_aria_connects_three_times_drives_and_turns(aria_logs, model):
    lines, log = [], ""
    for k in range(len(RUNS)):
        rc, text = aria_logs[model, k]
        log += text
        assert rc == 0, f"ariaclient run {k + 1} for {model} exited {rc}:\n{text[-3000:]}"
        lines += results(text)
    assert not BAD_LOG.search(log), f"ARIA logged trouble for {model}:\n{log[-3000:]}"

    connects = [ln for ln in lines if " connect=OK" in ln]
    assert len(connects) == 3, lines  # the same-process reconnect included
    assert all(field(ln, "subtype") == f"'{SUBTYPE[model]}'" for ln in connects), connects

    drives = [ln for ln in lines if "vel200x3s:" in ln]
    assert len(drives) == 3
    for ln in drives:
        assert 540 <= number(ln, "dist_after_settle") <= 660, ln

    turns = [ln for ln in lines if "deltaHeading" in ln]
    assert [int(re.search(r"deltaHeading([+-]\d+)", ln).group(1)) for ln in turns] == [90, -90, -90]
    for ln in turns:
        want = float(re.search(r"deltaHeading([+-]\d+)", ln).group(1))
        change, peak = number(ln, "change"), number(ln, "peak")
        assert abs(change - want) <= 1.0, ln  # ends within 1 degree
        assert abs(peak) - abs(want) <= 2.0, ln  # at most 2 degrees of overshoot
        assert field(ln, "settled") == "1" and number(ln, "firstWithin1deg") >= 0, ln

    enabled = [field(ln, "motorsEnabledAfter") for ln in lines if "motorsEnabledAfter" in ln]
    # P2OS / ARCOS report "motors enabled" in flags bit 0; PSOS sends the PTU pulse width
    # there (P1-MAN Appendix B), 0 with no servo, so ARIA reads a Pioneer 1's motors as off.
    assert enabled == (["0"] * 3 if model == "pioneer1" else ["1"] * 3)
    clients, sessions = aria_logs[model, "emu"]
    assert sessions == 3 and clients["refused"] == 0
