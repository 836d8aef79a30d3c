"""The compiled parts: gpcore._kernel_values (gpcore/_kernel_values.c), kernel values with glibc's
vector exp and log, and gpcore._half_turn (gpcore/_half_turn.c), the half-turn blocks of a kernel
matrix in one pass. Both are optional: where they cannot be built (no C compiler; for the first, no
x86_64 glibc), the install goes on and gpcore computes the same in numpy (gpcore.kernels.KERNEL_VALUES
tells which path a run's kernel values took; the half-turn blocks are the same bit for bit either way).
The rest of the project's metadata is in pyproject.toml."""
from setuptools import Extension, setup

# no fused multiply-add: the arithmetic rounds step by step, as numpy's does
EXACT = ["-O3", "-ffp-contract=off"]

setup(ext_modules=[Extension(
    "gpcore._kernel_values",
    sources=["gpcore/_kernel_values.c"],
    # no floating-point traps and no errno from sqrt (flags only, no value changes): the loops vectorise
    extra_compile_args=EXACT + ["-fno-trapping-math", "-fno-math-errno"],
    libraries=["mvec", "m"],
    optional=True,
), Extension("gpcore._half_turn", sources=["gpcore/_half_turn.c"], extra_compile_args=EXACT, optional=True)])
