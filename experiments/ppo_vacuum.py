"""PPO on gpvac/Vacuum-v0 (issue 25, optional): reinforcement learning beside GP, same robot and rooms.

Trains Stable-Baselines3's PPO (an MLP policy on the flattened observation: seven sonar ranges,
eight light bits, bump, measured speed and turn rate, the pose estimate; continuous speed and
turn rate) on the training rooms of the reactive study of record
(``experiments/study-reactive-scale.toml``), then runs the trained policy, deterministic, in
the ten rooms of ``experiments/compare.toml`` (20 simulated minutes, world seeds 0..2, start
0: the cells of docs/results.md section 1), with the hand strategies named by ``--baselines``
run side by side through ``gpvac compare``'s own ``run_comparison`` on the same rooms and
seeds. Prints the table and the training cost in environment steps (one step = one 100 ms
control cycle), and writes the model, its observation statistics and every episode to
``--out``.

gpvac does not depend on an RL library; this script needs one::

    pip install torch stable-baselines3        # plus gpvac's gym extra: pip install -e '.[gym]'
    GPVAC_IPA_MAPS=../shared/maps/ipa python experiments/ppo_vacuum.py --steps 500000
    python experiments/ppo_vacuum.py --steps 20000 --rooms living_room,l_shaped --baselines ""  # a smoke run

Without stable-baselines3 it says so and exits 2. The IPA rooms need the floor plans
(``GPVAC_IPA_MAPS``); without them they are left out with a note, as ``gpvac compare`` does.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: The reactive study of record's twelve training rooms (never its validation or test rooms).
TRAIN_ROOMS = ["gen:room:8800154", "gen:room:8800155", "gen:room:8800156", "gen:room:8800157",
               "gen:home:8800158", "gen:home:8800159", "gen:home:8800160", "gen:home:8800161",
               "gen:office:8800162", "gen:office:8800163", "gen:office:8800164", "gen:office:8800165"]
MARKS = (10.0, 20.0)


def _need_sb3():
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as err:
        print(f"ppo_vacuum.py: needs stable-baselines3 and torch ({err.name} is not installed); "
              f"gpvac itself does not depend on them:\n  pip install torch stable-baselines3",
              file=sys.stderr)
        raise SystemExit(2) from None


def _fail(message: str):
    print(f"ppo_vacuum.py: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _parse(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    ap.add_argument("--steps", type=int, default=500_000, help="training steps (100 ms cycles) in all; default 500000")
    ap.add_argument("--train", default=",".join(TRAIN_ROOMS),
                    help="comma-separated training rooms (default: the reactive study's twelve)")
    ap.add_argument("--episode-minutes", type=float, default=5.0, help="training episode length; default 5")
    ap.add_argument("--envs", type=int, default=4, help="training envs stepped together (in one process); default 4")
    ap.add_argument("--seed", type=int, default=0, help="PPO's and the training envs' seed; default 0")
    ap.add_argument("--config", default=str(ROOT / "experiments" / "compare.toml"),
                    help="the compare config whose rooms, minutes and seeds the policy is tested on")
    ap.add_argument("--rooms", help="comma-separated subset of the config's rooms")
    ap.add_argument("--seeds", type=int, default=3, help="world seeds 0..N-1 per room; default 3")
    ap.add_argument("--minutes", type=float, default=20.0, help="test episode length; default 20")
    ap.add_argument("--baselines", default="north-south,random-bounce",
                    help="hand strategies run beside on the same rooms and seeds (\"\": none)")
    ap.add_argument("--collision-penalty", type=float, default=0.05, help="m2 of reward lost per collision; default 0.05")
    ap.add_argument("--out", default="checkpoints/ppo-vacuum", help="folder for the model and the episodes")
    args = ap.parse_args(argv)
    if args.steps < 1 or args.envs < 1 or args.seeds < 1:
        ap.error("--steps, --envs and --seeds must be at least 1")
    if not 0 < args.episode_minutes <= 60 or not 0 < args.minutes <= 60:
        ap.error("--episode-minutes and --minutes must be in (0, 60]")
    return args


def _rooms(config, subset):
    """(compare config, [(spec, Room)], notes): the config's rooms (or ``subset``), as compare runs them."""
    from gpvac.science import load_compare_config
    from gpvac.science.compare import _rooms_to_run
    from gpvac.sim.rooms import load_room

    base = load_compare_config(config)
    if subset:
        wanted = [r.strip() for r in subset.split(",") if r.strip()]
        missing = [r for r in wanted if r not in base.rooms]
        if missing:
            _fail(f"--rooms: {', '.join(missing)} not among {config}'s rooms ({', '.join(base.rooms)})")
        base = base.replace(rooms=wanted)
    notes: list[str] = []
    rooms = [(r["spec"], load_room(r["spec"])) for r in _rooms_to_run(base, notes)]
    return base, rooms, notes


def make_env(rooms, minutes, penalty, extent):
    """The flat env with its action box rescaled to [-1, 1]^2 (what PPO's Gaussian policy expects)."""
    from gymnasium.wrappers import RescaleAction

    from gpvac.gym import flat_env

    return RescaleAction(flat_env(rooms=rooms, minutes=minutes, collision_penalty=penalty, pose_extent=extent),
                         -1.0, 1.0)


