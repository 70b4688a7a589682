"""Safe output: a file or a run folder is either complete or absent, and nothing a user made is lost.

A run folder carries a marker file (:data:`RUN_MARKER`); only a folder with the marker, or an
empty one, is ever replaced. The checks (:func:`check_output_folder`, :func:`check_output_file`)
run before any work, so a destination that cannot be written fails in the first second, not
after a long simulation. A folder is built in a hidden sibling ``.NAME.PID-XXXX.partial`` and
moved into place when complete; what a killed run left there is removed by the next run into
the same place (a partial folder whose process is no longer alive).

A study folder (``sagittal sweep``) is the other kind: it is appended to as a study's walks
finish and resumed by the next run, never replaced, so it carries its own marker
(:data:`STUDY_MARKER`), not the run folder's; a run command refuses it, and a study is written
only into a new, an empty or a study folder (:func:`check_study_folder`, :func:`open_study_folder`).
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from sagittal.errors import OutputError

__all__ = ["RUN_MARKER", "STUDY_MARKER", "atomic_directory", "check_output_file", "check_output_folder",
           "check_study_folder", "open_study_folder", "process_alive", "write_atomic"]

#: The file that marks a folder as a sagittal run folder, which the next run may replace whole.
RUN_MARKER = ".sagittal-run"
_MARKER_TEXT = ("This folder was written by sagittal. The next run with the same output folder "
                "replaces it whole.\n")
#: The file that marks a folder as a study folder: appended to and resumed, never replaced.
STUDY_MARKER = ".sagittal-study"
_STUDY_MARKER_TEXT = ("This folder holds a sagittal study (`sagittal sweep`). A run of the study into it "
                      "resumes it: the walks already done are kept and not run again.\n")


def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists."""
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path(path.anchor or ".")


def _check_writable_parent(target: Path, shown: str) -> None:
    """The folder that will hold ``target`` exists or can be made, and can be written: probed by
    making (and removing) a folder in its nearest existing ancestor, as the write itself will."""
    parent = _nearest_existing(target.parent)
    if not parent.is_dir():
        raise OutputError(shown, f"{parent} is a file, so nothing can be written under it")
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".sagittal-probe.", dir=parent))
    except OSError as exc:
        raise OutputError(shown, f"cannot be written ({exc.strerror or exc} in {parent})") from None


def _check_not_here(target: Path, shown: str) -> None:
    """``target`` is not the current folder or one above it."""
    here = Path.cwd().resolve()
    resolved = target.resolve()
    if target.name in ("", ".", "..") or resolved == here or resolved in here.parents:
        raise OutputError(shown, "is the current folder or one above it; name a new folder, e.g. out/run")
    if target.is_symlink() and not target.exists():
        raise OutputError(shown, "is a broken symbolic link; remove it or name another folder")


def check_output_folder(path: str | os.PathLike[str]) -> Path:
    """Fail now, with one line, if ``path`` cannot become a run folder.

    Accepted: a path that does not exist yet (its parents are made), an empty folder, or a
    folder written by an earlier run (it holds :data:`RUN_MARKER`).

    Raises
    ------
    OutputError
        ``path`` is the current folder or one above it, is a file, is a folder holding files of
        someone else's (no marker), or cannot be written.
    """
    target = Path(path)
    shown = str(path)
    _check_not_here(target, shown)
    if target.exists():
        if not target.is_dir():
            raise OutputError(shown, "is a file, not a folder; name a folder for the run's output")
        if (target / STUDY_MARKER).is_file():
            raise OutputError(shown, f"is a sagittal study folder (it has a {STUDY_MARKER} file; `sagittal "
                                     "sweep` appends to it), so it is not replaced; name another folder")
        if any(target.iterdir()) and not (target / RUN_MARKER).is_file():
            raise OutputError(shown, f"exists and is not a sagittal run folder (it has no {RUN_MARKER} "
                                     "file), so it is left as it is; name a new folder, or empty this one")
    _check_writable_parent(target, shown)
    return target


