"""The package list and the compiled tangent-plane roll (putter/world/_plane_roll.c); the rest is in pyproject.toml.

Packages: putter and controllers with their subpackages, the presets' folder, and the top-level models/
folder installed as putter.models (pyproject.toml maps the folder and lists each folder's data files).
The kernel is optional: without a C compiler the install goes on and the roll runs in Python
(putter.world.roll). -ffp-contract=off keeps the kernel's arithmetic that of the Python loop, bit for bit;
-O3 reorders no floating-point arithmetic (that would take -ffast-math).
"""

from setuptools import Extension, find_packages, setup

# folders of data files are listed as packages too, as setuptools asks (they hold no modules)
DATA_PACKAGES = ["controllers.presets", "controllers.presets.peers", "putter.models", "putter.models.greens"]

setup(packages=find_packages(include=["putter", "putter.*", "controllers", "controllers.*"]) + DATA_PACKAGES,
      ext_modules=[Extension("putter.world._plane_roll", ["putter/world/_plane_roll.c"],
                             extra_compile_args=["-O3", "-ffp-contract=off"], libraries=["m"], optional=True)])
