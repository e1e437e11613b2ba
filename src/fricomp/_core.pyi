# The cffi extension that build_core.py compiles from csrc/fricomp: its API is the C
# headers (fc_*.h), which cffi exposes dynamically, so the stub can only say "any".
from typing import Any

ffi: Any
lib: Any
