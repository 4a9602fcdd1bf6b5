"""The GP machinery behind DEAP's boundary: creator classes and primitive sets
(:mod:`.deap_types`), variation (:mod:`.variation`), tournaments (:mod:`.tournament`), Koza's
fitness-proportionate over-selection (:mod:`.koza_selection`), picking programs out of an
encoded batch (:mod:`.batch_pick`), individuals with ADFs (:mod:`.adf_trees`) and the toolbox
that ties them to a config (:mod:`.toolbox`)."""
