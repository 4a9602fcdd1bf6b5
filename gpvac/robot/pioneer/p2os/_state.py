"""The connection handshake of the Pioneer protocol as two transition tables.

Rules:
1. Client side (:data:`CLIENT_TRANSITIONS`). The client sends SYNC0, SYNC1, SYNC2 in turn and
   waits for each reply: an echo of SYNC0, an echo of SYNC1, then the SYNC2 reply carrying the
   robot's name, class and subclass. Then it sends OPEN and the robot starts sending a SIP
   every 100 ms; every other command is legal only while OPEN. CLOSE ends the session.
2. A SIP while syncing means the robot still runs an earlier session: the client goes to
   STALE, must send CLOSE, and starts again at SYNC0 (as ARIA does). Any other unexpected reply
   while syncing sends it back to UNSYNCED. A repeated echo of the step before is ignored (it
   answers a retry). A timeout while waiting also goes back to UNSYNCED.
3. Robot side (:data:`SERVER_TRANSITIONS`). The robot echoes SYNC0/SYNC1, answers SYNC2 with its
   strings and waits for OPEN. A sync out of order sends it back to IDLE (SYNC0 restarts at
   GOT_SYNC0). While OPEN, numbers 0/1/2 mean PULSE/OPEN/CLOSE; CLOSE ends the session (back
   to IDLE) and so does the client going away. Unknown commands never change the state.
4. The keys are event names: ``send X`` / ``recv X`` for a command or reply X; ``send *`` is any
   other command; ``timeout`` and ``disconnect`` come from the I/O layer. A missing entry means
   "illegal" for a send (raise LocalProtocolError) and "ignore" for a receive.
"""

from __future__ import annotations

# client states
UNSYNCED = "UNSYNCED"
WAIT_SYNC0 = "WAIT_SYNC0"
SYNCED0 = "SYNCED0"
WAIT_SYNC1 = "WAIT_SYNC1"
SYNCED1 = "SYNCED1"
WAIT_SYNC2 = "WAIT_SYNC2"
SYNCED = "SYNCED"
OPEN = "OPEN"
STALE = "STALE"
CLOSED = "CLOSED"

CLIENT_START = UNSYNCED
CLIENT_TRANSITIONS: dict[str, dict[str, str]] = {
    UNSYNCED: {"send SYNC0": WAIT_SYNC0, "send CLOSE": UNSYNCED, "recv SIP": STALE},
    WAIT_SYNC0: {"recv SYNC0": SYNCED0, "recv SIP": STALE, "recv SYNC1": UNSYNCED, "recv SYNC2": UNSYNCED,
                 "recv other": UNSYNCED, "timeout": UNSYNCED, "send SYNC0": WAIT_SYNC0, "send CLOSE": UNSYNCED},
    SYNCED0: {"send SYNC1": WAIT_SYNC1, "send SYNC0": WAIT_SYNC0, "send CLOSE": UNSYNCED, "recv SIP": STALE},
    WAIT_SYNC1: {"recv SYNC1": SYNCED1, "recv SYNC0": WAIT_SYNC1, "recv SIP": STALE, "recv SYNC2": UNSYNCED,
                 "recv other": UNSYNCED, "timeout": UNSYNCED, "send SYNC1": WAIT_SYNC1, "send CLOSE": UNSYNCED},
    SYNCED1: {"send SYNC2": WAIT_SYNC2, "send SYNC0": WAIT_SYNC0, "send CLOSE": UNSYNCED, "recv SIP": STALE},
    WAIT_SYNC2: {"recv SYNC2": SYNCED, "recv SYNC1": WAIT_SYNC2, "recv SIP": STALE, "recv SYNC0": UNSYNCED,
                 "recv other": UNSYNCED, "timeout": UNSYNCED, "send SYNC2": WAIT_SYNC2, "send CLOSE": UNSYNCED},
    SYNCED: {"send OPEN": OPEN, "send SYNC0": WAIT_SYNC0, "send CLOSE": UNSYNCED},
    OPEN: {"send *": OPEN, "send PULSE": OPEN, "send OPEN": OPEN, "send CLOSE": CLOSED, "recv SIP": OPEN},
    STALE: {"send CLOSE": UNSYNCED},
    CLOSED: {"send SYNC0": WAIT_SYNC0, "send CLOSE": CLOSED},
}

# robot states
IDLE = "IDLE"
GOT_SYNC0 = "GOT_SYNC0"
GOT_SYNC1 = "GOT_SYNC1"
READY = "READY"
SERVING = "SERVING"

SERVER_START = IDLE
SERVER_TRANSITIONS: dict[str, dict[str, str]] = {
    IDLE: {"recv SYNC0": GOT_SYNC0, "recv SYNC1": IDLE, "recv SYNC2": IDLE},
    GOT_SYNC0: {"recv SYNC0": GOT_SYNC0, "recv SYNC1": GOT_SYNC1, "recv SYNC2": IDLE, "disconnect": IDLE},
    GOT_SYNC1: {"recv SYNC0": GOT_SYNC0, "recv SYNC1": GOT_SYNC1, "recv SYNC2": READY, "disconnect": IDLE},
    READY: {"recv OPEN": SERVING, "recv SYNC0": GOT_SYNC0, "recv CLOSE": IDLE, "disconnect": IDLE},
    SERVING: {"recv PULSE": SERVING, "recv OPEN": SERVING, "recv CLOSE": IDLE, "recv *": SERVING,
              "disconnect": IDLE},
}


def reachable(transitions: dict[str, dict[str, str]], start: str) -> set[str]:
    """Every state reachable from ``start`` in ``transitions``."""
    seen, todo = {start}, [start]
    while todo:
        for nxt in transitions[todo.pop()].values():
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def to_dot(transitions: dict[str, dict[str, str]], name: str = "p2os") -> str:
    """The table as a Graphviz digraph (for the docs)."""
    lines = [f"digraph {name} {{"]
    for state, edges in transitions.items():
        for event, nxt in edges.items():
            if nxt != state:
                lines.append(f'  {state} -> {nxt} [label="{event}"];')
    lines.append("}")
    return "\n".join(lines)
