from setuptools import setup

# The C core is compiled by cffi from csrc/fricomp/*.c (see build_core.py).
setup(cffi_modules=["build_core.py:ffibuilder"])
