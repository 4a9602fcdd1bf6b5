"""Package discovery that pyproject.toml cannot express on its own: every ``gpvac*`` package
found under gpvac/, plus ``gpvac.experiments``, whose folder is the top-level experiments/."""

from setuptools import find_packages, setup

setup(packages=find_packages(include=["gpvac", "gpvac.*"]) + ["gpvac.experiments"],
      package_dir={"gpvac.experiments": "experiments"})
