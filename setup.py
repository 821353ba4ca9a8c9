"""The compiled bounding kernel (critera.kernel._bounds), built at install by setuptools.

Everything else is in pyproject.toml.  The extension is optional: where it cannot be
built (no C compiler) the install goes on and critera runs on its numpy path, and says so
(``critera --version``).  The flags keep IEEE-754 semantics: no fast-math, no FMA
contraction (critera/kernel/rounding.h states the argument they serve).
"""

import sys

from setuptools import Extension, setup

if sys.platform == "win32":
    FLAGS = ["/O2", "/fp:strict"]
else:
    FLAGS = ["-O3", "-std=c99", "-fno-fast-math", "-ffp-contract=off", "-fno-math-errno"]

setup(ext_modules=[Extension("critera.kernel._bounds", ["critera/kernel/_bounds.c"],
                             depends=["critera/kernel/rounding.h", "critera/kernel/leg_checks.h",
                                      "critera/kernel/segment_gaps.h",
                                      "critera/kernel/point_legs.h", "critera/kernel/det.h",
                                      "critera/kernel/det_products.h",
                                      "critera/kernel/krawczyk.h", "critera/kernel/tau.h"],
                             extra_compile_args=FLAGS,
                             optional=True)])
