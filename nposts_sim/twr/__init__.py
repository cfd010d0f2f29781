"""Drive-file iteration (time waveform replication, as MTS RPC / Siemens TWR do).

Modules: ``signals`` (random drive, tapers, band masks), ``frf`` (H1 identification and
multiple coherence), ``inverse`` (regularised inverse FRF applied to whole records),
``plant`` (the Plant interface: the rig and an analytic linear MIMO plant), ``target``
(targets from bags / CSV, channel selection, the padded record), ``iterate`` (identify,
first drive, correct and repeat, stop or detect divergence), ``report`` (json, Markdown,
plots, CSV). Method and figures: docs/drive-iteration.md.
"""
from .frf import FRF, identify
from .inverse import InverseFRF
from .iterate import IterationSettings, TWRResult, iterate
from .plant import LinearPlant, Plant, RigPlant

__all__ = ["FRF", "identify", "InverseFRF", "IterationSettings", "TWRResult", "iterate",
           "LinearPlant", "Plant", "RigPlant"]
