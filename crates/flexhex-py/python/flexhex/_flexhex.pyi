"""Type stubs of the compiled module flexhex._flexhex (units in the docstrings)."""

from os import PathLike
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
_C128 = npt.NDArray[np.complex128]
_OneOrSix = Union[float, Sequence[float]]

class FlexhexError(Exception): ...
class ConfigError(FlexhexError): ...
class DataError(FlexhexError): ...
class NumericalError(FlexhexError): ...

class Hexapod:
    """A flexure-jointed hexapod (Chen 2001 Fig. 1.3). Picklable."""

    @staticmethod
    def preset(name: str) -> "Hexapod": ...
    @staticmethod
    def from_toml(path: Union[str, PathLike[str]]) -> "Hexapod": ...
    @staticmethod
    def from_joints(
        base: Sequence[Sequence[float]],
        payload: Sequence[Sequence[float]],
        mass: float,
        com: Sequence[float],
        inertia: Sequence[Sequence[float]],
        stiffness: _OneOrSix,
        damping: _OneOrSix,
        moving_mass: _OneOrSix = 0.0,
        name: str = "custom",
    ) -> "Hexapod": ...
    @property
    def name(self) -> str: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def base_joints(self) -> _F64:
        """6 x 3 base joints in {B} (m)."""
    @property
    def payload_joints(self) -> _F64:
        """6 x 3 payload joints in {B} at home (m)."""
    @property
    def strut_lengths(self) -> _F64:
        """(6,) home strut lengths (m)."""
    @property
    def mass(self) -> float:
        """Payload mass (kg)."""
    def model(self, about: Optional[Sequence[float]] = None) -> "Model": ...
    def to_toml(self) -> str: ...

class Model:
    """Joint-space model (Chen 2001 eqs. 1.10-1.12); every matrix (6, 6) float64."""

    @property
    def about(self) -> tuple[float, float, float]: ...
    @property
    def jacobian(self) -> _F64: ...
    @property
    def mass_matrix(self) -> _F64: ...
    @property
    def stiffness(self) -> _F64: ...
    @property
    def damping(self) -> _F64: ...
    @property
    def strut_mass(self) -> _F64: ...
    @property
    def natural_frequencies_hz(self) -> _F64: ...
    @property
    def mode_shapes(self) -> _F64: ...
    @property
    def cartesian_stiffness(self) -> _F64: ...

class Identification:
    @property
    def estimate(self) -> _F64: ...
    @property
    def standard_error(self) -> Optional[_F64]: ...
    @property
    def method(self) -> str: ...
    @property
    def samples(self) -> int: ...

def identify(acc: _F64, fb: _F64, method: str = "spde") -> Identification:
    """X in acc X ~ fb (N x n each; acc m/s^2, fb N -> X kg); spde = P^-1 # Q (Chen 2001
    eq. 3.11), ols = (A^T A)^-1 A^T B (with standard errors), procrustes = symmetric LS
    (Sec. 3.4). Reads C- or Fortran-contiguous float64 arrays in place, without a copy (the
    same estimate bit for bit in either order); GIL released; one thread
    below 2^20 rows (FLEXHEX_THREADS=k overrides)."""

class Gram:
    def __init__(self) -> None: ...
    def add(self, acc: _F64, fb: _F64) -> None: ...
    @property
    def samples(self) -> int: ...
    def estimate(self, method: str = "spde") -> Identification: ...
    def matrices(self) -> tuple[_F64, _F64, _F64]: ...

class FrfResult:
    @property
    def frequencies_hz(self) -> _F64: ...
    @property
    def h(self) -> _C128:
        """(n_freq, n_out, n_in) complex H1 estimate."""
    @property
    def coherence(self) -> _F64: ...

def frf(u: _F64, y: _F64, rate_hz: float, nperseg: int = 1024) -> FrfResult:
    """H1 FRF, Welch/Hann/50 % overlap; u: N x n_in, y: N x n_out, rate_hz in Hz."""

def lti_norm(a: _F64, b: _F64, c: _F64, d: _F64) -> dict[str, object]:
    """{'hinf', 'peak_frequency_hz', 'h2', 'stable'} of a continuous-time system."""

def version() -> str: ...

def simulate(
    hexapod: Hexapod,
    fm: _F64,
    rate_hz: float,
    plant: str = "nonlinear",
    seed: int = 1,
    truth: bool = False,
) -> dict[str, Any]:
    """Run a plant ("nonlinear" rigid body, or "linear" joint-space model, Chen 2001 eq. 1.10)
    on N x 6 motor forces fm (N) at rate_hz (Hz) through the UW measurement chain (seeded
    sensor noise, 16-bit converters), as `flexhex simulate`. Returns {"t": (N,) s, "fm":
    (N, 6) N applied, "fb": (N, 6) N base forces, "acc": (N, 6) m/s^2 strut-axis
    accelerations, "saturation": clip counts}; with truth=True also the noise-free
    "truth_fb", "truth_acc", "truth_extension" (m). GIL released."""

def _decouple_doc(
    hexapod: Hexapod,
    method: str,
    problem: str = "dirty",
    about: Optional[Sequence[float]] = None,
    band_hz: Tuple[float, float] = (30.0, 100.0),
    svd_freq_hz: float = 60.0,
) -> dict[str, Any]: ...
def _calibrate(
    hexapod: Optional[Hexapod] = None,
    seed: int = 1,
    plant: str = "nonlinear",
    samples: int = 262144,
    nperseg: int = 8192,
    data: Optional[Union[str, PathLike[str]]] = None,
    rate_hz: Optional[float] = None,
) -> tuple[dict[str, Any], str]: ...
def _calibrate_sweep(
    hexapod: Optional[Hexapod] = None,
    seed: int = 1,
    plant: str = "nonlinear",
    experiments: int = 2,
    samples: Optional[int] = None,
    nperseg: Optional[int] = None,
    validation_samples: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
) -> dict[str, Any]: ...
def _reproduce(
    name: str, options: dict[str, Any], shard: Optional[Tuple[int, int]] = None
) -> dict[str, Any]: ...
def merge(shards: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Merge the partials of reproduce(..., shard=(k, n)) (or the CLI's partial-K-of-N.json,
    parsed) into the single run's document, bit for bit. DataError names a missing,
    duplicate or mismatched shard."""
