"""Many sequences and streams at once: a local process pool, or a Ray cluster.

Two shapes of work (docs/scaling.md has the design at 1,000 cameras):

* **Recorded sequences** (``pedtrack track SPLIT --workers N`` or ``--ray [ADDRESS]``):
  :func:`map_ordered` runs one function per sequence on a ``concurrent.futures`` process pool or
  as Ray tasks and yields the results **in input order**. The workers only compute (each sequence
  is tracked from its files by the same code as the serial run, and every tracker is
  deterministic); the caller writes every result file itself, atomically, in the same order as
  the serial run. So the files are byte-identical to the serial run's, and a failure raises the
  same error for the first failing sequence (earlier files are already written, later ones are
  not started or are discarded).
* **Live streams**: :class:`StreamActor` is one Ray actor per camera holding that stream's
  :class:`pedtrack_cpp.Tracker`; ``actor.step.remote(boxes, scores, ...)`` returns the frame's
  result as a plain dict of NumPy arrays. Ray runs an actor's calls one at a time in submission
  order, so a stream's results are those of a local Tracker fed the same frames.

Ray is optional (``pip install 'pedtrack-cpp[distributed]'``); it is imported only here, only when
asked for. A local Ray is started (and shut down afterwards) when no address is given.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")
R = TypeVar("R")

__all__ = ["map_ordered", "ray_session", "StreamActor", "frame_result_dict", "config_items",
           "config_from_items", "LOCAL_RAY"]

#: ``--ray`` given without an address: start a local Ray for this run.
LOCAL_RAY = ""


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as e:  # pragma: no cover - ray is installed by setup for the tests
        raise ImportError("--ray needs Ray: pip install 'pedtrack-cpp[distributed]'") from e
    return ray


@contextmanager
def ray_session(address: str | None, num_cpus: int | None = None) -> Iterator[Any]:
    """Connects to the Ray cluster at ``address`` (``"auto"``, ``"ray://host:10001"``, ...) or,
    for an empty or None address, starts a local Ray with ``num_cpus`` CPUs (None: all). Yields
    the ``ray`` module; shuts down only what it started or connected to. A Ray that is already
    initialised in this process is used as it is and left running."""
    ray = _import_ray()
    if ray.is_initialized():
        yield ray
        return
    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
    if address:
        ray.init(address=address, **kwargs)
    else:
        ray.init(num_cpus=num_cpus, **kwargs)
    try:
        yield ray
    finally:
        ray.shutdown()


def map_ordered(fn: Callable[[T], R], items: Iterable[T], *, workers: int | None = None,
                ray_address: str | None = None, ray_num_cpus: int | None = None) -> Iterator[R]:
    """``fn(item)`` for every item, yielded in input order.

    ``workers`` > 1: on a local process pool of that many processes (started with
    ``forkserver``, so a parent with threads or Torch is safe to fork from; the server imports
    pedtrack once and forks the workers from it). ``ray_address`` not
    None: as Ray tasks on the cluster at that address, or on a local Ray when it is
    :data:`LOCAL_RAY` (``""``). Otherwise serially in this process. ``fn`` and the items must be
    picklable for the pool and Ray (a module-level function). The first exception raised by
    ``fn``, in input order, is raised here."""
    items = list(items)
    if ray_address is not None:
        if workers not in (None, 0, 1):
            raise ValueError("--workers and --ray are alternatives: give one of them")
        yield from _map_ray(fn, items, ray_address, ray_num_cpus)
        return
    if workers is not None and workers < 1:
        raise ValueError(f"--workers must be at least 1, got {workers}")
    if not workers or workers == 1 or len(items) <= 1:
        for item in items:
            yield fn(item)
        return
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["pedtrack_cpp.cli"])  # imported once, in the server
    n = min(workers, len(items))
    with concurrent.futures.ProcessPoolExecutor(max_workers=n, mp_context=context) as pool:
        futures = [pool.submit(fn, item) for item in items]
        try:
            for future in futures:
                yield future.result()
        finally:
            for future in futures:
                future.cancel()


def _map_ray(fn: Callable[[T], R], items: list[T], address: str, num_cpus: int | None
             ) -> Iterator[R]:
    with ray_session(address, num_cpus) as ray:
        remote = ray.remote(num_cpus=1)(_apply)
        refs = [remote.remote(fn, item) for item in items]
        try:
            for ref in refs:
                yield ray.get(ref)
        finally:
            for ref in refs:
                ray.cancel(ref, force=False)


def config_items(config: Any) -> list[tuple[str, Any]]:
    """A TrackerConfig as (key, value) pairs over ``config_keys()`` (enums by name): a picklable
    form (the bound TrackerConfig is not) that :func:`config_from_items` turns back into an
    equal config (floats exactly)."""
    from ._core import config_keys

    items = []
    for key in config_keys():
        value = config.get(key)
        items.append((key, value.name if hasattr(value, "name") else value))
    return items


def config_from_items(items: list[tuple[str, Any]]) -> Any:
    from ._core import TrackerConfig

    config = TrackerConfig()
    for key, value in items:
        config.set(key, value)
    config.validate()
    return config


def _apply(fn: Callable[[T], R], item: T) -> R:
    return fn(item)


def frame_result_dict(result: Any) -> dict[str, Any]:
    """A FrameResult as a plain dict of its fields (NumPy arrays and numbers): what crosses a
    process or the network."""
    return {name: getattr(result, name) for name in (
        "frame", "timestamp", "ids", "boxes", "velocities", "existence", "hits", "misses",
        "confirmed", "detection", "births", "deaths", "cluster_sizes", "approximated_clusters",
        "hypothesis_nodes", "used_detections")}


class StreamActor:
    """One live stream: holds its Tracker and steps it frame by frame. Use it as a Ray actor,
    ``StreamActor.start(config)`` (``ray.remote(StreamActor).remote(config)``), or locally as it
    is."""

    def __init__(self, config: Any = None) -> None:
        from ._core import Tracker, TrackerConfig

        if isinstance(config, list):
            config = config_from_items(config)
        self._tracker = Tracker(config if config is not None else TrackerConfig())

    @classmethod
    def start(cls, config: Any = None, **options: Any) -> Any:
        """A Ray actor handle of a new stream (Ray must be initialised; ``options`` go to
        ``ray.remote``, e.g. ``num_cpus=0.25``). The config travels as config_items()."""
        ray = _import_ray()
        items = config_items(config) if config is not None else None
        return ray.remote(**({"num_cpus": 1} | options))(cls).remote(items)

    def step(self, boxes: np.ndarray, scores: np.ndarray, embeddings: np.ndarray | None = None,
             positions: np.ndarray | None = None, timestamp: float | None = None,
             camera_motion: np.ndarray | None = None) -> dict[str, Any]:
        """``Tracker.apply_camera_motion`` (when given) and ``Tracker.step``; returns
        :func:`frame_result_dict` of the FrameResult."""
        if camera_motion is not None:
            self._tracker.apply_camera_motion(camera_motion)
        result = self._tracker.step(boxes, scores, embeddings=embeddings, positions=positions,
                                    timestamp=timestamp)
        return frame_result_dict(result)

    def frame(self) -> int:
        return int(self._tracker.frame)

    def reset(self) -> None:
        self._tracker.reset()


def default_workers() -> int:
    """The CPUs this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1
