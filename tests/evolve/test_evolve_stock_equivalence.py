"""The speed-ups around DEAP change nothing: a run with gpvac's toolbox gives the same
generations as the same run with DEAP's stock pieces (``gp.staticLimit`` twice, DEAP's own
``PrimitiveTree.height`` and ``Fitness.__gt__``, its tournaments, crossovers and mutations)
put back in their place."""

import random
from functools import partial

import pytest
from deap import base, creator, gp, tools

import gpvac.evolve.gp.toolbox as toolbox_module
from gpvac.evolve import Evolver, Problem, load_config
from gpvac.evolve.gp.deap_types import FITNESS_CLASS
from gpvac.evolve.run.evolver import StagedFitness
from gpvac.primitives.encode import encode_programs

CONFIG = """
[run]
name = "stock"
seed = 3
generations = 5

[population]
size = 80
init_min_height = 2
init_max_height = 6

[selection]
method = "double_tournament"
tournament_size = 5
parsimony_size = 1.4
fitness_first = true

[variation]
crossover_probability = 0.9
crossover = "leaf_biased"
mutation_probability = 0.3
mutation = ["uniform", "node_replacement", "shrink", "insert"]
max_height = 7
max_size = 40

[elitism]
hall_of_fame = 5
elites = 2

[rooms]
train = ["empty_rectangle", "bedroom"]
random_starts = 1
held_out = []

[parallel]
workers = 1
"""

#: Koza's lawnmower with two ADFs and one-point crossover: constants, argument terminals
#: and ADF calls in the crossed subtrees.
ADF_CONFIG = """
[run]
name = "stock-adf"
seed = 4
generations = 4

[population]
size = 120
init_min_height = 2
init_max_height = 5

[selection]
method = "tournament"
tournament_size = 4

[variation]
crossover_probability = 0.8
crossover = "one_point"
mutation_probability = 0.3
mutation = ["uniform", "shrink", "node_replacement"]
max_height = 8

[elitism]
hall_of_fame = 5
elites = 1

[fitness]
primitive_set = "lawnmower"
function = "mowed"

[lawn]
rows = 6
cols = 6
max_moves = 60
max_turns = 60

[branches.adf0]
arguments = 0
functions = ["v8a", "progn2"]
terminals = ["left", "mow", "vec"]
calls = []

[branches.rpb]
functions = ["v8a", "progn2", "frog"]
terminals = ["left", "mow", "vec"]
calls = ["adf0"]

[parallel]
workers = 1
"""


def _stock_limited(op, max_height, max_size):
    op = gp.staticLimit(key=gp.PrimitiveTree.height.fget, max_value=max_height)(op)
    if max_size:
        op = gp.staticLimit(key=len, max_value=max_size)(op)
    return op


def _run(config):
    problem, evolver = Problem(config), Evolver(config)
    fitness = problem.evaluator()
    while not evolver.done:
        programs = evolver.ask()
        batch = programs.encoded if hasattr(programs, "encoded") else encode_programs(programs)
        evolver.tell(fitness.fitness(batch, evolver.eval_seed))
    state = evolver.state
    rows = [{k: v for k, v in row.items() if k != "seconds"} for row in state.logbook]
    return rows, state.population, state.hall_of_fame, random.getstate()


@pytest.mark.parametrize("text", [CONFIG, ADF_CONFIG], ids=["vacuum", "lawnmower-adf"])
def test_gpvac_toolbox_runs_as_deaps_stock_pieces_do(tmp_path, monkeypatch, text):
    path = tmp_path / "stock.toml"
    path.write_text(text)
    config = load_config(path)
    ours = _run(config)
    monkeypatch.setattr(toolbox_module, "untyped", lambda pset: False)  # DEAP's own operators
    monkeypatch.setattr(toolbox_module, "limited", _stock_limited)
    monkeypatch.setattr(getattr(creator, FITNESS_CLASS), "__gt__", base.Fitness.__gt__)
    monkeypatch.setattr(StagedFitness, "__gt__", base.Fitness.__gt__)
    monkeypatch.setattr(toolbox_module, "_double_tournament", tools.selDoubleTournament)
    stock = _run(config)
    assert ours[0] == stock[0]  # every logbook row: sizes, heights, fitness statistics
    assert ours[1:] == stock[1:]


