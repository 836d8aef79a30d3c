"""The one compiled part: gpcore._kernel_values (gpcore/_kernel_values.c), kernel values with glibc's
vector exp and log. It is optional: where it cannot be built (no C compiler, no x86_64 glibc), the
install goes on and gpcore.kernels computes the same kernels in numpy (gpcore.kernels.KERNEL_VALUES
tells which path a run took). The rest of the project's metadata is in pyproject.toml."""
from setuptools import Extension, setup

setup(ext_modules=[Extension(
    "gpcore._kernel_values",
    sources=["gpcore/_kernel_values.c"],
    # no fused multiply-add: the arithmetic rounds step by step, as numpy's does; no floating-point
    # traps and no errno from sqrt (flags only, no value changes), so that the loops vectorise
    extra_compile_args=["-O3", "-ffp-contract=off", "-fno-trapping-math", "-fno-math-errno"],
    libraries=["mvec", "m"],
    optional=True,
)])
