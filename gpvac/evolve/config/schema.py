"""The config sections of an evolution run: frozen dataclasses whose fields carry their checks.

Each field's metadata holds its documentation and its allowed range or choices; the loader in
``config.py`` checks every value against them and names file, section and key on any error.
"""

from __future__ import annotations

from dataclasses import dataclass

from gpvac.configfile import key
from gpvac.sim import DEFAULT_BUDGET_FACTOR


MUTATIONS = ("uniform", "node_replacement", "shrink", "insert", "ephemeral")
ROOM_KINDS = ("home", "room", "office")
WORLDS = ("grid", "robot", "staged")
SELECTIONS = ("tournament", "double_tournament", "fitness_proportionate", "nsga2")
#: NSGA-II's objectives, in the order a fitness holds them.
OBJECTIVES = ("fitness", "collisions")


@dataclass(frozen=True)
class RunSection:
    name: str = key("", "Run name: the run folder is <output>/<name> (default: the config file's stem).")
    seed: int = key(0, "Seed of everything random in the run.", low=0, high=2**63 - 1)
    generations: int = key(30, "Generations after the initial one (generation 0); Koza's G=51 is 50.",
                           low=0, high=1_000_000)
    output: str = key("checkpoints", "Folder that holds run folders (relative to the working directory).")
    target_fitness: float = key(None, "Stop early once the best fitness reaches this value.", optional=True)


@dataclass(frozen=True)
class CheckpointSection:
    every: int = key(1, "Write a checkpoint every N generations (and always at the end).", low=1)
    keep: int = key(3, "Keep the newest K checkpoints.", low=1)


@dataclass(frozen=True)
class PopulationSection:
    size: int = key(100, "Number of individuals.", low=2, high=10_000_000)
    init_min_height: int = key(2, "Ramped half-and-half: smallest initial tree height.", low=0, high=90)
    init_max_height: int = key(6, "Ramped half-and-half: largest initial tree height.", low=0, high=90)


@dataclass(frozen=True)
class SelectionSection:
    method: str = key("tournament", "tournament, double_tournament (Luke & Panait parsimony), "
                                    "fitness_proportionate (Koza's, with greedy over-selection), or nsga2 "
                                    "(DEAP's NSGA-II over [selection] objectives; world = robot).",
                      choices=SELECTIONS)
    objectives: tuple = key(OBJECTIVES, "nsga2: the objectives, fitness (the fitness function, maximised) "
                                        "and collisions (per simulated minute, minimised).", items=OBJECTIVES)
    tournament_size: int = key(7, "Individuals per fitness tournament.", low=1)
    parsimony_size: float = key(1.4, "double_tournament: the smaller of two wins with probability "
                                     "parsimony_size / 2.", low=1.0, high=2.0)
    fitness_first: bool = key(True, "double_tournament: run the fitness tournaments first.")
    over_selection: str = key("auto", "fitness_proportionate: Koza's greedy over-selection; auto = on "
                                      "for population size >= 1000.", choices=("auto", "on", "off"))
    over_selection_top: int = key(320, "fitness_proportionate: group I = the best N individuals "
                                       "(320 = 32 % of M = 1000).", low=1)
    over_selection_share: float = key(0.8, "fitness_proportionate: share of selections drawn from "
                                           "group I.", low=0.0, high=1.0)


@dataclass(frozen=True)
class VariationSection:
    crossover_probability: float = key(0.9, "Probability that a pair is crossed over.", low=0.0, high=1.0)
    crossover: str = key("one_point", "one_point (uniform node) or leaf_biased (Koza's 90/10).",
                         choices=("one_point", "leaf_biased"))
    leaf_probability: float = key(0.1, "leaf_biased: probability of a leaf as crossover point.",
                                  low=0.0, high=1.0)
    mutation_probability: float = key(0.1, "Probability that an individual is mutated.", low=0.0, high=1.0)
    mutation: tuple = key(("uniform", "node_replacement", "shrink"),
                          "Mutation operators; each mutation picks one at random.", items=MUTATIONS)
    mutation_max_height: int = key(2, "uniform/insert: height of new random subtrees.", low=0, high=17)
    max_height: int = key(17, "Static height limit on children (Koza: 17).", low=1, high=90)
    max_size: int = key(0, "Static size limit (nodes) on children; 0 = no limit.", low=0)


@dataclass(frozen=True)
class ElitismSection:
    hall_of_fame: int = key(10, "Best distinct programs kept over the whole run.", low=1)
    elites: int = key(1, "Best individuals copied unchanged into the next generation.", low=0)


