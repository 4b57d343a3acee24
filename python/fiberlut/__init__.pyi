from dataclasses import dataclass
from os import PathLike
from typing import Dict, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike]
_F = Union[float, npt.NDArray[np.float32], Sequence[float]]

__version__: str
LOBES: Tuple[str, ...]

class LoadError(ValueError):
    """A file that is not a valid fiberlut table or export."""

@dataclass(frozen=True)
class Lod:
    keep: Optional[Tuple[str, ...]] = ...
    blur: float = ...

@dataclass
class EvalResult:
    lobes: Dict[str, npt.NDArray[np.float32]]
    isotropic: npt.NDArray[np.float32]
    total: npt.NDArray[np.float32]

@dataclass
class AlbedoResult:
    lobes: Dict[str, npt.NDArray[np.float32]]
    isotropic: npt.NDArray[np.float32]
    total: npt.NDArray[np.float32]

@dataclass
class SampleResult:
    theta_o: npt.NDArray[np.float32]
    phi: npt.NDArray[np.float32]
    pdf: npt.NDArray[np.float32]
    value: npt.NDArray[np.float32]
    weight: npt.NDArray[np.float32]
    lobe: npt.NDArray[np.int8]

@dataclass
class WorldSampleResult:
    wo: npt.NDArray[np.float32]
    pdf: npt.NDArray[np.float32]
    value: npt.NDArray[np.float32]
    weight: npt.NDArray[np.float32]
    lobe: npt.NDArray[np.int8]

class Material:
    index: int
    name: str
    model: str
    representation: str
    lobes: Tuple[str, ...]
    table_bytes: int
    axes: Dict[str, Tuple[float, float, int]]
    params: Dict[str, object]
    meta: dict
    def eval(self, theta_i: _F, theta_o: _F, phi: _F, *, lobes: Optional[Sequence[str]] = ..., lod: Optional[Lod] = ..., params: Optional[Mapping[str, float]] = ...) -> EvalResult:
        """S(θi → θo, φ) (1/sr) per lobe and in total."""
    def pdf(self, theta_i: _F, theta_o: _F, phi: _F, *, lod: Optional[Lod] = ..., params: Optional[Mapping[str, float]] = ...) -> npt.NDArray[np.float32]:
        """The density per steradian with which `sample` draws (θo, φ)."""
    def albedo(self, theta_i: _F, *, lobes: Optional[Sequence[str]] = ..., lod: Optional[Lod] = ..., params: Optional[Mapping[str, float]] = ...) -> AlbedoResult:
        """Directional albedo ∫ S dωo at θi."""
    def sample(self, theta_i: _F, u: _F, *, lod: Optional[Lod] = ..., params: Optional[Mapping[str, float]] = ...) -> SampleResult:
        """Draw (θo, φ) with density ∝ the mean channel of S; u has shape (..., 3)."""
    def eval_world(self, u: _F, wi: _F, wo: _F, *, lobes: Optional[Sequence[str]] = ..., lod: Optional[Lod] = ..., params: Optional[Mapping[str, float]] = ...) -> EvalResult: ...
    def pdf_world(self, u: _F, wi: _F, wo: _F, *, lod: Optional[Lod] = ..., params: Optional[Mapping[str, float]] = ...) -> npt.NDArray[np.float32]: ...
    def sample_world(self, u: _F, wi: _F, rnd: _F, *, lod: Optional[Lod] = ..., params: Optional[Mapping[str, float]] = ...) -> WorldSampleResult: ...

class Table:
    path: str
    metadata: dict
    materials: Tuple[Material, ...]
    def __init__(self, path: _Path, widen: bool = ...) -> None:
        """Map and validate a .flut file (OSError, LoadError); widen: also make the f32
        block copy of every lobe-form material (faster, bit-identical results)."""
    @property
    def file_len(self) -> int: ...
    @property
    def widened_bytes(self) -> int: ...
    def material_names(self) -> Tuple[str, ...]: ...
    def material(self, name: Optional[str] = ...) -> Material: ...
    def __getitem__(self, name: str) -> Material: ...
    def __iter__(self) -> Iterator[Material]: ...
    def __len__(self) -> int: ...

def open(path: _Path, widen: bool = ...) -> Table: ...
def model_names() -> Tuple[str, ...]: ...
def resolve_params(**params: object) -> dict: ...
def model_eval(model: str, theta_i: _F, theta_o: _F, phi: _F, *, h: Optional[float] = ..., **params: object) -> EvalResult:
    """S per lobe and total of an analytic model (f64 inside, float32 out)."""
def bake(manifest: _Path, out: Optional[_Path] = ..., *, progress: bool = ...) -> dict:
    """Bake a manifest as `fiberlut bake`; returns its JSON report."""

@dataclass
class McResult:
    theta_i: float
    paths: int
    albedo: npt.NDArray[np.float64]
    albedo_stderr: npt.NDArray[np.float64]
    lost: npt.NDArray[np.float64]
    lost_stderr: npt.NDArray[np.float64]
    lost_by_cause: npt.NDArray[np.float64]
    hist: npt.NDArray[np.float64]
    hist_stderr: npt.NDArray[np.float64]
    phi_weight: npt.NDArray[np.float64]
    phi_weight_stderr: npt.NDArray[np.float64]
    phi_mean_sin: npt.NDArray[np.float64]
    phi_mean_sin2: npt.NDArray[np.float64]
    sin_theta_edges: npt.NDArray[np.float64]
    phi_edges: npt.NDArray[np.float64]

def mc(theta_i: float, *, paths: int, seed: int = ..., bins_theta_o: int = ..., bins_phi: int = ..., projection: str = ..., scattering: str = ..., **params: object) -> McResult:
    """The Monte Carlo ground truth at θi (radians)."""

@dataclass
class ExrPart:
    name: str
    width: int
    height: int
    channels: Dict[str, npt.NDArray[np.float32]]

@dataclass
class ExrFile:
    parts: Tuple[ExrPart, ...]
    metadata: dict
    def part(self, name: str) -> ExrPart: ...

def read_exr(path: _Path) -> ExrFile: ...
