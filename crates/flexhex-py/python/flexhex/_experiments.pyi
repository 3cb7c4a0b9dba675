"""Type stubs of flexhex._experiments (units in the docstrings of the module)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, overload

import numpy as np

from ._flexhex import Hexapod

class Decoupling:
    """f_m = T_u u, y = T_y (measured) (Chen 2001 Sec. 2.1-2.3) and coupling metrics."""

    method: str
    problem: str
    input_transform: np.ndarray
    output_transform: np.ndarray
    separation_db: np.ndarray
    rga_number: float
    band_hz: Tuple[float, float]
    warnings: List[str]
    doc: Dict[str, Any]

def decouple(
    hexapod: Hexapod,
    method: str,
    problem: str = "dirty",
    about: Optional[Sequence[float]] = None,
    band_hz: Tuple[float, float] = (30.0, 100.0),
    svd_freq_hz: float = 60.0,
) -> Decoupling: ...

class Calibration:
    """summary = summary.json of `flexhex calibrate`; html = report.html (SVGs inline)."""

    summary: Dict[str, Any]
    html: str
    @property
    def separation_db(self) -> Dict[str, float]: ...
    @property
    def mp_identified(self) -> np.ndarray: ...
    def _repr_html_(self) -> str: ...

@overload
def calibrate(
    hexapod: Optional[Hexapod] = None,
    seed: int = 1,
    *,
    plant: str = "nonlinear",
    samples: int = 262144,
    nperseg: int = 8192,
    data: Optional[Union[str, PathLike[str]]] = None,
    rate_hz: Optional[float] = None,
) -> Calibration: ...
@overload
def calibrate(
    hexapod: Optional[Hexapod] = None,
    seed: int = 1,
    *,
    experiments: int,
    plant: str = "nonlinear",
    samples: Optional[int] = None,
    nperseg: Optional[int] = None,
    validation_samples: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
) -> Dict[str, Any]: ...
TARGETS: Tuple[str, ...]

def reproduce(
    name: str, shard: Optional[Tuple[int, int]] = None, **options: Any
) -> Any: ...  # a dict; chen2001-sec5-3: the list of its rows, as the CLI's JSON
