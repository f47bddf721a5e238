"""Build of the optional compiled closed-form kernel (the metadata is in pyproject.toml).

harp_nlp/solvers/_kernel.c is a CPython extension on the buffer protocol only: no numpy
headers at build time, a C compiler is all it needs. It is optional: where it cannot be
built, the install goes on and harp_nlp uses the numpy closed form, with the same answers
(README "Performance").
"""
import os

from setuptools import Extension, setup

unix = os.name == "posix"
kernel = Extension(
    "harp_nlp.solvers._kernel",
    sources=["harp_nlp/solvers/_kernel.c"],
    # IEEE arithmetic kept (no -ffast-math: NaN tests and rounding must match the numpy code);
    # -fno-math-errno lets sqrt compile to one instruction
    extra_compile_args=["-O3", "-fno-math-errno", "-std=c99"] if unix else [],
    optional=True,
)

setup(ext_modules=[kernel])
