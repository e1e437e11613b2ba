"""cffi build script: compiles the C core (csrc/fricomp/*.c) into fricomp._core.

The declarations given to cffi are the core's own public headers, run through
the C preprocessor with FC_CDEF defined (which leaves out the system includes),
so there is one source of truth and the compiler checks every struct layout.
"""
import glob
import os
import re
import shlex
import subprocess
import sysconfig

from cffi import FFI

HERE = os.path.dirname(os.path.abspath(__file__))
CSRC = os.path.join(HERE, "csrc", "fricomp")


def _preprocessed_header() -> str:
    cc = shlex.split(os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc")[:1]
    out = subprocess.run(cc + ["-E", "-P", "-DFC_CDEF", os.path.join(CSRC, "fricomp.h")],
                         check=True, capture_output=True, text=True).stdout
    # integer capacities and limits of every public header (FC_MAX_DELAY, FC_COMMISSION_TIME_MAX,
    # ...), so Python sizes arrays and states bounds from the same numbers as the C core
    defines = {}
    for header in sorted(glob.glob(os.path.join(CSRC, "fc_*.h"))):
        with open(header) as fh:
            defines.update(re.findall(r"^#define (FC_[A-Z0-9_]+) (\d+)\b", fh.read(), flags=re.M))
    return out + "\n" + "\n".join(f"#define {k} {v}" for k, v in sorted(defines.items())) + "\n"


ffibuilder = FFI()
ffibuilder.cdef(_preprocessed_header())
ffibuilder.set_source(
    "fricomp._core",
    '#include "fricomp.h"',
    sources=sorted(os.path.relpath(p, HERE) for p in glob.glob(os.path.join(CSRC, "*.c"))),
    include_dirs=[os.path.relpath(CSRC, HERE)],
    # a changed header (fc_math.h, a comment-only edit...) must rebuild the extension too
    depends=sorted(os.path.relpath(p, HERE) for p in glob.glob(os.path.join(CSRC, "*.h"))),
    extra_compile_args=["-std=c99", "-O2"],
    libraries=["m"],
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
