"""The compiled tangent-plane roll (putter/_plane_roll.c); everything else is in pyproject.toml.

Optional: without a C compiler the install goes on and the roll runs in Python (putter.plane_roll).
-ffp-contract=off keeps the kernel's arithmetic that of the Python loop, bit for bit.
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension("putter._plane_roll", ["putter/_plane_roll.c"],
                             extra_compile_args=["-O2", "-ffp-contract=off"], libraries=["m"], optional=True)])
