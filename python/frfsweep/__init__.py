"""frfsweep from Python: quarter-car sweeps, their run directories, and Welch FRFs.

Every computation is the Rust library's, called through the ``frfsweep._native`` extension
(the GIL released while it integrates):

- :func:`run` runs a sweep file (a path or TOML text) as ``frfsweep run`` does and returns a
  :class:`Result` (``r["gain_tire_force"]``, ``r.axes``, ``r.manifest``, ``r.to_xarray()``);
- :func:`load` reads a finished run directory into the same :class:`Result`;
- :func:`estimate` gives H1, H2 and coherence of arrays with scipy's parameter names and defaults;
- :func:`analytic` gives the analytic FRF of a car (a sweep file, TOML text or a dict).

Errors of the library are raised as :class:`FrfsweepError` with the command line's message.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import FrfsweepError

__all__ = [
    "run",
    "load",
    "estimate",
    "analytic",
    "default_sweep",
    "Result",
    "Axis",
    "Estimate",
    "Analytic",
    "FrfsweepError",
]
__version__ = _native.__version__


def default_sweep() -> str:
    """The embedded default sweep file (what ``frfsweep default`` prints), as TOML text."""
    return _native.default_sweep()


@dataclass(frozen=True)
class Axis:
    """One axis of a run's grid.

    ``name`` is the array dimension (the parameter with ``.`` as ``_``, e.g.
    ``excitation_frequency``, as in ``axis_excitation_frequency.npy``), ``parameter``
    the dotted sweep-file key (``excitation.frequency``), ``values`` its values and ``unit`` its
    SI unit (``"1"`` when dimensionless, ``None`` when the crate does not know it).
    """

    name: str
    parameter: str
    values: np.ndarray
    unit: Optional[str]
    dim: int
    kind: str


class Result(Mapping):
    """A finished run: a mapping from array name (the ``.npy`` file name without ``.npy``, e.g.
    ``"gain_tire_force"``) to NumPy array, with the run's axes, manifest and units.

    ``path`` is the run directory (``None`` for a run into a temporary directory, whose arrays are
    held in memory).
    """

    def __init__(self, path: Optional[Path], manifest: dict, arrays: dict):
        self.path = path
        self.manifest = manifest
        self._arrays = arrays
        self._units = {a["name"]: a.get("unit") for a in manifest.get("arrays", [])}
        self._dims = {a["name"]: a.get("dims") for a in manifest.get("arrays", [])}
        self.axes = [
            Axis(
                name=re.sub(r"[^A-Za-z0-9_-]", "_", a["parameter"]),
                parameter=a["parameter"],
                values=np.asarray(a["values"], dtype=np.float64),
                unit=a.get("unit"),
                dim=a.get("dim", i),
                kind=a.get("kind", "grid"),
            )
            for i, a in enumerate(manifest.get("axes", []))
        ]

    def __getitem__(self, name: str) -> np.ndarray:
        key = name[:-4] if name.endswith(".npy") else name
        try:
            return self._arrays[key]
        except KeyError:
            raise KeyError(
                f"{name!r}: no such array in this run (there are {len(self._arrays)}: "
                f"{', '.join(sorted(self._arrays)[:8])}, ...)"
            ) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    def __repr__(self) -> str:
        where = self.path if self.path is not None else "in memory"
        shape = self.manifest.get("shape")
        return f"<frfsweep.Result {self.manifest.get('name')!r}: {len(self)} arrays, grid {shape}, {where}>"

    def unit(self, name: str) -> Optional[str]:
        """The SI unit of array ``name`` (from the manifest's ``arrays``)."""
        return self._units.get(name[:-4] if name.endswith(".npy") else name)

    def dims(self, name: str) -> Optional[list]:
        """The dimension names of array ``name`` (from the manifest's ``arrays``)."""
        return self._dims.get(name[:-4] if name.endswith(".npy") else name)

    @property
    def responses(self) -> list:
        """The reported responses: dicts of ``name``, ``unit`` and ``frf_unit``."""
        return list(self.manifest.get("responses", []))

    def axis_dim(self, axis: "Axis") -> str:
        """The dimension name an axis's values lie along: its own name for a grid axis, the
        shared ``sample`` dimension for sampled axes (Latin hypercube, random, list), as the
        manifest gives for the axis's ``axis_*`` array."""
        dims = self.dims(f"axis_{axis.name}")
        if dims is not None and len(dims) == 1:
            return dims[0]
        return axis.name if axis.kind == "grid" else "sample"

    def to_xarray(self):
        """An ``xarray.Dataset``: every array with named dims (the axes' names, ``sample`` for
        sampled axes, ``frequency``, ``line``, ``bin``), coordinates for every axis (a sampled
        axis is a coordinate along ``sample``, one per parameter), ``frequency`` (Hz, the Welch
        or stepped-sine frequencies) and ``line_frequency`` (Hz, the multisine's excited lines),
        and ``units`` in each variable's attrs. Needs xarray."""
        try:
            import xarray as xr
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Result.to_xarray() needs xarray: pip install xarray") from e
        coords: dict = {}
        for a in self.axes:
            dim = self.axis_dim(a)
            attrs = {"units": a.unit or "", "parameter": a.parameter, "kind": a.kind}
            coords[a.name] = xr.Variable(dim, a.values, attrs=attrs)
        if "frf_frequency" in self._arrays:
            coords["frequency"] = xr.Variable(
                "frequency", self._arrays["frf_frequency"], attrs={"units": "Hz"}
            )
        if "bla_frequency" in self._arrays:
            coords["line_frequency"] = xr.Variable(
                "line", self._arrays["bla_frequency"], attrs={"units": "Hz"}
            )
        data_vars = {}
        for name, arr in self._arrays.items():
            if name.startswith("axis_") or name in ("frf_frequency", "bla_frequency"):
                continue
            dims = self.dims(name)
            if dims is None or len(dims) != arr.ndim:
                dims = [f"{name}_dim_{i}" for i in range(arr.ndim)]
            data_vars[name] = xr.Variable(dims, arr, attrs={"units": self.unit(name) or ""})
        return xr.Dataset(
            data_vars,
            coords=coords,
            attrs={"name": self.manifest.get("name", ""), "spec_hash": self.manifest.get("spec_hash", "")},
        )

    @property
    def is_grid(self) -> bool:
        """True when every axis has its own dimension (no sampled axes)."""
        return all(a.kind == "grid" for a in self.axes)


def load(run_dir: Union[str, os.PathLike]) -> Result:
    """Reads a finished run directory (its ``manifest.json`` and every ``.npy`` it lists)."""
    path = Path(run_dir)
    m = path / "manifest.json"
    try:
        manifest = json.loads(m.read_text())
    except FileNotFoundError:
        raise FrfsweepError(
            f"{m}: no manifest: {path} is not a finished run directory (a run writes its "
            "manifest last)"
        ) from None
    if manifest.get("status") != "complete":
        raise FrfsweepError(
            f"{m}: status is {manifest.get('status')!r}, not 'complete' (a shard is joined "
            "with `frfsweep merge`)"
        )
    arrays = {}
    for f in manifest.get("files", []):
        if f.endswith(".npy"):
            arrays[f[:-4]] = np.load(path / f)
    if not arrays and any(f.endswith(".mat") for f in manifest.get("files", [])):
        mat = next(f for f in manifest["files"] if f.endswith(".mat"))
        try:
            from scipy.io import loadmat
        except ImportError as e:  # pragma: no cover
            raise ImportError(f"{path / mat}: reading a run written only as .mat needs scipy") from e
        d = loadmat(path / mat, squeeze_me=False)
        for a in manifest.get("arrays", []):
            key = a["name"]
            if key in d:
                v = d[key]
                shape = a.get("shape")
                arrays[key] = v.reshape(shape) if shape is not None else v
    return Result(path, manifest, arrays)


def _source(path_or_toml: Union[str, os.PathLike, dict]) -> tuple:
    """(source, is_text) for the extension: a path, TOML text, or a dict written as TOML."""
    if isinstance(path_or_toml, dict):
        return _native.toml_from_json(json.dumps(path_or_toml)), True
    if isinstance(path_or_toml, os.PathLike):
        return os.fspath(path_or_toml), False
    s = str(path_or_toml)
    if "\n" in s or ("=" in s and not os.path.exists(s)):
        return s, True
    return s, False


def _sets(set: Optional[Union[Mapping, Sequence[str]]]) -> list:
    """``--set KEY=VALUE`` strings from a dict (values written as TOML) or a list of strings."""
    if set is None:
        return []
    if isinstance(set, Mapping):
        out = []
        for k, v in set.items():
            if isinstance(v, bool):
                v = "true" if v else "false"
            elif isinstance(v, str):
                v = json.dumps(v)
            elif isinstance(v, (list, tuple)):
                v = json.dumps(list(v))
            out.append(f"{k}={v}")
        return out
    return [str(s) for s in set]


def _progress_callback(progress, quiet: bool, name: str):
    """The callable the extension calls as ``cb(done, total)``: the user's, else a tqdm bar when
    tqdm is installed and the run is not quiet, else none. Returns (callback, close)."""
    if progress is not None and progress is not True:
        return progress, lambda: None
    if quiet and progress is not True:
        return None, lambda: None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None, lambda: None
    bar = {}

    def cb(done: int, total: int) -> None:
        if "bar" not in bar:
            bar["bar"] = tqdm(total=total, initial=done, desc=name, unit="variant")
        b = bar["bar"]
        b.update(done - b.n)

    def close() -> None:
        if "bar" in bar:
            bar["bar"].close()

    return cb, close


def run(
    path_or_toml: Union[str, os.PathLike, dict],
    out: Optional[Union[str, os.PathLike]] = None,
    engine: str = "auto",
    set: Optional[Union[Mapping, Sequence[str]]] = None,
    quiet: bool = True,
    *,
    progress: Optional[Union[Callable[[int, int], Any], bool]] = None,
    batch_size: Optional[int] = None,
    resume: bool = False,
    overwrite: bool = False,
    allow_large: bool = False,
) -> Result:
    """Runs a sweep exactly as ``frfsweep run FILE --out OUT --engine ENGINE [--set K=V]...``.

    ``path_or_toml``: a sweep file's path, TOML text, or a dict of the same tables. ``out``: the
    run directory (the CLI's, file for file); ``None`` runs into a temporary directory that is
    removed after its arrays are read into memory (``Result.path`` is then ``None``).
    ``engine``: ``auto``, ``cpu``, ``cpu-reference`` or ``gpu``. ``set``: overrides of sweep-file
    keys, ``{"excitation.amplitude": 0.02}`` or ``["excitation.amplitude=0.02"]``.
    ``progress``: a callable ``f(done, total)`` (variants, called after each batch), ``True`` for a
    tqdm bar, or ``None`` (a tqdm bar when ``quiet`` is false and tqdm is installed).

    Ctrl-C (``KeyboardInterrupt``) abandons the batch in flight at the engine's next progress
    point, as the CLI's second Ctrl-C does: finished batches are kept, the partial batch is never
    written, and ``resume=True`` continues. A library error is
    raised as :class:`FrfsweepError` with the CLI's message.
    """
    source, is_text = _source(path_or_toml)
    name = "frfsweep" if is_text else Path(source).stem
    cb, close = _progress_callback(progress, quiet, name)
    tmp = None
    if out is None:
        tmp = tempfile.TemporaryDirectory(prefix="frfsweep-run-")
        target = Path(tmp.name) / "run"
    else:
        target = Path(out)
    try:
        _native.run(
            source,
            is_text,
            os.fspath(target),
            engine=engine,
            sets=_sets(set),
            quiet=quiet,
            batch_size=batch_size,
            resume=resume,
            overwrite=overwrite,
            allow_large=allow_large,
            progress=cb,
        )
    finally:
        close()
    if tmp is None:
        return load(target)
    try:
        r = load(target)
        return Result(None, r.manifest, {k: np.array(v) for k, v in r._arrays.items()})
    finally:
        tmp.cleanup()


@dataclass
class Estimate:
    """H1, H2 and coherence of each output against the input.

    ``frequency`` [f] (Hz); ``h1``, ``h2`` complex and ``coherence`` (1): shaped [f] for one output,
    [f, outputs] for several (output units per input unit). ``options``: the resolved Welch
    options (window, symmetry, nperseg, noverlap, nfft, detrend, n_segments, fs).
    """

    frequency: np.ndarray
    h1: np.ndarray
    h2: np.ndarray
    coherence: np.ndarray
    options: dict


def estimate(
    x,
    y,
    fs: float = 1.0,
    window: str = "hann",
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    nfft: Optional[int] = None,
    detrend: Union[str, bool] = "constant",
    *,
    symmetric: bool = False,
    preset: Optional[str] = None,
) -> Estimate:
    """H1 = Pxy/Pxx, H2 = Pyy/conj(Pxy) and the coherence of ``y`` against ``x``, with scipy's
    ``csd``/``welch``/``coherence`` names and defaults: ``fs`` (Hz) 1, ``window`` ``"hann"``
    (periodic, as scipy's; ``symmetric=True`` for MATLAB's), ``nperseg`` 256 (the signal's length
    when shorter), ``noverlap`` ``nperseg // 2``, ``nfft`` ``nperseg``, ``detrend``
    ``"constant"`` (``"linear"``, or ``False``/``"none"``), one-sided density, mean average.

    ``x``: [samples]; ``y``: [samples] or [samples, outputs]. ``preset="tfestimate"`` takes
    MATLAB's defaults (give ``nperseg`` etc. to override them).
    """
    x = np.ascontiguousarray(np.asarray(x, dtype=np.float64))
    if x.ndim != 1:
        raise ValueError(f"x: must be one column of samples, got shape {x.shape}")
    y = np.asarray(y, dtype=np.float64)
    single = y.ndim == 1
    if single:
        y = y[:, None]
    if y.ndim != 2:
        raise ValueError(f"y: must be [samples] or [samples, outputs], got shape {y.shape}")
    if detrend is False or detrend is None:
        detrend = "none"
    if detrend is True:
        raise ValueError("detrend: give 'constant', 'linear' or False")
    if not isinstance(window, str):
        raise ValueError("window: give a name (hann, hamming, boxcar, flattop)")
    if nperseg is None and preset is None:
        nperseg = min(256, x.shape[0])
    f, h1, h2, coh, opts = _native.estimate(
        x,
        np.ascontiguousarray(y),
        float(fs),
        nperseg,
        noverlap=noverlap,
        nfft=nfft,
        window=window,
        symmetric=symmetric,
        detrend=str(detrend),
        preset=preset,
    )
    h1, h2, coh = h1.T, h2.T, coh.T
    if single:
        h1, h2, coh = h1[:, 0], h2[:, 0], coh[:, 0]
    return Estimate(f, h1, h2, coh, opts)


@dataclass
class Analytic:
    """The analytic FRF of a car: ``frequency`` (Hz), ``frf`` {response: complex array} with
    ``units`` {response: unit}, ``exact`` (False when linearised about static equilibrium),
    ``model`` (the linear parameters, SI), ``natural_frequencies_hz`` and ``damping_ratios``
    (body, wheel hop)."""

    frequency: np.ndarray
    frf: dict
    units: dict
    exact: bool
    model: dict
    natural_frequencies_hz: tuple
    damping_ratios: tuple

    def __getitem__(self, response: str) -> np.ndarray:
        return self.frf[response]


def analytic(
    car: Union[str, os.PathLike, dict, None] = None,
    frequencies=None,
    *,
    fmin: float = 0.1,
    fmax: float = 50.0,
    points: int = 500,
    set: Optional[Union[Mapping, Sequence[str]]] = None,
) -> Analytic:
    """The analytic FRF of a quarter car, as ``frfsweep analytic`` computes it (exact when the
    model is linear, linearised about static equilibrium otherwise).

    ``car``: a sweep file's path or TOML text, or a dict of sections (``vehicle``, ``spring``,
    ``damper``, ``tire``, ...) that replace the default sweep's; ``None`` is the default sweep.
    ``frequencies`` (Hz) default to ``points`` log-spaced from ``fmin`` to ``fmax``.
    """
    if car is None or isinstance(car, dict):
        source, is_text = _native.car_sweep(json.dumps(car or {})), True
    else:
        source, is_text = _source(car)
    if frequencies is None:
        if not (0 < fmin < fmax and points >= 2):
            raise ValueError(
                f"fmin {fmin}, fmax {fmax}, points {points}: need 0 < fmin < fmax and points >= 2"
            )
        frequencies = np.geomspace(fmin, fmax, points)
    d = _native.analytic(
        source, is_text, [float(f) for f in np.asarray(frequencies).ravel()], sets=_sets(set)
    )
    return Analytic(
        frequency=d["frequency"],
        frf=dict(d["frf"]),
        units=dict(d["units"]),
        exact=d["exact"],
        model=json.loads(d["model"]),
        natural_frequencies_hz=tuple(d["natural_frequencies_hz"]),
        damping_ratios=tuple(d["damping_ratios"]),
    )
