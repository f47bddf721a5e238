"""Build of the optional compiled closed-form kernel (the metadata is in pyproject.toml).

harp_nlp/solvers/_kernel.c is a CPython extension on the buffer protocol only: no numpy
headers at build time, a C compiler is all it needs. It is optional: where it cannot be
built, the install goes on and harp_nlp uses the numpy closed form, with the same answers
(README "Performance"). The module records the SHA-256 of the source it was built from, so a
kernel left over from other sources is not used (harp_nlp/solvers/kernel.py).
"""
import hashlib
import os
import shutil

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.join("harp_nlp", "solvers", "_kernel.c")


class BuildKernel(build_ext):
    """build_ext that also puts the kernel beside its source in the tree being installed, so
    that the tests of a checkout (``python -m pytest`` imports the checkout's harp_nlp, not the
    installed one) run the kernel that ``pip install .`` just built."""

    def run(self) -> None:
        super().run()
        if self.inplace:
            return
        for ext in self.extensions:
            built = self.get_ext_fullpath(ext.name)
            target = os.path.join(HERE, self.get_ext_filename(ext.name))
            if os.path.exists(built) and os.path.isdir(os.path.dirname(target)):
                shutil.copyfile(built, target)


with open(os.path.join(HERE, SOURCE), "rb") as f:
    digest = hashlib.sha256(f.read()).hexdigest()

kernel = Extension(
    "harp_nlp.solvers._kernel",
    sources=[SOURCE],
    define_macros=[("KERNEL_SOURCE_SHA256", f'"{digest}"')],
    # IEEE arithmetic kept (no -ffast-math: NaN tests and rounding must match the numpy code);
    # -fno-math-errno lets sqrt compile to one instruction
    extra_compile_args=["-O3", "-fno-math-errno", "-std=c99"] if os.name == "posix" else [],
    optional=True,
)

setup(ext_modules=[kernel], cmdclass={"build_ext": BuildKernel})
