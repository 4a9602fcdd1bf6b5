"""Scoring a population: the fitness problem of a run (:mod:`.problem`), the pool that spreads
it over worker processes (:mod:`.pool`), what runs in a worker (:mod:`.worker_tasks`), the
local workers' lifetime (:mod:`.worker_processes`) and their exit when the run dies
(:mod:`.orphan`)."""
