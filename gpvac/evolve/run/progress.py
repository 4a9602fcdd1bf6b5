"""Progress of a run: a live tqdm bar on a terminal, one plain line per generation otherwise."""

from __future__ import annotations

import sys


class Progress:
    def __init__(self, total_generations: int, first_generation: int, *, quiet: bool = False,
                 stream=None, bar: bool | None = None):
        self.total = total_generations
        self.quiet = quiet
        self.stream = stream or sys.stdout
        err = sys.stderr
        use_bar = bar if bar is not None else (hasattr(err, "isatty") and err.isatty())
        self._bar = None
        if not quiet and use_bar:
            from tqdm import tqdm

            self._bar = tqdm(total=total_generations + 1, initial=max(0, first_generation), unit="gen",
                             desc="evolve", file=err, dynamic_ncols=True, leave=True)

    def update(self, row: dict) -> None:
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(f"gen {row['gen']}  best so far {row['best_so_far']:.4f}", refresh=False)
            self._bar.update(1)
            return
        world = row.get("world", "grid")
        if world == "staged":  # grid and robot fitness are shown apart, never as one number
            fitness = (f"grid best {row['best']:.4f} mean {row['mean']:.4f}  robot best "
                       f"{row['robot_best']:.4f} (so far {row['best_so_far']:.4f})")
            evals = f"evals {row['evals']}+{row['robot_evals']} robot"
        else:
            tag = "robot " if world == "robot" else ""
            fitness = (f"{tag}best {row['best']:.4f}  mean {row['mean']:.4f}  "
                       f"best so far {row['best_so_far']:.4f}")
            evals = f"evals {row['evals']}"
        print(f"gen {row['gen']:>4}/{self.total}  {fitness}  size {row['size_mean']:.1f}  "
              f"{evals}  {row['seconds']:.2f} s", file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
