"""The walk's set-up cached on disk, keyed by its inputs, so that a warm run skips it.

:func:`~sagittal.sim.walk_setup.walk_parts` spends seconds on the desired motion, its nominal
torques (the inverse plant along it) and the gain schedule (the time-varying single supports'
Riccati recursions) before the loop's first step; none of it depends on the settings the loop
alone reads (:data:`LOOP_ONLY`: the cycles, the noise and its seed, the push, ...). So the
set-up is pickled into a cache folder under a key that hashes every other
:class:`~sagittal.sim.walk_setup.WalkConfig` field, the package's own files (its code and
data: any change to them makes a new key) and, for a gait folder, that folder's files; a run with
the same key loads it (tens of milliseconds). A file that cannot be read is made again; one that
cannot be written is not cached (the cache never makes a run fail).

A caller that changes nothing it is given (the compiled walk: ``shared=True``) takes the set-up
kept loaded in this process instead, while its file is the one loaded (the same modification
time, size and inode): a study's walks of the same set-up read and unpickle it once per worker.
:data:`KEEP_LOADED` set-ups are kept so (the newest used). Values computed from a set-up's
objects are kept as long as those objects live (:func:`derived`).

The folder is ``$SAGITTAL_SETUP_CACHE``, or ``$XDG_CACHE_HOME/sagittal/walk_setup`` (default
``~/.cache/...``); ``SAGITTAL_SETUP_CACHE=off`` turns the cache off. It keeps the newest
:data:`KEEP` set-ups (each some tens of MB). Only files this user's runs wrote belong there: a
pickle runs code when it is read.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import pickle
import weakref
from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from sagittal.files import write_atomic

if TYPE_CHECKING:
    from sagittal.sim.walk_setup import WalkConfig

__all__ = ["KEEP", "KEEP_LOADED", "LOOP_ONLY", "cache_folder", "cached_setup", "derived", "setup_key"]

#: The WalkConfig fields only the loop reads (WalkConfig.scenario, the engine, the monitored bound):
#: not in the key.
LOOP_ONLY = ("cycles", "seed", "noise_deg", "noise_deg_s", "push_time_s", "push_N_s", "on_contact_violation",
             "engine", "mu_rad_s")
#: Set-ups kept in the folder (the newest).
KEEP = 8
#: Set-ups kept loaded in a process for the callers that share them (the newest used).
KEEP_LOADED = 2
_PACKAGE = Path(__file__).resolve().parent.parent

T = TypeVar("T")
#: The loaded set-ups, by file: (the file's stamp when read, the set-up); the newest used last.
_loaded: OrderedDict[Path, tuple[tuple[int, int, int], Any]] = OrderedDict()
#: :func:`derived`'s values: (make, the objects' ids) → (weak references to the objects, the value).
_derived: dict[tuple[int, ...], tuple[tuple[weakref.ref[Any], ...], Any]] = {}


def cache_folder() -> Path | None:
    """The cache folder (module docstring), or None when the cache is off."""
    chosen = os.environ.get("SAGITTAL_SETUP_CACHE", "")
    if chosen.lower() in ("off", "0", "no", "false"):
        return None
    if chosen:
        return Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "sagittal" / "walk_setup"


def _files_stamp(root: Path) -> str:
    """sha256 of the files under ``root`` (paths and contents), numba's and Python's caches left out."""
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


@functools.cache
def _package_stamp() -> str:
    """:func:`_files_stamp` of the sagittal package (read once per process)."""
    return _files_stamp(_PACKAGE)


def setup_key(config: WalkConfig) -> str:
    """The cache key of ``config``'s set-up (module docstring)."""
    # The fields as they are (every one a str, int, float or bool: asdict's deep copy is the same dict).
    settings = {f.name: getattr(config, f.name) for f in dataclasses.fields(config)
                if f.name not in LOOP_ONLY}
    folder = Path(config.gait)
    gait = _files_stamp(folder) if config.gait not in ("winter", "synthesized", "heel_strike") \
        and folder.is_dir() else ""
    text = json.dumps([settings, _package_stamp(), gait], sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def cached_setup(config: WalkConfig, make: Callable[[], T], shared: bool = False) -> T:
    """``make()``'s set-up for ``config``, from the cache when it holds it (then not made), else
    made and stored.

    Parameters
    ----------
    config : WalkConfig
    make : callable
        ``() → set-up``, called when the cache does not hold it.
    shared : bool
        The caller changes nothing it is given (no object, no array): then the set-up this
        process loaded from the same file before is returned, the same objects (module docstring).
        False (default): objects of the caller's own.
    """
    folder = cache_folder()
    if folder is None:
        return make()
    path = folder / f"{setup_key(config)}.pickle"
    try:
        loaded: T = _load(path, shared)
        return loaded
    except FileNotFoundError:
        pass
    except Exception:  # a truncated or foreign file: made again below
        _loaded.pop(path, None)
        path.unlink(missing_ok=True)
    made = make()
    try:
        write_atomic(path, pickle.dumps(made, protocol=pickle.HIGHEST_PROTOCOL))
        _prune(folder)
    except (OSError, pickle.PicklingError):  # no room, no permission: the run goes on uncached
        pass
    return made


def _load(path: Path, shared: bool) -> Any:
    """The set-up in ``path``: when ``shared``, the one kept loaded from it while the file is the
    one it was read from (its stamp: modification time, size, inode), else read and, when
    ``shared``, kept (:data:`KEEP_LOADED`)."""
    with path.open("rb") as file:
        status = os.fstat(file.fileno())  # the stamp of the file read, not of a later one in its place
        stamp = (status.st_mtime_ns, status.st_size, status.st_ino)
        kept = _loaded.get(path) if shared else None
        if kept is not None and kept[0] == stamp:
            _loaded.move_to_end(path)
            return kept[1]
        loaded = pickle.loads(file.read())
    if shared:
        _loaded[path] = (stamp, loaded)
        _loaded.move_to_end(path)
        while len(_loaded) > KEEP_LOADED:
            _loaded.popitem(last=False)
    return loaded


def derived(make: Callable[..., T], *objects: Any) -> T:
    """``make(*objects)``, made once while these objects live: a later call with the same
    ``make`` and the same objects (by identity) returns the value made then.

    For values that are functions of objects nothing changes once made (a shared set-up's,
    :func:`cached_setup`). ``make`` is a function that lives as long as the process (a module's);
    the value must not hold the objects themselves (it would keep them alive). An entry goes
    when any of its objects does.
    """
    key = (id(make), *(id(o) for o in objects))
    kept = _derived.get(key)
    if kept is not None and all(ref() is o for ref, o in zip(kept[0], objects, strict=True)):
        return kept[1]
    value = make(*objects)
    _derived[key] = (tuple(weakref.ref(o) for o in objects), value)
    for o in objects:
        weakref.finalize(o, _derived.pop, key, None)
    return value


def _prune(folder: Path) -> None:
    """Keep the newest :data:`KEEP` set-ups."""
    kept = sorted(folder.glob("*.pickle"), key=lambda p: p.stat().st_mtime, reverse=True)
    for old in kept[KEEP:]:
        old.unlink(missing_ok=True)
