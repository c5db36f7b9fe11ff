"""Output paths checked before any work starts, and figure paths made explicit.

A run that computes for minutes and then cannot write its result has wasted the minutes, and a
record written over the log it was made from cannot be made again. So every command (and
``flight.mission.Mission`` for Python users) passes the paths it will write, and the paths it
reads, to ``check_outputs`` first. It refuses, with ``InputError`` (exit 2) naming the option:

* a file output whose folder does not exist, is not a folder or is not writable, that is itself
  a folder or another non-regular file, or sits on a disk with less than ``MIN_FREE_BYTES``;
* a folder output that exists as something other than a folder, or whose nearest existing
  ancestor is not a writable folder (missing folders below it are created by the run, and a
  file output may go into such a folder);
* two outputs that resolve to the same file, or an output that resolves to an input.

What cannot be known before (a disk that fills up during the run) surfaces as ``OSError`` at
the write; the CLI turns that into one line and exit 1.

Tested in ``tests/test_outputs.py`` against real folders: missing, read-only (a read-only bind
is not available to root, so a file standing where the folder should be), existing
directories, same-path pairs and symlinks to an input.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from .errors import InputError

MIN_FREE_BYTES = 1 << 20
"""Below this much free space on the output's disk a run is refused before it starts."""

FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def _free_bytes(folder: Path) -> int | None:
    try:
        return shutil.disk_usage(folder).free
    except OSError:
        return None


def _check_file(option: str, path: Path, made_folders=()) -> None:
    shown = f"{option} = '{path}'"
    if path.is_dir():
        raise InputError(f"{shown} is a folder: give a file name")
    if path.exists() and not path.is_file():
        raise InputError(f"{shown} exists and is not a regular file")
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError(f"{shown} exists and is not writable")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.exists() and _key(parent) in made_folders:
        return  # inside an output folder the run creates (checked as a folder)
    if not parent.exists():
        raise InputError(f"{shown}: its folder '{parent}' does not exist")
    if not parent.is_dir():
        raise InputError(f"{shown}: '{parent}' is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{shown}: the folder '{parent}' is not writable")
    _check_space(shown, parent)


def _check_space(shown: str, folder: Path) -> None:
    free = _free_bytes(folder)
    if free is not None and free < MIN_FREE_BYTES:
        raise InputError(f"{shown}: only {free} bytes free on its disk (at least {MIN_FREE_BYTES} needed)")


def _check_folder(option: str, path: Path) -> None:
    shown = f"{option} = '{path}'"
    if path.exists():
        if not path.is_dir():
            raise InputError(f"{shown} exists and is not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise InputError(f"{shown} is not writable")
        _check_space(shown, path)
        return
    ancestor = path.absolute().parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(f"{shown}: '{ancestor}' is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise InputError(f"{shown}: cannot create it, '{ancestor}' is not writable")
    _check_space(shown, ancestor)


def _key(path: Path) -> str:
    return os.path.normcase(str(path.resolve()))


def check_outputs(files=None, *, folders=None, inputs=None) -> None:
    """Refuse bad output paths before any work (``InputError`` naming the option).

    ``files``/``folders``/``inputs``: {option name as the user typed it (e.g. ``"--rrd"``):
    path or None}; None entries are skipped. ``files`` may also hold files a command writes
    inside its output folder (e.g. ``{"--out (flight.npz)": out / "flight.npz"}``), so that an
    explicit output colliding with them is caught.
    """
    seen: dict[str, str] = {}
    for option, p in (inputs or {}).items():
        if p is not None:
            seen[_key(Path(p))] = f"the input {option}"
    made = set()
    for option, p in (folders or {}).items():
        if p is not None:
            _check_folder(option, Path(p))
            made.add(_key(Path(p)))
    for option, p in (files or {}).items():
        if p is None:
            continue
        path = Path(p)
        if not str(p):
            raise InputError(f"{option} = '': give a file name")
        _check_file(option, path, made)
        k = _key(path)
        if k in seen:
            raise InputError(f"{option} = '{p}' is the same file as {seen[k]}: give another name")
        seen[k] = option


def figure_path(option: str, path) -> Path:
    """The file a figure option writes: ``path`` as given, with ``.png`` added when it has no
    figure suffix (matplotlib would add it silently, and the run would report the wrong name)."""
    p = Path(path)
    if p.suffix.lower() not in FIGURE_SUFFIXES:
        p = p.with_name(p.name + ".png")
    return p
