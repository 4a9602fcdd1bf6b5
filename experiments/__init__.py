"""The built-in run configs (``*.toml``), rooms (``rooms/``) and programs (``programs/``).

Installed, this folder is the package ``gpvac.experiments``; :mod:`gpvac.paths` finds it
through importlib.resources (or, in a source checkout, beside the ``gpvac`` folder).
"""
