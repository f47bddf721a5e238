"""Build of the optional compiled closed-form kernel (the metadata is in pyproject.toml).

harp_nlp/solvers/_kernel.c is a CPython extension on the buffer protocol only: a thin wrapper
that #includes the dependency-free C library harp_nlp/c/harp_payload.c (shipped as package
data for C and C++ users, docs/guide/c-library.md), so there is one C implementation. No numpy
headers at build time, a C compiler is all it needs. It is optional: where it cannot be built,
the install goes on and harp_nlp uses the numpy closed form, with the same answers. The module
records the SHA-256 of the sources it was built from, so a kernel left over from other sources
is not used (harp_nlp/solvers/kernel.py).

``pip install .`` leaves the checkout as it found it: the build tree and the egg-info go to a
directory under the system's temporary directory (``HARP_NLP_BUILD_DIR`` overrides it), and
the built module only into the wheel. An editable install (``pip install -e .``) builds the
module in place, beside its source, as editable installs do.
"""
import hashlib
import os
import sys
import tempfile

from setuptools import Extension, setup

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.join("harp_nlp", "solvers", "_kernel.c")
LIBRARY = os.path.join("harp_nlp", "c")
DIGESTED = (SOURCE, os.path.join(LIBRARY, "harp_payload.c"), os.path.join(LIBRARY, "harp_payload.h"))

digest = hashlib.sha256()
for name in DIGESTED:
    with open(os.path.join(HERE, name), "rb") as f:
        digest.update(f.read())

kernel = Extension(
    "harp_nlp.solvers._kernel",
    sources=[SOURCE],
    include_dirs=[LIBRARY],
    depends=list(DIGESTED),
    define_macros=[("KERNEL_SOURCE_SHA256", f'"{digest.hexdigest()}"')],
    # IEEE arithmetic kept (no -ffast-math: NaN tests and rounding must match the numpy code);
    # -fno-math-errno lets sqrt compile to one instruction; -fno-trapping-math (no FP traps are
    # enabled: results unchanged) lets the library's structure-of-arrays loops vectorise with
    # selects. Never -march=native: the wheel runs on any x86-64 (the library's block loops pick
    # AVX2 at run time where the CPU has it, target_clones) and on aarch64.
    extra_compile_args=["-O3", "-fno-math-errno", "-fno-trapping-math", "-std=c99"] if os.name == "posix" else [],
    optional=True,
)

# out of the checkout: build/ and harp_nlp.egg-info would otherwise be left in it
build_dir = os.environ.get("HARP_NLP_BUILD_DIR") or os.path.join(
    tempfile.gettempdir(), "harp_nlp-build-" + hashlib.sha256(HERE.encode()).hexdigest()[:12])
editable = any(a in ("editable_wheel", "develop") or a.startswith("--inplace") for a in sys.argv[1:])
options = {"egg_info": {"egg_base": build_dir}}
if not editable:
    os.makedirs(build_dir, exist_ok=True)
    options["build"] = {"build_base": os.path.join(build_dir, "build")}
else:
    os.makedirs(build_dir, exist_ok=True)

setup(ext_modules=[kernel], options=options)
