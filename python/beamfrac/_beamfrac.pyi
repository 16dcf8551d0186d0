"""Type stubs of the compiled module (python/src); the public API is in the Python modules."""

from collections.abc import Callable
from typing import Any

import numpy as np

__version__: str
DEFAULT_RESAMPLES: int
DEFAULT_SEED: int
DEFAULT_CORRECTION_MIN_L: int

class RunRecord:
    def summary_json(self) -> str: ...
def campaign_survey(
    file: str,
    out: str,
    shard: tuple[int, int] = (0, 1),
    min_size: int | None = None,
    max_size: int | None = None,
) -> list[dict[str, Any]]: ...
    def thresholds_json(self) -> str: ...
    def thresholds(self) -> dict[str, np.ndarray]: ...
    def events(self) -> dict[str, Any]: ...
    def __len__(self) -> int: ...
    def save(self, dir: str, force: bool = False) -> None: ...

def run(words: list[str], progress: Callable[[int, float], Any] | None = None) -> RunRecord: ...
def load(dir: str) -> RunRecord: ...
def roughness_json(heights: np.ndarray, words: list[str]) -> str: ...
def scaling_json(
    widths: list[tuple[int, list[float]]],
    disorder: float,
    min_l: int,
    max_l: int,
    resamples: int,
    seed: int,
    correction_min_l: int,
) -> str: ...
def campaign_samples(dir: str) -> dict[str, Any]: ...
def campaign_run(
    file: str,
    out: str,
    threads: int | None = None,
    shard: tuple[int, int] = (0, 1),
    min_size: int | None = None,
    max_size: int | None = None,
    progress: Callable[[dict[str, Any]], Any] | None = None,
) -> dict[str, Any]: ...
def campaign_status(
    file: str,
    out: str,
    shard: tuple[int, int] = (0, 1),
    min_size: int | None = None,
    max_size: int | None = None,
) -> str: ...
