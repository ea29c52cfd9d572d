"""Type stubs of mdlsim._native, the Rust half of mdlsim (crates/py/src/lib.rs).

Use the facade (``import mdlsim``): it gives these arrays their public orientation (row 0 at the
top) and dtypes. Here every band is (height, width) uint8 in storage order, row 0 at y = origin.
"""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Band = npt.NDArray[np.uint8]

class InputError(ValueError):
    """Bad input: the message names the key (or argument) and the value."""

class Scenario:
    @staticmethod
    def from_toml(text: str) -> Scenario: ...
    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> Scenario: ...
    @staticmethod
    def preset(name: str) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @seed.setter
    def seed(self, value: int) -> None: ...
    @property
    def tdt(self) -> str: ...
    @property
    def robot_count(self) -> int: ...
    def set(self, key: str, value: Any) -> None: ...
    def to_toml(self) -> str: ...
    def copy(self) -> Scenario: ...
    def run(self, programs: Optional[Dict[int, Callable[[Dict[str, Any]], Any]]] = None) -> MissionResult: ...
    def __eq__(self, other: object) -> bool: ...

class RobotResult:
    raw_occupancy: _Band
    raw_known: _Band
    corrected_occupancy: _Band
    corrected_known: _Band
    global_occupancy: _Band
    global_known: _Band
    coverage: _Band
    summary_json: str
    def statements_json(self) -> str: ...
    def fixes_json(self) -> str: ...
    def log_columns(self) -> Dict[str, Any]: ...
    def path_columns(self) -> Dict[str, np.ndarray]: ...
    def true_locations(self) -> np.ndarray: ...
    def repaint(self, tdt: str) -> Tuple[_Band, _Band, str]: ...

class MissionResult:
    truth: _Band
    robots: List[RobotResult]
    grid: Tuple[int, int, float, float, float]
    summary_json: str
    name: str
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(name: str, text: str) -> MissionResult: ...

__version__: str

def presets() -> List[str]: ...
def tdt_names() -> List[str]: ...
def toml_text(value: Dict[str, Any]) -> str: ...
def sweep_plan(
    grid_text: Optional[str],
    grid_name: str,
    grid_dir: Optional[str],
    seeds: Optional[int],
    set: Sequence[Tuple[str, Any]],
) -> Tuple[int, int, int]: ...
def sweep_jobs(
    grid_text: Optional[str],
    grid_name: str,
    grid_dir: Optional[str],
    seeds: Optional[int],
    set: Sequence[Tuple[str, Any]],
    start: int,
    end: int,
    threads: int,
    progress: Optional[Callable[[int, int], None]] = None,
    maps: Optional[str] = None,
) -> str: ...
def sweep_finish(
    grid_text: Optional[str],
    grid_name: str,
    grid_dir: Optional[str],
    seeds: Optional[int],
    set: Sequence[Tuple[str, Any]],
    chunks: Sequence[Tuple[int, int, str]],
    out: Optional[str],
    partial: bool = False,
) -> Tuple[List[Dict[str, Any]], Optional[str]]: ...

class Stepper:
    def __init__(
        self, scenario: Scenario, driven: List[int], slice: float, maps: bool = False
    ) -> None: ...
    def first(self) -> Tuple[bool, List[Dict[str, Any]], List[Tuple[_Band, _Band, _Band, _Band]]]: ...
    def step(
        self, actions: List[Any]
    ) -> Tuple[bool, List[Dict[str, Any]], List[Tuple[_Band, _Band, _Band, _Band]]]: ...
    def result(self) -> Optional[MissionResult]: ...
    @property
    def grid(self) -> Tuple[int, int, float, float, float]: ...

def command_names() -> List[str]: ...