def _both_alike(ours, stock, parents):
    """Run ``ours`` and DEAP's ``stock`` on copies of ``parents`` from the same random state;
    both give the same trees, draw the same numbers and share children alike. Returns both
    results, with the random state left after the draws."""
    state = random.getstate()
    a = ours(*[t.__deepcopy__({}) for t in parents])
    after = random.getstate()
    random.setstate(state)
    b = stock(*[t.__deepcopy__({}) for t in parents])
    assert [str(t) for t in a] == [str(t) for t in b] and random.getstate() == after
    assert [x is y for x in a for y in a] == [x is y for x in b for y in b]  # same sharing
    return a, b


def test_the_limit_wrapper_replaces_children_as_deaps_two_static_limits_do():
    from gpvac.evolve.gp.deap_types import Individual, deap_set
    from gpvac.primitives import VACUUM

    ds = deap_set(VACUUM)
    mate = gp.cxOnePoint
    mutate = lambda ind: gp.mutUniform(ind, lambda pset, type_: gp.genFull(pset, 1, 4), ds.deap)  # noqa: E731
    random.seed(8)
    trees = [Individual(gp.genHalfAndHalf(ds.deap, 2, 6)) for _ in range(120)]
    for op, arity in ((mate, 2), (mutate, 1)):
        ours, stock = toolbox_module.limited(op, 6, 30), _stock_limited(op, 6, 30)
        for k in range(0, len(trees) - 1, arity):
            _both_alike(ours, stock, trees[k:k + arity])
    # the crossovers with their limits in one step, against DEAP's crossovers in both limits
    from gpvac.evolve.gp.variation import limited_crossover

    trees += [Individual(gp.genFull(ds.deap, 0, 0))]  # a leaf: no crossover, only the limits
    shared = 0
    for termpb, stock_op in ((None, gp.cxOnePoint), (0.1, partial(gp.cxOnePointLeafBiased, termpb=0.1)),
                             (0.6, partial(gp.cxOnePointLeafBiased, termpb=0.6))):
        for max_height, max_size in ((6, 30), (5, 0), (17, 15), (4, 12)):
            ours, stock = limited_crossover(termpb, max_height, max_size), _stock_limited(stock_op, max_height, max_size)
            for k in range(len(trees) - 1):
                a, b = _both_alike(ours, stock, trees[k:k + 2])
                assert [t.height for t in a] == [gp.PrimitiveTree.height.fget(t) for t in b]
                shared += a[0] is a[1]
    assert shared > 10  # both children replaced by one copy of a parent
    # the limits bit: some children came back as a parent's copy
    random.seed(8)
    limited = toolbox_module.limited(mate, 4, 12)
    replaced = sum(str(c) in {str(trees[k]), str(trees[k + 1])}
                   for k in range(0, 100, 2) for c in limited(trees[k].__deepcopy__({}), trees[k + 1].__deepcopy__({})))
    assert replaced > 10


@pytest.mark.parametrize("draws", ["inline", "through _randbelow"])
@pytest.mark.parametrize("fitness_first", [True, False])
def test_the_tournaments_choose_and_draw_as_deaps_do(fitness_first, draws, monkeypatch):
    from gpvac.evolve.gp.deap_types import Individual, deap_set
    from gpvac.primitives import VACUUM

    if draws != "inline":  # a _randbelow that is not CPython's own: drawn through it
        own = random.Random._randbelow_with_getrandbits
        monkeypatch.setattr(random.Random, "_randbelow", lambda self, n: own(self, n))

    from gpvac.evolve.gp import tournament as _select

    ds = deap_set(VACUUM)
    random.seed(5)
    probe = [Individual(gp.genHalfAndHalf(ds.deap, 1, 2)) for _ in range(3)]
    for ind in probe:
        ind.fitness.values = (1.0,)
    state = random.getstate()
    inline = _select.select_indices(probe, 2, _select.TOURNAMENT, 2) is not None
    random.setstate(state)
    assert inline == (draws == "inline")  # one numba pass over CPython's state, else through random
    for _ in range(30):
        pop = [Individual(gp.genHalfAndHalf(ds.deap, 1, 4)) for _ in range(random.randint(1, 60))]
        for ind in pop:  # many ties, in fitness and in size
            ind.fitness.values = (random.choice([0.1, 0.2, 0.3, random.random()]),)
        for size in (1, 2, 7):
            for parsimony in (1.0, 1.4, 2.0):
                state = random.getstate()
                stock = tools.selDoubleTournament(pop, 37, size, parsimony, fitness_first)
                after = random.getstate()
                random.setstate(state)
                ours = toolbox_module._double_tournament(pop, 37, size, parsimony, fitness_first)
                assert [id(x) for x in ours] == [id(x) for x in stock] and random.getstate() == after
            state = random.getstate()
            stock = tools.selTournament(pop, 23, size)
            after = random.getstate()
            random.setstate(state)
            assert [id(x) for x in toolbox_module._tournament(pop, 23, size)] == [id(x) for x in stock]
            assert random.getstate() == after


