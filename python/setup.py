# SPDX-License-Identifier: Apache-2.0
"""The C part of the package: lib/ (double, the host tools' limits) and the
tools' file readers and writers, built from the repository around this
directory, or from the copy an sdist carries in _src/."""
import glob
import os
import re
import shutil

from setuptools import Extension, setup
from setuptools.command.build_clib import build_clib
from setuptools.command.sdist import sdist

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE) if os.path.exists(os.path.join(HERE, "..", "lib", "calibrate.c")) else os.path.join(HERE, "_src")


def make_var(path, name):
    """NAME's value in a Makefile-style file (HOST_LIMITS ?= ..., TOOL_HELPERS = ...)."""
    with open(os.path.join(ROOT, path)) as f:
        m = re.search(r"^%s\s*\??=\s*(.*)$" % name, f.read(), re.M)
    if not m:
        raise RuntimeError("%s: no %s line" % (path, name))
    return m.group(1).split()



# the Makefile's host limits, so that the numbers equal build/bin/acal-calibrate's
macros = [tuple(d[2:].split("=", 1)) for d in make_var("Makefile", "HOST_LIMITS")]
helpers = make_var("tests/lists.mk", "TOOL_HELPERS")
inc = [os.path.join(ROOT, "include"), os.path.join(ROOT, "tools")]
redirect = os.path.join(HERE, "csrc", "redirect.h")
# the tools' flags (Makefile TOOL_CFLAGS, -O2): the same code as the tools'
cflags = ["-std=c11", "-O2", "-Wall", "-Wextra", "-include", redirect]
sources = sorted(glob.glob(os.path.join(ROOT, "lib", "*.c"))) + [os.path.join(ROOT, "tools", h + ".c") for h in helpers]
# relative to this directory: setuptools refuses absolute source paths
acal = ("acal", {"sources": [os.path.relpath(s, HERE) for s in sources], "include_dirs": inc,
                 "macros": macros + [("_POSIX_C_SOURCE", "200809L")], "cflags": cflags})


class BuildClibOutside(build_clib):
    """The library's sources lie outside this directory: not listed in the
    egg-info's SOURCES (which refuses such paths); the sdist copies them."""

    def get_source_files(self):
        return []


class SdistWithSources(sdist):
    """The sdist carries the C sources it builds from in _src/."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        for pattern in ["lib/*.c", "lib/*.h", "include/acal/*.h", "tools/*.h", "Makefile", "tests/lists.mk", "LICENSE"] + \
                ["tools/%s.c" % h for h in helpers]:
            for src in glob.glob(os.path.join(ROOT, pattern)):
                dst = os.path.join(base_dir, "_src", os.path.relpath(src, ROOT))
                os.makedirs(os.path.dirname(dst), exist_ok=True)
                shutil.copy2(src, dst)


setup(
    libraries=[acal],
    ext_modules=[Extension("activecal._core", sources=["csrc/_core.c"], include_dirs=inc + [os.path.join(HERE, "csrc")],
                           define_macros=macros + [("_POSIX_C_SOURCE", "200809L")], extra_compile_args=["-std=c11", "-Wall", "-Wextra", "-include", redirect])],
    cmdclass={"sdist": SdistWithSources, "build_clib": BuildClibOutside},
)
