"""A Ctrl-C that lands while gpvac is already exiting ends it quietly (CI, round 8).

After a command returns, Python joins joblib's worker-pool threads at exit. A Ctrl-C in that
join used to print a standard-library traceback (``gpvac compare`` stopped at the moment it
finished). The hook below stands in for that join: it is registered the way loky registers
its own, and it presses Ctrl-C on the process while it waits.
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
