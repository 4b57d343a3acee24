"""fiberlut: precomputed fiber (hair) scattering tables from Python.

* :class:`Table` opens a ``.flut`` file (memory-mapped); its :class:`Material` objects
  evaluate, sample and integrate the table on numpy arrays (float32 in and out, any shapes
  that broadcast, vectorized natively with the GIL released).
* :func:`model_eval` evaluates the analytic models, :func:`bake` bakes a manifest,
  :func:`mc` runs the Monte Carlo ground truth, :func:`read_exr` opens an EXR export.
* :mod:`fiberlut.mitsuba` is a Mitsuba 3 BSDF plugin.

Angles are radians (θ in [−π/2, π/2] measured from the fiber's normal plane, positive toward
the tip; φ = φo − φi), except where a parameter is given as on the command line (``alpha``
in degrees). Conventions: docs/conventions.md; the API: docs/python.md.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _native
from ._arrays import F32, addr, as_f32, broadcast, ref

__all__ = [
    "LOBES",
    "AlbedoResult",
    "EvalResult",
    "ExrFile",
    "ExrPart",
    "LoadError",
    "Lod",
    "Material",
    "McResult",
    "SampleResult",
    "Table",
    "WorldSampleResult",
    "bake",
    "mc",
    "model_eval",
    "model_names",
    "open",
    "read_exr",
    "resolve_params",
]

__version__ = _native.__version__

#: Lobe names in index order (the ``lobe`` codes of :class:`SampleResult`).
LOBES: Tuple[str, ...] = ("r", "tt", "trt", "res")

LoadError = _native.LoadError
LoadError.__module__ = "fiberlut"


@dataclass(frozen=True)
class Lod:
    """Level of detail: the lobes evaluated and sampled as stored (the others' albedo folds
    into an isotropic residual), and an extra longitudinal width ``blur`` (radians)."""

    keep: Optional[Tuple[str, ...]] = None
    blur: float = 0.0


@dataclass
class EvalResult:
    """S (1/sr) per lobe, the isotropic LOD residual and the total; each ``shape + (3,)``."""

    lobes: Dict[str, np.ndarray]
    isotropic: np.ndarray
    total: np.ndarray


@dataclass
class AlbedoResult:
    """Directional albedo per lobe, of the dropped lobes (isotropic) and in total."""

    lobes: Dict[str, np.ndarray]
    isotropic: np.ndarray
    total: np.ndarray


@dataclass
class SampleResult:
    """Importance samples. ``lobe``: int8 index into :data:`LOBES`, −1 for the isotropic
    residual, −2 where no sample exists (zero albedo; every other field is then 0)."""

    theta_o: np.ndarray
    phi: np.ndarray
    pdf: np.ndarray
    value: np.ndarray
    weight: np.ndarray
    lobe: np.ndarray


@dataclass
class WorldSampleResult:
    """World-space samples: unit ``wo`` (``shape + (3,)``) and as :class:`SampleResult`."""

    wo: np.ndarray
    pdf: np.ndarray
    value: np.ndarray
    weight: np.ndarray
    lobe: np.ndarray


def _split3(lobes_out, iso, total, shape, names):
    lobes_out = lobes_out.reshape(shape + (4, 3))
    return (
        {n: lobes_out[..., LOBES.index(n), :] for n in names},
        iso.reshape(shape + (3,)),
        total.reshape(shape + (3,)),
    )


class Material:
    """One material of a :class:`Table`. Obtain it with ``table[name]`` or
    ``table.materials``."""

    def __init__(self, table: "Table", index: int, meta: dict):
        self._table = table
        self._native = table._native
        self.index = index
        self.meta = meta
        self.name: str = meta["name"]
        self.model: str = meta["model"]
        self.representation: str = str(meta["representation"]).lower()
        names, nbytes = self._native.material_lobes(index)
        #: Stored lobes, in index order.
        self.lobes: Tuple[str, ...] = tuple(names)
        self.table_bytes: int = nbytes
        #: Parameter axes: name -> (lo, hi, nodes) (alpha in radians, as stored).
        self.axes: Dict[str, Tuple[float, float, int]] = {
            a["name"]: (a["lo"], a["hi"], a["nodes"])
            for a in meta["axes"]
            if str(a["role"]).lower() == "param"
        }
        self.params: Dict[str, object] = {
            p["name"]: (p["values"][0] if len(p["values"]) == 1 else list(p["values"]))
            for p in meta["params"]
        }

    def __repr__(self):
        return (
            f"<fiberlut.Material {self.name!r} model={self.model} "
            f"{self.representation} lobes={','.join(self.lobes)}>"
        )

    def _sel(self, params, lod):
        lod = lod if lod is not None else Lod()
        if not isinstance(lod, Lod):
            raise ValueError(f"lod: expected a fiberlut.Lod, got {type(lod).__name__}")
        p = [(str(k), float(v)) for k, v in (params or {}).items()]
        keep = None if lod.keep is None else [str(x) for x in lod.keep]
        return (self.name, p, keep, float(lod.blur))

    def _names(self, lobes):
        if lobes is None:
            return self.lobes
        out = tuple(lobes)
        for n in out:
            if n not in LOBES:
                raise ValueError(f"unknown lobe '{n}': expected one of r, tt, trt, res")
        return out

    def eval(
        self,
        theta_i,
        theta_o,
        phi,
        *,
        lobes: Optional[Sequence[str]] = None,
        lod: Optional[Lod] = None,
        params: Optional[Mapping[str, float]] = None,
    ) -> EvalResult:
        """S(θi → θo, φ) (1/sr) per lobe and in total. ``lobes``: which per-lobe arrays to
        return (default: the stored lobes). ``params``: values of the material's parameter
        axes, as ``fiberlut eval --param`` takes them (alpha in degrees)."""
        sel = self._sel(params, lod)
        names = self._names(lobes)
        arrs = [as_f32(n, x) for n, x in (("theta_i", theta_i), ("theta_o", theta_o), ("phi", phi))]
        shape, (ti, to, ph) = broadcast(("theta_i", "theta_o", "phi"), arrs)
        n = ti.size
        lo, iso, tot = np.empty(12 * n, F32), np.empty(3 * n, F32), np.empty(3 * n, F32)
        self._native.eval(sel, n, ref(ti), ref(to), ref(ph), (addr(lo), addr(iso), addr(tot)))
        return EvalResult(*_split3(lo, iso, tot, shape, names))

    def pdf(self, theta_i, theta_o, phi, *, lod: Optional[Lod] = None, params=None) -> np.ndarray:
        """The density per steradian with which :meth:`sample` draws (θo, φ)."""
        sel = self._sel(params, lod)
        arrs = [as_f32(n, x) for n, x in (("theta_i", theta_i), ("theta_o", theta_o), ("phi", phi))]
        shape, (ti, to, ph) = broadcast(("theta_i", "theta_o", "phi"), arrs)
        out = np.empty(ti.size, F32)
        self._native.pdf(sel, ti.size, ref(ti), ref(to), ref(ph), addr(out))
        return out.reshape(shape)

    def albedo(self, theta_i, *, lobes=None, lod: Optional[Lod] = None, params=None) -> AlbedoResult:
        """Directional albedo ∫ S dωo at θi, per lobe and in total (exact for the table)."""
        sel = self._sel(params, lod)
        names = self._names(lobes)
        shape, (ti,) = broadcast(("theta_i",), [as_f32("theta_i", theta_i)])
        n = ti.size
        lo, iso, tot = np.empty(12 * n, F32), np.empty(3 * n, F32), np.empty(3 * n, F32)
        self._native.albedo(sel, n, ref(ti), (addr(lo), addr(iso), addr(tot)))
        return AlbedoResult(*_split3(lo, iso, tot, shape, names))

    def sample(self, theta_i, u, *, lod: Optional[Lod] = None, params=None) -> SampleResult:
        """Draw (θo, φ) with density ∝ the mean channel of S. ``u``: uniform numbers in
        [0, 1], shape ``(..., 3)``; θi broadcasts against ``u[..., 0]``."""
        sel = self._sel(params, lod)
        shape, (ti, uu) = broadcast(
            ("theta_i", "u"), [as_f32("theta_i", theta_i), as_f32("u", u)], vec=("u",)
        )
        n = ti.size
        to, ph, pdf = np.empty(n, F32), np.empty(n, F32), np.empty(n, F32)
        val, w = np.empty(3 * n, F32), np.empty(3 * n, F32)
        lobe = np.empty(n, np.int8)
        self._native.sample(
            sel, n, ref(ti), ref(uu), (addr(to), addr(ph), addr(pdf), addr(val), addr(w), addr(lobe))
        )
        return SampleResult(
            to.reshape(shape),
            ph.reshape(shape),
            pdf.reshape(shape),
            val.reshape(shape + (3,)),
            w.reshape(shape + (3,)),
            lobe.reshape(shape),
        )

    def _world(self, names, arrays):
        return broadcast(names, [as_f32(n, a) for n, a in zip(names, arrays)], vec=names)

    def eval_world(self, u, wi, wo, *, lobes=None, lod=None, params=None) -> EvalResult:
        """:meth:`eval` from world-space vectors (``(..., 3)``): fiber tangent ``u`` (root →
        tip) and directions ``wi``, ``wo`` pointing away from the fiber (any length > 0)."""
        sel = self._sel(params, lod)
        names = self._names(lobes)
        shape, (uu, a, b) = self._world(("u", "wi", "wo"), (u, wi, wo))
        n = uu.size // 3
        lo, iso, tot = np.empty(12 * n, F32), np.empty(3 * n, F32), np.empty(3 * n, F32)
        self._native.eval_world(sel, n, ref(uu), ref(a), ref(b), (addr(lo), addr(iso), addr(tot)))
        return EvalResult(*_split3(lo, iso, tot, shape, names))

    def pdf_world(self, u, wi, wo, *, lod=None, params=None) -> np.ndarray:
        """:meth:`pdf` from world-space vectors."""
        sel = self._sel(params, lod)
        shape, (uu, a, b) = self._world(("u", "wi", "wo"), (u, wi, wo))
        n = uu.size // 3
        out = np.empty(n, F32)
        self._native.pdf_world(sel, n, ref(uu), ref(a), ref(b), addr(out))
        return out.reshape(shape)

    def sample_world(self, u, wi, rnd, *, lod=None, params=None) -> WorldSampleResult:
        """:meth:`sample` from world-space vectors; ``rnd``: uniform numbers ``(..., 3)``."""
        sel = self._sel(params, lod)
        shape, (uu, a, r) = self._world(("u", "wi", "rnd"), (u, wi, rnd))
        n = uu.size // 3
        wo, pdf = np.empty(3 * n, F32), np.empty(n, F32)
        val, w = np.empty(3 * n, F32), np.empty(3 * n, F32)
        lobe = np.empty(n, np.int8)
        self._native.sample_world(
            sel, n, ref(uu), ref(a), ref(r), (addr(wo), addr(pdf), addr(val), addr(w), addr(lobe))
        )
        return WorldSampleResult(
            wo.reshape(shape + (3,)),
            pdf.reshape(shape),
            val.reshape(shape + (3,)),
            w.reshape(shape + (3,)),
            lobe.reshape(shape),
        )


class Table:
    """A ``.flut`` file, memory-mapped and validated (header, checksums, every stored value).

    Raises ``OSError`` when the file cannot be read and :class:`LoadError` when it is not a
    valid table, with the messages of ``fiberlut inspect``.

    With ``widen=True`` every lobe-form material's records are also copied into an f32
    layout made for evaluation (docs/runtime.md, "Loading"): eval, pdf and sample run faster
    and return bit-identical results, for 80 bytes per (θi node, φ node) of each material
    (:attr:`widened_bytes`)."""

    def __init__(self, path, widen: bool = False):
        self._native = _native.Table(str(path), bool(widen))
        self.path: str = str(path)
        #: The file's metadata: ``provenance`` and ``materials`` (docs/format.md).
        self.metadata: dict = json.loads(self._native.metadata_json())
        self.materials: Tuple[Material, ...] = tuple(
            Material(self, i, m) for i, m in enumerate(self.metadata["materials"])
        )

    @property
    def file_len(self) -> int:
        return self._native.file_len

    @property
    def widened_bytes(self) -> int:
        """Bytes of the f32 copies made by ``widen=True`` (0 without)."""
        return self._native.widened_bytes

    def material_names(self) -> Tuple[str, ...]:
        return tuple(m.name for m in self.materials)

    def material(self, name: Optional[str] = None) -> Material:
        """The material called ``name``; without a name, the only material (a ValueError
        names the choices when the table holds several, as ``fiberlut eval`` does)."""
        names = self.material_names()
        if name is None:
            if len(self.materials) > 1:
                raise ValueError(
                    f"the table holds several materials ({', '.join(names)}): choose one with --material"
                )
            return self.materials[0]
        for m in self.materials:
            if m.name == name:
                return m
        raise ValueError(f"no material '{name}' in the table (it holds: {', '.join(names)})")

    def __getitem__(self, name: str) -> Material:
        return self.material(name)

    def __iter__(self):
        return iter(self.materials)

    def __len__(self):
        return len(self.materials)

    def __repr__(self):
        return f"<fiberlut.Table {self.path!r} materials={list(self.material_names())}>"


def open(path, widen: bool = False) -> Table:  # noqa: A001 - mirrors io.open's role for tables
    """Open a ``.flut`` table (memory-mapped; ``widen`` as for :class:`Table`)."""
    return Table(path, widen)


_PARAM_KEYS = ("eta", "beta", "beta_m", "beta_n", "alpha", "sigma_a", "eumelanin", "pheomelanin", "color")


def _params(kw):
    for k in kw:
        if k not in _PARAM_KEYS:
            raise ValueError(f"unknown parameter '{k}': expected one of {', '.join(_PARAM_KEYS)}")
    out = {}
    for k, v in kw.items():
        if v is None:
            continue
        if k in ("sigma_a", "color"):
            v = [float(x) for x in v]
            if len(v) != 3:
                raise ValueError(f"{k}: expected three numbers r, g, b")
        else:
            v = float(v)
        out[k] = v
    return out


class _Params(dict):
    """A dict the native side reads by attribute name (pyo3's FromPyObject for structs)."""

    def __getattr__(self, k):
        return self.get(k)


def model_names() -> Tuple[str, ...]:
    """The analytic models: marschner03, deon11, chiang16, deon14."""
    return tuple(_native.model_names())


def resolve_params(**params) -> dict:
    """Resolve model parameters as the command line does (defaults filled in, absorption
    from melanin or colour); alpha in degrees."""
    return _native.resolve_params(_Params(_params(params)))


def model_eval(model: str, theta_i, theta_o, phi, *, h: Optional[float] = None, **params) -> EvalResult:
    """S per lobe and total of an analytic model (``fiberlut eval --model``), in f64 and
    returned as float32. Parameters as on the command line: ``eta``, ``beta``, ``beta_m``,
    ``beta_n``, ``alpha`` (degrees), ``sigma_a`` / ``eumelanin`` + ``pheomelanin`` /
    ``color``; ``h`` ∈ [−1, 1] selects chiang16's near field."""
    p = _Params(_params(params))
    arrs = [as_f32(n, x) for n, x in (("theta_i", theta_i), ("theta_o", theta_o), ("phi", phi))]
    shape, (ti, to, ph) = broadcast(("theta_i", "theta_o", "phi"), arrs)
    n = ti.size
    lo, tot = np.empty(12 * n, F32), np.empty(3 * n, F32)
    _native.model_eval(model, p, None if h is None else float(h), n, ref(ti), ref(to), ref(ph), (addr(lo), addr(tot)))
    lobes = lo.reshape(shape + (4, 3))
    return EvalResult({k: lobes[..., i, :] for i, k in enumerate(LOBES)}, np.zeros(shape + (3,), F32), tot.reshape(shape + (3,)))


def bake(manifest, out=None, *, progress: bool = True) -> dict:
    """Bake a scene manifest as ``fiberlut bake`` does, baking only what changed; the
    progress bar is drawn on stderr when it is a terminal. Returns the report of
    ``fiberlut bake --json``. Raises ValueError for a bad manifest, OSError for files."""
    return json.loads(_native.bake(str(manifest), None if out is None else str(out), bool(progress)))


@dataclass
class McResult:
    """Tallies of a Monte Carlo run (docs/mc.md). ``albedo``/``albedo_stderr``: (4, 3) per
    lobe (:data:`LOBES`); ``hist``: S (1/sr) per lobe and (sin θo bin, |φ| bin), shape
    (4, K, L, 3), sin θo bins from −1 up; ``phi_weight``: albedo per lobe and |φ| bin
    (4, L, 3); ``lost``: energy lost (3,), ``lost_by_cause`` (8, 3)."""

    theta_i: float
    paths: int
    albedo: np.ndarray
    albedo_stderr: np.ndarray
    lost: np.ndarray
    lost_stderr: np.ndarray
    lost_by_cause: np.ndarray
    hist: np.ndarray
    hist_stderr: np.ndarray
    phi_weight: np.ndarray
    phi_weight_stderr: np.ndarray
    phi_mean_sin: np.ndarray
    phi_mean_sin2: np.ndarray
    sin_theta_edges: np.ndarray = field(repr=False)
    phi_edges: np.ndarray = field(repr=False)


def mc(
    theta_i: float,
    *,
    paths: int,
    seed: int = 1,
    bins_theta_o: int = 64,
    bins_phi: int = 36,
    projection: str = "macro",
    scattering: str = "multiple",
    **params,
) -> McResult:
    """The Monte Carlo ground truth at θi (radians), as ``fiberlut mc``: reads ``eta``,
    ``beta``, ``alpha`` (degrees) and the absorption. ``scattering`` is ``"multiple"`` (the
    microsurface random walk, the default) or ``"single"``. Bit-identical at any thread count."""
    d = _native.mc(float(theta_i), _Params(_params(params)), int(paths), int(seed), int(bins_theta_o), int(bins_phi), str(projection), str(scattering))
    K, L = int(bins_theta_o), int(bins_phi)
    a = lambda k, *s: np.asarray(d[k], dtype=np.float64).reshape(s)  # noqa: E731
    return McResult(
        theta_i=float(theta_i),
        paths=int(paths),
        albedo=a("albedo", 4, 3),
        albedo_stderr=a("albedo_stderr", 4, 3),
        lost=a("lost", 3),
        lost_stderr=a("lost_stderr", 3),
        lost_by_cause=a("lost_by_cause", -1, 3),
        hist=a("hist", 4, K, L, 3),
        hist_stderr=a("hist_stderr", 4, K, L),
        phi_weight=a("phi_weight", 4, L, 3),
        phi_weight_stderr=a("phi_weight_stderr", 4, L),
        phi_mean_sin=a("phi_mean_sin", 4, L),
        phi_mean_sin2=a("phi_mean_sin2", 4, L),
        sin_theta_edges=np.linspace(-1.0, 1.0, K + 1),
        phi_edges=np.linspace(0.0, np.pi, L + 1),
    )


@dataclass
class ExrPart:
    """One image of an EXR export: ``channels`` maps names to float32 ``(height, width)``."""

    name: str
    width: int
    height: int
    channels: Dict[str, np.ndarray]


@dataclass
class ExrFile:
    parts: Tuple[ExrPart, ...]
    #: The fiberlut JSON metadata attribute, parsed.
    metadata: dict

    def part(self, name: str) -> ExrPart:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f"no part '{name}' (parts: {', '.join(p.name for p in self.parts)})")


def read_exr(path) -> ExrFile:
    """Open an EXR export of the baker (f16 channels returned as float32). OSError when the
    file cannot be read, :class:`LoadError` when it is not a fiberlut export."""
    meta, parts = _native.read_exr(str(path))
    out = []
    for name, w, h, chans in parts:
        out.append(
            ExrPart(name, w, h, {c: np.frombuffer(b, dtype="<f4").reshape(h, w) for c, b in chans})
        )
    return ExrFile(tuple(out), json.loads(meta))
