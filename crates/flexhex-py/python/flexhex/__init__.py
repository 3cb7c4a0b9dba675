"""flexhex: flexure-jointed hexapods (Stewart platforms) from Python.

A thin layer over the Rust library ``flexhex`` (never the CLI). Units are SI (m, kg, s, N,
rad); names ending in ``_hz`` are in hertz; spatial vectors are ``[angular; linear]``
(Chen 2001 eq. 1.12). Every error raised is a :class:`FlexhexError`: :class:`ConfigError`
(hexapod description), :class:`DataError` (arrays), :class:`NumericalError` (computation).
"""

from ._flexhex import (
    ConfigError,
    DataError,
    FlexhexError,
    FrfResult,
    Gram,
    Hexapod,
    Identification,
    Model,
    NumericalError,
    frf,
    identify,
    lti_norm,
    merge,
    simulate,
    version,
)
from ._experiments import TARGETS, Calibration, Decoupling, calibrate, decouple, reproduce

__version__ = version()

__all__ = [
    "TARGETS",
    "Calibration",
    "Decoupling",
    "ConfigError",
    "DataError",
    "FlexhexError",
    "FrfResult",
    "Gram",
    "Hexapod",
    "Identification",
    "Model",
    "NumericalError",
    "calibrate",
    "decouple",
    "frf",
    "identify",
    "lti_norm",
    "merge",
    "reproduce",
    "simulate",
]