def train(args, room_specs):
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from gpvac.gym.env import _load_rooms
    from gpvac.gym.observations import room_extent

    torch.set_num_threads(1)
    rooms = _load_rooms(room_specs)
    extent = room_extent(rooms)

    def make(i):
        def build():
            env = make_env(rooms, args.episode_minutes, args.collision_penalty, extent)
            env.reset(seed=args.seed * 1000 + i)
            return env
        return build

    venv = VecNormalize(DummyVecEnv([make(i) for i in range(args.envs)]), gamma=0.995)
    model = PPO("MlpPolicy", venv, seed=args.seed, device="cpu", gamma=0.995, n_steps=1024, batch_size=256,
                learning_rate=3e-4, ent_coef=0.0, verbose=0)
    t = time.perf_counter()
    bar = _has_tqdm_rich()
    model.learn(total_timesteps=args.steps, progress_bar=bar, callback=None if bar else _progress_lines(args.steps))
    return model, venv, extent, time.perf_counter() - t


def _progress_lines(total: int):
    """A line on stderr at every tenth of the training steps (where no progress bar is drawn)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Lines(BaseCallback):
        def _on_training_start(self) -> None:
            self.t0, self.next = time.perf_counter(), total / 10

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next:
                print(f"training: {self.num_timesteps:,} of {total:,} steps, {time.perf_counter() - self.t0:.0f} s",
                      file=sys.stderr, flush=True)
                self.next += total / 10
            return True

    return Lines()


def _has_tqdm_rich() -> bool:
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return sys.stderr.isatty()


def test_policy(model, venv, extent, rooms, args):
    """Every (room, seed) episode of the trained policy, deterministic: coverage at the marks."""
    import numpy as np

    episodes = []
    for _, room in rooms:
        for seed in range(args.seeds):
            env = make_env([room], args.minutes, args.collision_penalty, extent)
            obs, info = env.reset(seed=0, options={"room": 0, "start": 0, "world_seed": seed})
            marks, m = {}, 0
            while True:
                action, _ = model.predict(venv.normalize_obs(obs[None, :].astype(np.float32)), deterministic=True)
                obs, _, term, trunc, info = env.step(action[0])
                while m < len(MARKS) and info["time_s"] >= MARKS[m] * 60 - 1e-9:
                    marks[MARKS[m]] = info["coverage"]
                    m += 1
                if term or trunc:
                    break
            for mark in MARKS:  # a floor done before a mark keeps its coverage
                if mark <= args.minutes:
                    marks.setdefault(mark, info["coverage"])
            episodes.append({"room": room.name, "seed": seed, "coverage": info["coverage"],
                             "marks": {f"{k:g}min": v for k, v in marks.items()}, "collisions": info["collisions"],
                             "distance_m": info["distance_m"]})
            env.close()
    return episodes


def baselines(base, rooms, args):
    """Hand strategies on the same rooms, seeds and minutes, through ``gpvac compare``'s own runner."""
    from gpvac.science.compare import run_comparison

    names = [b.strip() for b in args.baselines.split(",") if b.strip()]
    if not names:
        return {}
    config = base.replace(strategies=names, rooms=[spec for spec, _ in rooms], minutes=args.minutes,
                          seeds=args.seeds, first_seed=0, marks=[10.0], start=0)
    result = run_comparison(config, progress=sys.stderr.isatty())
    return {name: [r for r in result.runs if r["strategy"] == name] for name in names}


def main(argv=None) -> int:
    args = _parse(argv)
    _need_sb3()
    from gpvac.gym.observations import room_extent

    base, rooms, notes = _rooms(args.config, args.rooms)
    if not rooms:
        _fail(f"none of the test rooms could be loaded: {'; '.join(notes)}")
    train_rooms = [r.strip() for r in args.train.split(",") if r.strip()]
    t0 = time.perf_counter()
    model, venv, extent, train_s = train(args, train_rooms)
    print(f"trained: {args.steps:,} environment steps ({args.steps / 600:,.0f} robot minutes) in {train_s:.0f} s",
          file=sys.stderr, flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "ppo.zip")
    venv.save(str(out / "vecnormalize.pkl"))
    test_extent = room_extent([r for _, r in rooms])
    extent = (max(extent[0], test_extent[0]), max(extent[1], test_extent[1]))
    episodes = test_policy(model, venv, extent, rooms, args)
    hand = baselines(base, rooms, args)
    record = {"steps": args.steps, "train_rooms": train_rooms, "episode_minutes": args.episode_minutes,
              "envs": args.envs, "seed": args.seed, "train_s": train_s, "wall_s": time.perf_counter() - t0,
              "test_minutes": args.minutes, "seeds": args.seeds, "notes": notes, "episodes": episodes,
              "baselines": hand}
    (out / "ppo_vacuum.json").write_text(json.dumps(record, indent=1))
    print(f"\nPPO ({args.steps:,} steps, seed {args.seed}) in {len(rooms)} rooms of {Path(args.config).name}, "
          f"{args.minutes:g} min, seeds 0..{args.seeds - 1}, start 0; means over rooms x seeds\n")
    early = [m for m in MARKS if m < args.minutes]
    print("| strategy | " + " | ".join(f"@{m:g} min" for m in [*early, args.minutes]) + " | collisions |")
    print("|---|" + "---:|" * (len(early) + 2))
    for name, runs in {"PPO": episodes, **hand}.items():
        cells = [100 * statistics.fmean(r["marks"][f"{m:g}min"] for r in runs) for m in early]
        cells.append(100 * statistics.fmean(r["coverage"] for r in runs))
        print(f"| {name} | " + " | ".join(f"{c:.1f} %" for c in cells)
              + f" | {statistics.fmean(r['collisions'] for r in runs):.1f} |")
    for n in notes:
        print(f"note: {n}")
    print(f"\nwritten: {out}/ppo.zip, vecnormalize.pkl, ppo_vacuum.json")
    return 0


if __name__ == "__main__":
    from gpvac.errors import GpvacError

    try:
        raise SystemExit(main())
    except GpvacError as err:  # a bad room or config: one line, nothing trained
        _fail(str(err))
