"""Individuals with ADFs for DEAP: a list of trees, one per branch, each from its own set.

Rules:
- An individual is an :class:`AdfIndividual`: ``branches[b]`` is a DEAP tree grown from
  branch b's own DEAP primitive set (its functions, terminals, ``argJ`` and the ADF calls it
  may make), as in DEAP's ADF example (``examples/gp/adf_symbreg.py``). ``len`` is the total
  node count (logbook sizes, parsimony tournaments); ``height`` the highest branch.
- Crossover is branch-typed: one branch index is drawn uniformly (ECJ's default tree
  choice), and that branch of one parent crosses only with the same branch of the other, with
  the configured operator and Koza's height limit applied per branch. Mutation likewise picks
  a branch and mutates it with that branch's set. Initialisation grows every branch by ramped
  half-and-half with the population's heights.
- Outside this module an individual is a :class:`~gpvac.primitives.Program` of the branched
  set (``branches(adf0 body, ..., rpb body)``): :class:`AdfSet` has the same ``describe``,
  ``to_program`` and ``to_tree`` as the single-tree ``DeapSet``, so the generation loop,
  checkpoints, hall of fame and evaluation do not change.
"""

from __future__ import annotations

import random
from functools import partial

from deap import base, creator, gp, tools

from gpvac.errors import ProgramError
from gpvac.evolve.gp.deap_types import FITNESS_CLASS, DeapSet, _fast_height
from gpvac.primitives import Node, Program
from gpvac.primitives.adf import ROOT_NAME, branch_spans, branch_subset


class BranchTree(gp.PrimitiveTree):
    """One branch's tree: a fast shallow copy (nodes are shared) and a fast height."""

    height = property(_fast_height)

    def __deepcopy__(self, memo=None):
        new = gp.PrimitiveTree.__new__(BranchTree)
        list.extend(new, self)
        return new


class AdfIndividual:
    """A program with ADFs as DEAP sees it: ``branches`` (ADF trees, then the RPB) and ``fitness``."""

    def __init__(self, branches=()):
        self.branches = list(branches)
        self.fitness = getattr(creator, FITNESS_CLASS)()

    def __len__(self) -> int:
        return sum(len(t) for t in self.branches)

    @property
    def height(self) -> int:
        return max(t.height for t in self.branches)

    def __eq__(self, other) -> bool:
        return isinstance(other, AdfIndividual) and self.branches == other.branches

    __hash__ = None

    def __deepcopy__(self, memo=None):
        new = AdfIndividual.__new__(AdfIndividual)
        state = self.__dict__.copy()
        state["branches"] = [t.__deepcopy__() for t in self.branches]
        fit = object.__new__(type(self.fitness))
        fit.wvalues = self.fitness.wvalues
        state["fitness"] = fit
        new.__dict__.update(state)
        return new


class AdfSet:
    """The DEAP side of a branched set: one :class:`DeapSet` per branch."""

    def __init__(self, pset, specs):
        self.pset = pset
        self.specs = tuple(specs)
        self.branch_sets = [DeapSet(branch_subset(pset, b, spec.names)) for b, spec in enumerate(self.specs)]
        self._root = Node(ROOT_NAME, len(self.specs))

    def describe(self, ind) -> tuple[Program, str, int]:
        nodes, texts, height = [self._root], [], 0
        for ds, tree in zip(self.branch_sets, ind.branches):
            prog, text, h = ds.describe(tree)
            nodes.extend(prog.nodes)
            texts.append(text)
            height = max(height, h)
        return Program(self.pset, tuple(nodes)), f"{ROOT_NAME}({', '.join(texts)})", height

    def to_program(self, ind) -> Program:
        return self.describe(ind)[0]

    def to_tree(self, program: Program) -> AdfIndividual:
        """An individual for ``program`` (no draws, no eval); ProgramError when a branch uses a
        primitive its config does not give it."""
        if program.pset.id != self.pset.id:
            raise ValueError(f"program is for {program.pset.id}, this set is {self.pset.id}")
        trees = []
        for spec, ds, (start, end) in zip(self.specs, self.branch_sets, branch_spans(program.nodes)):
            nodes = program.nodes[start:end]
            for node in nodes:
                if node.value is None and node.name not in ds.pset:
                    raise ProgramError(f"branch {spec.name} uses {node.name!r}, which [branches.{spec.name}] "
                                       f"does not give it")
                if node.value is not None and ds.pset.constant is None:
                    raise ProgramError(f"branch {spec.name} uses a constant, which [branches.{spec.name}] "
                                       f"does not give it")
            trees.append(BranchTree(ds.to_tree(Program(ds.pset, nodes))))
        return AdfIndividual(trees)


def _new_individual(branch_exprs):
    return AdfIndividual([BranchTree(expr()) for expr in branch_exprs])


def _mate(ind1, ind2, operators):
    """Branch-typed crossover: the same branch of both parents, with that branch's operator."""
    b = random.randrange(len(operators))
    ind1.branches[b], ind2.branches[b] = operators[b](ind1.branches[b], ind2.branches[b])
    return ind1, ind2


def _mutate(ind, operators):
    """Mutate one branch (drawn uniformly) with one of the configured operators for its set."""
    b = random.randrange(len(operators))
    (ind.branches[b],) = random.choice(operators[b])(ind.branches[b])
    return (ind,)


def build_adf_toolbox(config, limited, select, mutation_table, crossover) -> tuple[base.Toolbox, AdfSet]:
    """The toolbox for a config with [branches]; ``limited``/``select``/``mutation_table``/
    ``crossover`` (a DEAP set's crossover, limits included) come from the single-tree toolbox
    so both use the same operators and limits."""
    ads = AdfSet(config.primitive_set, config.branches)
    pop, var = config.population, config.variation
    tb = base.Toolbox()
    exprs = [partial(gp.genHalfAndHalf, pset=ds.deap, min_=pop.init_min_height, max_=pop.init_max_height)
             for ds in ads.branch_sets]
    tb.register("individual", _new_individual, exprs)
    tb.register("population", tools.initRepeat, list, tb.individual)
    select(tb)
    tb.register("mate", _mate, operators=[crossover(ds) for ds in ads.branch_sets])
    per_branch = []
    for ds in ads.branch_sets:
        table = mutation_table(ds)
        names = [n for n in var.mutation if n != "ephemeral" or ds.pset.constant is not None]
        per_branch.append(tuple(limited(table[n]) for n in names) or (limited(gp.mutShrink),))
    tb.register("mutate", _mutate, operators=per_branch)
    tb.register("clone", AdfIndividual.__deepcopy__)
    return tb, ads
