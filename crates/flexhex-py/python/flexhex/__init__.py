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
    version,
)

__version__ = version()

__all__ = [
    "ConfigError",
    "DataError",
    "FlexhexError",
    "FrfResult",
    "Gram",
    "Hexapod",
    "Identification",
    "Model",
    "NumericalError",
    "frf",
    "identify",
    "lti_norm",
]
