"""A per-user cache of what a report needs and a rerun would compute again: the epoch
plots (:mod:`verifier.reports.plots`, whose drawing imports matplotlib) and the "every n"
column (:mod:`verifier.studies.locality`). Together they are most of a small check's start-up.

An entry is found by its *key*, the SHA-256 of everything the value depends on (the
caller lists it), and holds the SHA-256 of its value: an entry whose value does not
have that digest (a file cut short, damaged, edited) is ignored and computed again,
and so is one stored under another key. The digest guards against damage, not against
someone who can write the folder (as numba's cache does not).

The folder is ``$VERIFIER_CACHE_DIR``, else ``$XDG_CACHE_HOME/verifier``, else
``~/.cache/verifier``; it is created when an entry is first stored, and nothing but its
entries (``<kind>-<key>.json``) is written there. A folder that cannot be written means
no caching, never an error. Deleting the folder clears the cache.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from functools import lru_cache
from pathlib import Path

__all__ = ["cache_dir", "key", "load", "store", "source_digest", "tree_digest"]

FORMAT = "verifier-cache/1"


def cache_dir() -> Path | None:
    """The cache folder (read from the environment on every call), or ``None`` when there
    is no home folder to put it in. An empty variable counts as unset, as does a relative
    ``XDG_CACHE_HOME`` (the XDG base directory specification says to ignore it)."""
    own = os.environ.get("VERIFIER_CACHE_DIR")
    if own:
        return Path(own)
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg and os.path.isabs(xdg):
        return Path(xdg) / "verifier"
    try:
        return Path.home() / ".cache" / "verifier"
    except RuntimeError:  # no HOME and no password entry
        return None


def _canonical(value) -> bytes:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode("ascii")


def key(kind: str, inputs) -> str:
    """The key of a ``kind`` of value computed from ``inputs`` (JSON: dicts, lists, strings,
    numbers; two inputs have one key only if their canonical JSON is the same)."""
    return hashlib.sha256(_canonical({"kind": kind, "inputs": inputs})).hexdigest()


def _path(kind: str, digest: str) -> Path | None:
    folder = cache_dir()
    return None if folder is None else folder / f"{kind}-{digest}.json"


def load(kind: str, digest: str):
    """The value stored under ``digest`` (from :func:`key`), or ``None``: no entry, one that
    cannot be read, or one whose value is not the one stored (its digest differs)."""
    path = _path(kind, digest)
    if path is None:
        return None
    try:
        entry = json.loads(path.read_bytes())
        if (entry["format"], entry["kind"], entry["key"]) != (FORMAT, kind, digest):
            return None
        value = entry["value"]
        if hashlib.sha256(_canonical(value)).hexdigest() != entry["sha256"]:
            return None
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return value


def store(kind: str, digest: str, value) -> None:
    """Store ``value`` (JSON) under ``digest``, written whole to a temporary file beside it
    and renamed into place, so that a reader never sees half an entry; a folder that cannot
    be created or written leaves the cache without the entry."""
    path = _path(kind, digest)
    if path is None:
        return
    entry = {"format": FORMAT, "kind": kind, "key": digest,
             "sha256": hashlib.sha256(_canonical(value)).hexdigest(), "value": value}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(_canonical(entry))
        os.replace(tmp, path)
    except OSError:
        try:
            os.unlink(tmp)  # ours: created above
        except OSError:
            pass


def tree_digest(root: Path) -> str:
    """SHA-256 of every ``.py`` file under ``root``, each by its relative path and its bytes."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        data = path.read_bytes()
        h.update(f"{path.relative_to(root).as_posix()}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


@lru_cache(maxsize=None)
def source_digest() -> str:
    """:func:`tree_digest` of the ``verifier`` package, so that a value cached by one version
    of the code is never read by another."""
    return tree_digest(Path(__file__).resolve().parent)
