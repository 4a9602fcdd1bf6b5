"""A whole run: ``evolve`` a config into a run folder and ``resume`` one (:mod:`.driver`); the
generation loop (:mod:`.evolver`) and its state (:mod:`.state`); checkpoints
(:mod:`.checkpoint`, checked by :mod:`.verify`); the run lock (:mod:`.lock`); which files gpvac
wrote (:mod:`.manifest`); progress (:mod:`.progress`); and what a run leaves in its folder
(:mod:`.report`, :mod:`.fitness_plot`, :mod:`.robot_table`)."""