def check_study_folder(path: str | os.PathLike[str]) -> Path:
    """Fail now, with one line, if ``path`` cannot hold a study.

    Accepted: a path that does not exist yet, an empty folder, or a study folder (it holds
    :data:`STUDY_MARKER`), which the study is appended to. A run folder is refused: it is
    another command's, replaced whole by its next run.

    Raises
    ------
    OutputError
        ``path`` is the current folder or one above it, is a file, is a run folder, is a folder
        holding files of someone else's (no marker), or cannot be written.
    """
    target = Path(path)
    shown = str(path)
    _check_not_here(target, shown)
    if target.exists():
        if not target.is_dir():
            raise OutputError(shown, "is a file, not a folder; name a folder for the study")
        if (target / RUN_MARKER).is_file():
            raise OutputError(shown, f"is a sagittal run folder (it has a {RUN_MARKER} file), not a study "
                                     "folder; name another folder for the study")
        if any(target.iterdir()) and not (target / STUDY_MARKER).is_file():
            raise OutputError(shown, f"exists and is not a sagittal study folder (it has no {STUDY_MARKER} "
                                     "file), so it is left as it is; name a new folder, or empty this one")
        _check_writable_parent(target / STUDY_MARKER, shown)
    else:
        _check_writable_parent(target, shown)
    return target


def open_study_folder(path: str | os.PathLike[str], first_files: Mapping[str, str | bytes]) -> Path:
    """The study folder at ``path``, made if it is not one yet.

    A new folder is built whole in a hidden sibling (:data:`STUDY_MARKER` and ``first_files``)
    and moved into place, so that a study folder always has its marker; an empty folder gets the
    marker and the files (each written atomically); an existing study folder is returned as it
    is, for the caller to append to.

    Parameters
    ----------
    path : path-like
    first_files : mapping of str to str or bytes
        File name (in the folder) → contents, written into a folder made here.

    Raises
    ------
    OutputError
        :func:`check_study_folder`.
    """
    target = check_study_folder(path)
    if (target / STUDY_MARKER).is_file():
        return target
    if target.is_dir():  # empty
        for name, data in first_files.items():
            write_atomic(target / name, data)
        write_atomic(target / STUDY_MARKER, _STUDY_MARKER_TEXT)
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_siblings(target)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}-", suffix=".partial",
                                 dir=target.parent))
    try:
        for name, data in first_files.items():
            (work / name).write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
        (work / STUDY_MARKER).write_text(_STUDY_MARKER_TEXT, encoding="utf-8")
        work.chmod(0o755)
        work.rename(target)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    return target


def check_output_file(path: str | os.PathLike[str]) -> Path:
    """Fail now, with one line, if ``path`` cannot be written as a file (an existing file is
    replaced, as asked; a folder is not turned into a file).

    Raises
    ------
    OutputError
        ``path`` is a folder, or cannot be written.
    """
    target = Path(path)
    if target.is_dir() or target.name in ("", ".", ".."):
        raise OutputError(str(path), "is a folder, not a file; name a file to write")
    _check_writable_parent(target, str(path))
    return target


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder and ``os.replace``.

    The folder is created if needed; the file gets ordinary permissions (0644), not mkstemp's 0600.

    Raises
    ------
    OutputError
        ``path`` is a folder (:func:`check_output_file`).
    """
    target = check_output_file(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this machine (a folder or lock it left is still in use)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def _remove_stale_siblings(target: Path) -> None:
    """Remove the ``.NAME.PID-….partial`` and ``.NAME.old-PID`` folders that runs into ``target``
    left when they were killed (their process is gone); a live run's are left alone."""
    pattern = re.compile(rf"\.{re.escape(target.name)}\.(?:(\d+)-[^.]*\.partial|[^.]+\.partial|old-(\d+))")
    if not target.parent.is_dir():
        return
    for sibling in target.parent.iterdir():
        match = pattern.fullmatch(sibling.name)
        if match is None or not sibling.is_dir() or sibling.is_symlink():
            continue
        pid = match.group(1) or match.group(2)
        if pid is None or not process_alive(int(pid)):
            shutil.rmtree(sibling, ignore_errors=True)


@contextmanager
def atomic_directory(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Build a run folder in a temporary sibling and move it into place only when complete.

    Yields the temporary folder to write into; it already holds :data:`RUN_MARKER`. On success
    an earlier run folder at ``path`` is replaced; on any error (an interrupt included) the
    temporary folder is removed and ``path`` is left as it was.

    Raises
    ------
    OutputError
        ``path`` is not a place a run folder may be written (:func:`check_output_folder`).
    """
    target = check_output_folder(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_siblings(target)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}-", suffix=".partial",
                                 dir=target.parent))
    try:
        (work / RUN_MARKER).write_text(_MARKER_TEXT, encoding="utf-8")
        yield work
        work.chmod(0o755)
        if target.exists():
            check_output_folder(target)  # still ours: nothing else appeared there while we worked
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            target.rename(old)
            work.rename(target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            work.rename(target)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
