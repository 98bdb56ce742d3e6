"""rnpipe: rolling noise of high-speed trains on periodic slab track, from first principles.

The Python face of the ``rnpipe`` command: a :class:`Study` is a configuration (the embedded
``pipeline.toml``, a file, a profile, overrides) on a content-addressed artifact store; its
methods are the CLI's commands, and its results come back labelled::

    import rnpipe

    soft = rnpipe.Study(profile="smoke", set={"track.pad_stiffness_n_per_m": 5e7})
    soft.build()
    r = soft.export("track.receptance", speed_kmh=350)  # xarray.Dataset
    r["receptance"]                                      # complex, m/N, over frequency (Hz)

SI units throughout, complex amplitudes for e^{+i omega t}; every variable carries ``units``
and a ``long_name`` that names the quantity (and the paper's equation where there is one).
``rnpipe.tables()`` lists the public tables with their dimensions and units.
"""

from ._native import (
    ArtifactError,
    BuildError,
    ConfigError,
    NotBuiltError,
    RnpipeError,
    UsageError,
    __version__,
    embedded_config,
)
from ._labelled import Labelled
from ._progress import RnpipeWarning
from ._study import Artifact, Study, open_artifact, tables

__all__ = [
    "Artifact",
    "ArtifactError",
    "BuildError",
    "ConfigError",
    "Labelled",
    "NotBuiltError",
    "RnpipeError",
    "RnpipeWarning",
    "Study",
    "UsageError",
    "__version__",
    "embedded_config",
    "open_artifact",
    "tables",
]