def _trees(pset, n, seed):
    from gpvac.evolve.gp.deap_types import Individual

    random.seed(seed)
    return [Individual(gp.genHalfAndHalf(pset, 1, random.choice([2, 5, 9]))) for _ in range(n)]


@pytest.mark.parametrize("ids", ["read in place", "copied out"])
@pytest.mark.parametrize("set_name", ["vacuum", "lawnmower"])
def test_the_crossovers_and_mutations_draw_and_change_trees_as_deaps_do(set_name, ids, monkeypatch):
    """gpvac's cxOnePoint, cxOnePointLeafBiased, mutUniform and mutShrink against DEAP's, on
    the same trees from the same random state: the same children (node by node, constants
    included), the same heights after, and the same random state after."""
    from gpvac.evolve.gp import variation as _variation
    from gpvac.evolve.gp.deap_types import deap_set
    from gpvac.primitives import get_primitive_set

    if ids != "read in place":
        monkeypatch.setattr(_variation, "direct", lambda: False)

    ds = deap_set(get_primitive_set(set_name))
    assert _variation.untyped(ds.deap)
    expr = partial(gp.genFull, min_=0, max_=2)
    pairs = [(gp.cxOnePoint, _variation.cx_one_point, 2),
             (partial(gp.mutUniform, expr=expr, pset=ds.deap), partial(_variation.mut_uniform, expr=expr, pset=ds.deap), 1),
             (gp.mutShrink, _variation.mut_shrink, 1)]
    for termpb in (0.0, 0.1, 0.5, 1.0):
        pairs.append((partial(gp.cxOnePointLeafBiased, termpb=termpb),
                      partial(_variation.cx_one_point_leaf_biased, termpb=termpb), 2))
    trees = _trees(ds.deap, 300, 11)
    trees.append(type(trees[0])([ds.deap.terminals[object][0]]))  # a single leaf: nothing to cross
    changed = 0
    for stock, ours, arity in pairs:
        for k in range(len(trees) - arity + 1):
            parents = trees[k:k + arity]
            state = random.getstate()
            a = stock(*[t.__deepcopy__({}) for t in parents])
            after = random.getstate()
            random.setstate(state)
            b = ours(*[t.__deepcopy__({}) for t in parents])
            assert [str(t) for t in b] == [str(t) for t in a]
            assert [[type(n) for n in t] for t in b] == [[type(n) for n in t] for t in a]
            assert [t.height for t in b] == [gp.PrimitiveTree.height.fget(t) for t in a]
            assert random.getstate() == after
            changed += [str(t) for t in b] != [str(t) for t in parents]
    assert changed > 1000  # the operators did change trees


@pytest.mark.parametrize("set_name", ["vacuum", "lawnmower"])
def test_picking_programs_out_of_a_batch_gives_what_numpy_gives(set_name):
    """The evolver's one-pass pick of distinct programs equals ``EncodedBatch.select``."""
    import numpy as np

    from gpvac.evolve.gp.batch_pick import select
    from gpvac.primitives import get_primitive_set
    from gpvac.primitives.random_programs import random_program

    pset = get_primitive_set(set_name)
    rng = np.random.default_rng(4)
    batch = encode_programs([random_program(pset, rng, max_height=6) for _ in range(60)])
    for picks in ([0], [59, 3, 3, 17], list(range(60))[::-1], list(rng.integers(0, 60, 200))):
        ours, numpy_way = select(batch, picks), batch.select(picks)
        for name in ("codes", "ends", "offsets", "consts"):
            a, b = getattr(ours, name), getattr(numpy_way, name)
            assert a.dtype == b.dtype and np.array_equal(a, b), name
