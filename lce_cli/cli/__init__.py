"""The ``lce`` command line: a thin layer that parses arguments and calls the library.

Thread policy, set here because this package is imported before NumPy (the commands import
the library lazily): OpenBLAS, NumPy's and SciPy's BLAS, runs one thread unless
``OPENBLAS_NUM_THREADS`` is set already; MKL (PARDISO) keeps its threads.  Why: the two
libraries each keep a pool that spins after a call, and on a laptop's few cores they take
the cores from each other.  Measured on 2 cores, whole commands, median of 3: a PARDISO LDL^T
of a 4.5k-unknown tangent after a Lanczos solve (ARPACK's vector work is OpenBLAS) 53-71 ms
against 26-30 ms; ``lce run cases/bilayer.yaml`` 16.2 s against 11.9 s; the full 3D microvalve
44.7 s against 32.0 s; ``--until critical`` 6.6 s against 4.0 s.  Both libraries on one
thread is slower (5.4 s against 4.5 s, same pairing), MKL alone on one thread too (5.1 s).
A sweep's workers get their share of the cores on top of this (:mod:`lce_cli.sweep`).

MKL's threads (Intel OpenMP) go to sleep as soon as a parallel region ends
(``KMP_BLOCKTIME=0`` unless set) instead of spinning 200 ms for the next one: between two
factorizations the process assembles, on the assembly threads (:mod:`lce_cli.forms.parallel`),
and a spinning MKL thread takes one of the two cores from them.  Measured on the full 3D
valve, the same code with and without, 6 pairs: wall 0.92 (0.83-1.01), CPU 32.5 against
44.3 s; a factorization alone is a little slower for it (8.4k unknowns: 40-52 against 37-39
ms), so small runs gain nothing.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("KMP_BLOCKTIME", "0")
