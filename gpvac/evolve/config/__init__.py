"""A run's config: ``experiments/*.toml`` -> a frozen, fully checked :class:`EvolveConfig`
(:mod:`.run_config`), built from the sections in :mod:`.schema` and the ``[branches]``
architecture of programs with ADFs (:mod:`.branches`)."""
