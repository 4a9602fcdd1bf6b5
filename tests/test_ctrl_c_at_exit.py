"""A Ctrl-C that lands while gpvac is already exiting ends it quietly (CI, round 8).

After a command returns, Python joins joblib's worker-pool threads at exit. A Ctrl-C in that
join used to print a standard-library traceback (``gpvac compare`` stopped at the moment it
finished). The hook below stands in for that join: it is registered the way loky registers
its own, and it presses Ctrl-C on the process while it waits.

Also here: the suite's own processes get an ordinary Ctrl-C (round 9), so that the tests that
press it on a real run or emulator are not silently waiting out a timeout.
"""

from __future__ import annotations

import signal
import subprocess
import sys

SCRIPT = """
import os, signal, sys, threading, time
from gpvac.cli import main

def join_of_a_worker_pool():
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(2)

threading._register_atexit(join_of_a_worker_pool)
sys.argv = ["gpvac", "rooms", "list"]
code = main()
print("command returned", code, flush=True)
sys.exit(code)
"""


def test_ctrl_c_during_exit_prints_no_traceback():
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert "command returned 0" in done.stdout
    assert "Traceback" not in done.stderr and "KeyboardInterrupt" not in done.stderr, done.stderr
    assert done.returncode == -signal.SIGINT


PROBE = """
import importlib.util, signal, subprocess, sys
signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a suite started with `pytest ... &` inherits it
spec = importlib.util.spec_from_file_location("suite_conftest", sys.argv[1])
spec.loader.exec_module(importlib.util.module_from_spec(spec))
child = "import signal; print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)"
print(subprocess.run([sys.executable, "-c", child], capture_output=True, text=True).stdout.strip())
"""


def test_processes_the_suite_starts_can_be_stopped_by_ctrl_c_even_when_the_suite_ignores_it():
    """tests/conftest.py gives the processes that the tests start an ordinary Ctrl-C, whatever
    shell started the suite: without it, a child of a suite started in the background inherits
    SIGINT ignored, and the tests that press Ctrl-C on a real run or emulator wait for nothing."""
    from pathlib import Path

    conftest = Path(__file__).with_name("conftest.py")
    done = subprocess.run([sys.executable, "-c", PROBE, str(conftest)], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "True", (done.stdout, done.stderr)
