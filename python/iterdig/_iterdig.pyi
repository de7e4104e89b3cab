"""Type stubs of the Rust extension module (crates/iterdig-py). Units: SI (m, rad, s);
valve commands normalised to [-1, 1]; joint arrays are (N, 3) float64 (boom, stick,
bucket); tip arrays (N, 2) float64 (x, z in m)."""

from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from ._controller import Controller

_Path = Union[str, PathLike[str]]
_Joints = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

class SimulationError(RuntimeError):
    """A simulation failed: the plant diverged or learning produced a non-finite command."""

class Machine:
    """Machine configuration (arm, hydraulics, feedback C, encoders, integrator, path)
    and its inverse model F."""

    @staticmethod
    def builtin() -> Machine: ...
    @staticmethod
    def from_toml(path: _Path) -> Machine: ...
    @property
    def source(self) -> str: ...
    @property
    def dt(self) -> float:
        """Control period, s."""
    @property
    def rate_hz(self) -> float:
        """Control rate, Hz."""
    def inverse(self, q: _Joints, qd: _Joints, qdd: _Joints, dt: Optional[float] = None) -> _F64:
        """F along a motion (rad, rad/s, rad/s²) -> (N, 3) valve commands."""
    def inverse_measured(
        self, q: _Joints, diff_half_width: int = 20, diff_order: int = 3, dt: Optional[float] = None
    ) -> _F64:
        """F·y of measured angles (N, 3) rad, differentiated as the DLC does."""
    def lifted_inverse(
        self, q: _Joints, diff_half_width: int = 20, diff_order: int = 3, dt: Optional[float] = None, eps: float = 1e-7
    ) -> _F64:
        """(3N, 3N) joint-major: the derivative of inverse_measured(q) with respect to q."""
    def disturbance(
        self,
        q_meas: _Joints,
        u_sent: _Joints,
        diff_half_width: int = 20,
        diff_order: int = 3,
        dt: Optional[float] = None,
    ) -> _F64:
        """(11): u_sent − F·y, (N, 3) normalised."""

class Dataset:
    """Disturbances u_dist of one cut, one (N, 3) array per pass, at ``rate_hz``
    (the file's ``# sample_rate_hz`` line, 100 Hz without it)."""

    @staticmethod
    def read(path: _Path) -> Dataset: ...
    @staticmethod
    def read_dir(path: _Path) -> list[Dataset]: ...
    @staticmethod
    def from_arrays(name: str, passes: Sequence[_Joints], rate_hz: float = 100.0) -> Dataset: ...
    def write(self, path: _Path) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def rate_hz(self) -> float:
        """Hz."""
    @property
    def dt(self) -> float:
        """s."""
    @property
    def samples(self) -> list[int]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, k: int) -> _F64: ...

class PassResult:
    """One simulated pass."""

    @property
    def k(self) -> int: ...
    @property
    def pass_number(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def q_meas(self) -> _F64:
        """(N, 3) rad, encoder readings."""
    @property
    def q(self) -> _F64:
        """(N, 3) rad, true angles."""
    @property
    def u_sent(self) -> _F64:
        """(N, 3) normalised, commands sent (without the disturbance)."""
    @property
    def tip(self) -> _F64:
        """(N, 2) m, bucket tip x, z."""
    @property
    def rms_m(self) -> float:
        """Time-aligned RMS tip error, m."""
    @property
    def path_rms_m(self) -> float:
        """RMS distance of the tip to the reference path, m."""

class PassRecord:
    """Handed to Controller.end_pass."""

    @property
    def pass_number(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def q_meas(self) -> _F64: ...
    @property
    def u_sent(self) -> _F64: ...

class ReplaySession:
    """Pass-level replay of one dataset for your own learning law."""

    def __init__(self, dataset: Dataset, machine: Optional[Machine] = None, repeat: int = 4) -> None: ...
    @property
    def reference(self) -> _F64:
        """(N, 3) rad, q_r."""
    @property
    def reference_tip(self) -> _F64:
        """(N, 2) m."""
    @property
    def dt(self) -> float: ...
    @property
    def passes(self) -> int: ...
    @property
    def recorded_passes(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def u0(self) -> _F64:
        """(N, 3) F·r (12)."""
    @property
    def noise_seed(self) -> int: ...
    @property
    def name(self) -> str: ...
    def with_noise_seed(self, seed: int) -> ReplaySession: ...
    def run_pass(self, k: int, u: _Joints) -> PassResult: ...
    def run_passes(self, jobs: Sequence[tuple[int, _Joints]]) -> list[PassResult]: ...
    def lifted_plant(self, k: int, u: _Joints, eps: float = 1e-6) -> _F64:
        """(3N, 3N) joint-major: d(encoder readings) = T @ du, ideal encoders."""
    def lifted_loop(self, k: int, u: _Joints, eps: float = 1e-6) -> tuple[_F64, _F64, _F64]:
        """(T, S, q): T, the same for the commands sent, the pass's ideal readings."""

class ReplayResult:
    """Per-pass results of one controller in a replay."""

    @property
    def controller(self) -> str: ...
    @property
    def rms_m(self) -> npt.NDArray[np.float64]:
        """Time-aligned RMS tip error per pass, m."""
    @property
    def path_rms_m(self) -> npt.NDArray[np.float64]:
        """RMS distance to the path per pass, m."""
    @property
    def tips(self) -> list[_F64]:
        """(N, 2) m per pass."""

_Settings = Union[None, _Path, Mapping[str, Any]]

def replay(
    dataset: Union[Dataset, _Path],
    controllers: Union[None, str, Sequence[Union[str, Controller]]] = None,
    repeat: int = 4,
    machine: Optional[Machine] = None,
    settings: _Settings = None,
) -> dict[str, ReplayResult]:
    """The replay benchmark (§IV-B); equal to `iterdig replay --json`."""

def table1(
    data: _Path, repeat: int = 4, machine: Optional[Machine] = None, settings: _Settings = None
) -> list[dict[str, Any]]:
    """Table I; the `cuts` list of `iterdig table1 --json`."""

def convergence(
    dataset: Union[Dataset, _Path],
    controllers: Optional[Sequence[str]] = None,
    repeat: int = 4,
    machine: Optional[Machine] = None,
    settings: _Settings = None,
) -> dict[str, Any]:
    """Each learning law's ρ on the lifted loop; equal to `iterdig convergence --json`."""

def builtin_settings() -> dict[str, Any]:
    """configs/controllers.toml as a dict."""

def _rust_pass_seconds(session: ReplaySession, k: int, u: _Joints, repeats: int) -> list[float]: ...
def _run_many(jobs: Sequence[tuple[ReplaySession, int, _Joints]]) -> list[PassResult]: ...
def _sweep_spec(
    sites: int,
    soils: list[str],
    controllers: str,
    passes: int,
    repeat: int,
    mismatch: list[str],
    seed: int,
    sustain_tolerance: float,
    config: Optional[_Path],
    model_config: Optional[_Path],
    settings: Optional[Union[_Path, Mapping[str, Any]]],
) -> str: ...
def _sweep_sites(spec: str, sites: list[int]) -> list[dict[str, Any]]: ...
