"""talkhead: speech-driven facial animation (the SSGPDM-VLMM, baselines, sliding-window networks).

    import talkhead
    model = talkhead.Model.load("m.thm")
    line = model.animate("line.wav", transcript="bin blue at f two now")

talkhead.distributed runs training, batches and evaluation on a Dask cluster.
"""
import os as _os

# Threads waiting for work sleep instead of spinning (unless the user chose otherwise): a
# spinning OpenMP thread takes the core of every other process on the machine (measured: two
# processes training side by side on 2 cores took 80 s each, 30 s each with passive waiting).
# Read once, when OpenMP starts: so before the compiled module is loaded.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from ._talkhead import *  # noqa: F401,F403,E402 (the compiled module is the library)
from ._talkhead import __doc__ as _doc  # noqa: F401,E402
from ._talkhead import TrainingGraph, versions  # noqa: F401,E402 (used by talkhead.distributed)