@dataclass(frozen=True)
class FitnessSection:
    primitive_set: str = key("vacuum", "Primitive set: vacuum or lawnmower (optionally with -VERSION).")
    function: str = key("auto", "vacuum: coverage or auc; lawnmower: mowed. auto picks the first.",
                        choices=("auto", "coverage", "auc", "mowed"))
    bump_penalty: float = key(0.0, "A bump costs this many cells' worth of coverage.", low=0.0)
    budget_factor: float = key(DEFAULT_BUDGET_FACTOR, "Action budget per case = budget_factor x reachable cells.",
                               low=0.01, high=1000.0)
    sensor_noise: float = key(0.0, "Probability that a sensor reading is flipped.", low=0.0, high=0.5,
                              high_open=True)
    world: str = key("grid", "Where fitness is measured: grid (the cell simulator), robot (the "
                             "simulated Pioneer, gpvac.robot.situated) or staged (everyone on the grid, "
                             "the best staged_k of each generation also on the robot; robot-scored "
                             "programs rank above all grid-only ones).", choices=WORLDS)
    robot_minutes: float = key(5.0, "robot/staged: simulated minutes per robot fitness case.",
                               low=0.1, high=60.0)
    robot_seeds: int = key(1, "robot/staged: world seeds (sonar noise, odometry drift) per room "
                              "and start.", low=1, high=100)
    robot_starts: int = key(1, "robot/staged: start poses per training room on the robot "
                               "(its first N; 0 = all of them).", low=0, high=1000)
    robot_noise: bool = key(True, "robot/staged: sonar noise and odometry drift on.")
    robot_localize: bool = key(False, "robot/staged: run the sonar-line pose corrector in the "
                                      "situated kernel, as gpvac simulate and the robot do (the "
                                      "settings each program gets there).")
    robot_bump_penalty: float = key(0.0, "robot/staged: fitness lost per collision per simulated "
                                         "minute.", low=0.0, high=1.0)
    robot_early_stop: str = key("off", "robot/staged: end a case early. saturated: once all its "
                                       "reachable floor is vacuumed (fitness unchanged when "
                                       "robot_bump_penalty = 0); window: also once "
                                       "robot_early_stop_window seconds vacuum no new floor (the rest "
                                       "counted as if the coverage held: an approximation).",
                                choices=("off", "saturated", "window"))
    robot_early_stop_window: float = key(60.0, "robot/staged, robot_early_stop = window: simulated "
                                               "seconds without new floor that end a case (more than 0, "
                                               "at most robot_minutes x 60).", low=0.0)
    staged_k: int = key(20, "staged: how many of each generation's best by grid fitness are "
                            "scored on the robot.", low=1)
    robot_racing: bool = key(False, "robot: score each new program on half the cases first, and on the "
                                    "rest only if its mean there reaches the previous generation's "
                                    "fitness quantile 1 - robot_racing_keep; the others keep that mean "
                                    "(gpvac.evolve.evaluation.racing). Exact fitness for those that go on.")
    robot_racing_keep: float = key(0.5, "robot_racing: the share of the previous generation whose "
                                         "fitness a new program's first-half mean must reach to be scored "
                                         "in full (between 0 and 1; 0.5: its median).", low=0.0, high=1.0,
                                   high_open=True)


@dataclass(frozen=True)
class LawnSection:
    rows: int = key(8, "Lawn rows (lawnmower only).", low=1, high=256)
    cols: int = key(8, "Lawn columns (lawnmower only).", low=1, high=256)
    max_moves: int = key(100, "The mower stops after this many mow/frog moves.", low=1)
    max_turns: int = key(100, "The mower stops after this many left turns.", low=1)


@dataclass(frozen=True)
class RoomsSection:
    train: tuple = key((), "Training rooms: built-in names, files (relative to the config) or "
                           "specs such as gen:home:7.", items=str)
    generated: int = key(0, "Also train on this many seeded generated rooms.", low=0, high=10_000)
    generated_kinds: tuple = key(ROOM_KINDS, "Kinds of generated rooms, used in turn.", items=ROOM_KINDS)
    random_starts: int = key(0, "Seeded random start poses per training room, beside its own.", low=0)
    held_out: tuple = key((), "Held-out rooms: reported, never used for selection.", items=str)
    held_out_generated: int = key(0, "Also hold out this many generated rooms (other seeds).", low=0)
    held_out_random_starts: int = key(0, "Seeded random start poses per held-out room.", low=0)
    seed: int = key(1, "Seed of generated rooms and random starts (kept apart from run.seed so "
                       "held-out sets stay the same across runs).", low=0, high=2**31 - 1)
    held_out_robot_minutes: float = key(0.0, "Simulated minutes per held-out room in the closing "
                                             "table's robot column (0 = no robot column).",
                                        low=0.0, high=60.0)


@dataclass(frozen=True)
class ParallelSection:
    workers: int = key(2, "Evaluation processes: this one and N - 1 workers (1 = in this process); "
                          "local ones at most 4 per core and what the memory budget holds.", low=1, high=1024)
    backend: str = key("loky", "loky (local processes) or dask (a dask.distributed cluster).",
                       choices=("loky", "dask"))
    address: str = key("", "dask: the scheduler address, e.g. tcp://127.0.0.1:8786.")


GENOMES = ("tree", "network")


@dataclass(frozen=True)
class GenomeSection:
    kind: str = key("tree", "What evolves: tree (GP programs) or network (the weights of a small network "
                            "controller, by CMA-ES; needs [fitness] world = \"robot\"; the population is "
                            "CMA-ES's offspring per generation; see experiments/neuro.toml).", choices=GENOMES)
    hidden: int = key(8, "network: hidden tanh units.", low=1, high=256)
    recurrent: bool = key(True, "network: an Elman hidden layer (each unit also sees the last cycle's).")
    sigma: float = key(0.5, "network: CMA-ES's initial step size (weights start at 0).", low=1e-6, high=100.0)


SECTIONS = {
    "run": RunSection,
    "checkpoint": CheckpointSection,
    "population": PopulationSection,
    "selection": SelectionSection,
    "variation": VariationSection,
    "elitism": ElitismSection,
    "fitness": FitnessSection,
    "lawn": LawnSection,
    "rooms": RoomsSection,
    "parallel": ParallelSection,
    "genome": GenomeSection,
}

#: Sections and keys that do not change a run's results (ignored when comparing two runs).
NOT_RESULT_KEYS = {"parallel": None, "checkpoint": None, "run": ("output", "name"),
                   "rooms": ("held_out_robot_minutes",)}
