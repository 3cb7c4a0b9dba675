"""Result classes of the experiment functions (pure Python over ``flexhex._flexhex``).

Each function calls the library's experiment layer through the compiled module and returns
the same document the CLI writes as JSON, wrapped where arrays help. Results are plain
Python objects (dataclasses of dicts and ndarrays), so they pickle for multiprocessing and
Dask.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _flexhex


@dataclass(eq=False)
class Decoupling:
    """A static decoupler ``f_m = T_u u``, ``y = T_y (measured)`` and its coupling metrics.

    ``input_transform`` (T_u, 6 x 6; 6 x 2 for pointing) and ``output_transform`` (T_y, 6 x 6;
    2 x 2 for pointing) are unit-free for the modal methods and in the units the method gives
    (Chen 2001 Sec. 2.1-2.3); ``separation_db`` (per channel, dB, mean over ``band_hz``) is
    ``20 log10(|G_ii| / max_{j != i} |G_ji|)`` of the decoupled plant, ``rga_number`` its mean
    RGA number (0 = decoupled). ``doc`` is the document of ``flexhex decouple --json``.
    """

    method: str
    problem: str
    input_transform: np.ndarray
    output_transform: np.ndarray
    separation_db: np.ndarray
    rga_number: float
    band_hz: Tuple[float, float]
    warnings: List[str]
    doc: Dict[str, Any] = field(repr=False)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Decoupling) and self.doc == other.doc


def decouple(hexapod, method: str, problem: str = "dirty", about: Optional[Sequence[float]] = None,
             band_hz: Tuple[float, float] = (30.0, 100.0), svd_freq_hz: float = 60.0) -> Decoupling:
    """Decouple the hexapod's dynamics (``flexhex decouple``).

    ``method``: ``jacobian-transpose`` / ``jacobian-inverse`` (Chen 2001 Sec. 2.1),
    ``similarity`` (V of the eigenproblem of (Mp, K), Sec. 2.2), ``congruence`` (C with
    C^T Mp C = I), ``svd`` (SVD of the plant at ``svd_freq_hz`` Hz), ``pointing`` /
    ``pointing-jacobian`` (Sec. 2.3, eqs. 2.31-2.32; problem ``pointing``). ``problem``:
    ``dirty`` (base forces f_b), ``quiet`` (payload motion p_s) or ``pointing``. ``about``: a
    point of {P} (m) for the Jacobian of the J-based methods (default: the centre of mass).
    Raises ``ConfigError`` for an unknown name, ``NumericalError`` for a violated precondition.
    """
    doc = _flexhex._decouple_doc(hexapod, method, problem, None if about is None else list(about),
                                 tuple(band_hz), svd_freq_hz)
    return Decoupling(
        method=doc["method"],
        problem=doc["problem"],
        input_transform=np.array(doc["input_transform"], dtype=float),
        output_transform=np.array(doc["output_transform"], dtype=float),
        separation_db=np.array(doc["separation_db"], dtype=float),
        rga_number=doc["rga_number"],
        band_hz=tuple(doc["band_hz"]),
        warnings=list(doc["warnings"]),
        doc=doc,
    )


@dataclass(eq=False)
class Calibration:
    """The result of :func:`calibrate`.

    ``summary`` is the ``summary.json`` document of ``flexhex calibrate`` (identified and
    design Mp in kg, decoupler transforms, separations in dB, RGA numbers, saturation
    counts); ``separation_db`` maps each decoupler (``jacobian_transpose``,
    ``design_similarity``, ``identified_similarity``) to its channel separation (dB, mean over
    ``summary["band_hz"]``); ``html`` is ``report.html`` with its SVG figures inline, shown by
    Jupyter through ``_repr_html_``.
    """

    summary: Dict[str, Any]
    html: str = field(repr=False)

    @property
    def separation_db(self) -> Dict[str, float]:
        return dict(self.summary["separation_db"])

    @property
    def mp_identified(self) -> np.ndarray:
        """The SPDE estimate of Mp (6 x 6, kg; Chen 2001 eq. 3.11)."""
        return np.array(self.summary["mp_identified"], dtype=float)

    def _repr_html_(self) -> str:
        return self.html

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Calibration) and self.summary == other.summary and self.html == other.html


def calibrate(hexapod=None, seed: int = 1, **options):
    """The calibration pipeline (``flexhex calibrate``): excite -> measure -> identify Mp
    (SPDE, Chen 2001 eq. 3.11) -> decouple (J^T, design V, identified V; Chen & McInroy
    Figs. 2-4) -> validate.

    ``hexapod``: the design (default: the ``uw`` preset). ``seed``: the true plant's variances,
    the excitations and the sensor noise. ``options``: ``plant`` (``"nonlinear"`` or
    ``"linear"``), ``samples`` (identification samples at 5 kHz, default 262,144),
    ``nperseg`` (Welch segment of the validation FRFs, default 8192), or ``data`` (a dataset
    path: calibrate from a measurement) with ``rate_hz`` (Hz) if the file lacks it.

    With ``experiments=N`` (``flexhex calibrate --experiments N``): a Monte Carlo of N
    simulated calibrations, experiment i seeded from ``experiment_rng(seed, i)``; returns the
    ``sweep.json`` dict (distribution of the separation per decoupler, dB, and of the relative
    Mp error: mean, std, min, max, p5..p95; each experiment's figures). Options then:
    ``plant``, ``samples``, ``nperseg``, ``validation_samples`` (default: the CLI's for the
    hexapod), and ``shard=(k, n)`` (1-based k) to run only that shard and return its partial
    for :func:`flexhex.merge`.
    """
    if "experiments" in options:
        known = {"plant", "samples", "nperseg", "validation_samples", "experiments", "shard"}
        unknown = set(options) - known
        if unknown:
            raise _flexhex.ConfigError(
                f"calibrate: unknown sweep option(s) {sorted(unknown)}; known: {sorted(known)}")
        shard = options.pop("shard", None)
        return _flexhex._calibrate_sweep(hexapod, seed, shard=None if shard is None else tuple(shard), **options)
    known = {"plant", "samples", "nperseg", "data", "rate_hz"}
    unknown = set(options) - known
    if unknown:
        raise _flexhex.ConfigError(f"calibrate: unknown option(s) {sorted(unknown)}; known: {sorted(known)}")
    summary, html = _flexhex._calibrate(hexapod, seed, **options)
    return Calibration(summary=summary, html=html)


#: Every target of :func:`reproduce` (those of ``flexhex reproduce list``).
TARGETS = (
    "chen2002-decoupling", "chen2001-pointing", "yang2016-modes", "yang2016-fig8", "yang2016-gains",
    "yang2016-table4", "chen2001-sec5-3", "chen2001-fig3.3", "chen2001-fig3.2", "chen2001-ch4", "isolation",
)


def reproduce(name: str, shard: Optional[Tuple[int, int]] = None, **options) -> Dict[str, Any]:
    """Re-run a figure or table of the papers (``flexhex reproduce NAME --json``) and return its
    JSON document as a dict.

    Targets: every one of ``flexhex reproduce list`` (:data:`TARGETS`): ``chen2001-fig3.2``
    (LS vs SPDE on the uw Mp, Chen 2001 Fig. 3.2), ``chen2001-fig3.3`` (the 2 x 2 example,
    Fig. 3.3), ``chen2002-decoupling`` (Chen & McInroy Figs. 2-4), ``chen2001-pointing``
    (Figs. 2.4-2.5), ``chen2001-ch4`` (Theorems 4.1-4.3), ``chen2001-sec5-3`` (eqs.
    5.74-5.79), ``isolation``, ``yang2016-modes`` (Yang 2016 Fig. 6), ``yang2016-fig8``
    (Sec. 5), ``yang2016-gains`` (Sec. 6.3), ``yang2016-table4`` (Table 4). The dict equals
    the CLI's ``--json`` document (the same flexhex-io serialiser; only wall-clock entries of
    ``yang2016-fig8`` differ between runs). ``options``: for the Monte Carlo targets ``seed``
    and the library's options (e.g. ``experiments``); ``seed`` for ``chen2002-decoupling``,
    ``chen2001-pointing``, ``chen2001-ch4`` and ``isolation``; none for the deterministic others.
    ``shard=(k, n)`` (1-based k) runs only shard k of n of a Monte Carlo target and returns
    its partial; :func:`merge` of all n partials equals the single run exactly.
    """
    return _flexhex._reproduce(name, options, None if shard is None else tuple(shard))
