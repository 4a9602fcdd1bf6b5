"""The virtual Pioneer against `gpvac simulate`: the same strategy or program, room, seed and
minutes, once over the serial protocol and once on SimRobot.

Each pair runs `gpvac deploy WHAT` (the driver over a real pseudo-terminal) against a
VirtualPioneer of the room and seed, and reads the true coverage from the emulator's world; then
`gpvac simulate`'s run (``simulate()``) for the same room, seed and minutes in the same process,
sensing with the emulator's sonar beam (the model's +-15 degrees), so both worlds are one. The script
prints both per pair and the mean over pairs (docs/results.md section 5 quotes it):

    python experiments/emulate_vs_simulate.py experiments/programs/situated_best.json
    python experiments/emulate_vs_simulate.py north-south --rooms living_room --seeds 0 1 --speed 4

A program that turns at random is chaotic: a difference of a few centimetres (the protocol's
millimetre and degree units, a SIP that arrives a cycle late) sends its runs apart within
minutes, so single pairs can differ by several points either way while the means agree. The
wall time of one pair is minutes x 60 / speed seconds plus the SimRobot run.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.robot.simulation import simulate  # noqa: E402
from gpvac.robot.deploy import deploy  # noqa: E402
from gpvac.robot.pioneer.emulator import VirtualPioneer  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402

ROOMS = ["living_room", "empty_rectangle", "l_shaped", "two_rooms_door"]


def one_pair(what: str, room_name: str, seed: int, minutes: float, speed: float, log: Path) -> tuple:
    room = load_room(room_name)
    emu = VirtualPioneer(room, "pioneer1", seed=seed, speed=speed)
    sim = simulate(what, room, minutes=minutes, seed=seed, sonar_cone=emu.world.sonar_cone)[0]
    try:
        url = emu.start_pty()
        out = deploy(what, url, model="pioneer1", room=room, minutes=minutes, seed=seed, log_path=log)
        with emu.lock:
            emulated, collisions = emu.world.coverage, emu.world.collisions
    finally:
        emu.shutdown()
    return emulated, sim["coverage"], collisions, sim.get("collisions"), out.stats.cycles


def log_label(room: str) -> str:
    """A file-name-safe label of a room spec: its name, never its folders (a room given as
    ``/tmp/x/my_room.txt#room=2`` is ``my_room.txt_room_2``)."""
    spec, _, cut = room.partition("#")
    name = Path(spec.split(":", 1)[1] if spec.startswith(("ipa:", "gen:")) and spec.count(":") else spec).name
    label = re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{name}_{cut}" if cut else name).strip("_.")
    return label or "room"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", help="a strategy name or a program file / best.json")
    ap.add_argument("--rooms", nargs="+", default=ROOMS)
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    ap.add_argument("--minutes", type=float, default=4.0)
    ap.add_argument("--speed", type=float, default=4.0, help="emulator speed (x real time)")
    ap.add_argument("--log-dir", type=Path, default=Path("/tmp"), help="where the deploy run logs go")
    args = ap.parse_args(argv)
    diffs = []
    print(f"{args.what}: {args.minutes:g} simulated minutes, emulator at {args.speed:g}x")
    print(f"{'room':24s} seed  emulator  simulate  diff    collisions emu/sim  cycles")
    for room in args.rooms:
        for seed in args.seeds:
            t = time.time()
            log = args.log_dir / f"emu-vs-sim-{log_label(room)}-{seed}.jsonl"
            emu, sim, ce, cs, cycles = one_pair(args.what, room, seed, args.minutes, args.speed, log)
            diffs.append((emu, sim))
            print(f"{room:24s} {seed:4d}  {100 * emu:7.1f}%  {100 * sim:7.1f}%  {100 * (emu - sim):+5.1f}"
                  f"   {ce:5d} / {cs!s:5s}        {cycles}   ({time.time() - t:.0f} s)", flush=True)
    me = sum(e for e, _ in diffs) / len(diffs)
    ms = sum(s for _, s in diffs) / len(diffs)
    print(f"{'mean over ' + str(len(diffs)) + ' pairs':29s} {100 * me:7.1f}%  {100 * ms:7.1f}%  {100 * (me - ms):+5.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
