"""Report folders (``--report-dir``): write a command's files without ever deleting or
overwriting a file that ``verify`` did not write.

A command writes its files into a hidden staging folder inside the report folder
(so on the same filesystem), then :class:`ReportFolder` moves each into place with
:func:`os.replace` and removes the files it wrote last time and not this time.
What it wrote is recorded in the folder's manifest, ``.verifier-manifest.json``::

    {"files": {"summary.json": "check", "prove.json": "prove", ...}, "format": "verifier-manifest/1"}

one writer (the subcommand) per file, so that commands sharing a folder (``verify``
and ``verify prove`` both default to ``reports``) keep each other's files. Only
regular files the manifest lists for the writing command, inside the folder, are
ever deleted. A folder that holds files but no manifest is refused unless
``force``; with ``force`` the command's files are written over same-named ones and
nothing else is touched.

>>> import tempfile
>>> with tempfile.TemporaryDirectory() as parent:
...     with ReportFolder(Path(parent) / "r", "check") as stage:
...         _ = (stage / "summary.json").write_text("{}")
...     read_manifest(Path(parent) / "r")
{'summary.json': 'check'}
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import tempfile
from pathlib import Path, PurePosixPath

from ..errors import InputError

__all__ = ["ReportFolder", "MANIFEST", "FORMAT", "STAGING", "read_manifest", "manifest_bytes", "check_relative",
           "merged_manifest", "stale_files", "check_folder_name"]

#: The manifest's file name, in the report folder.
MANIFEST = ".verifier-manifest.json"

#: The manifest's format tag.
FORMAT = "verifier-manifest/1"

#: The staging folders' prefix (hidden; inside the report folder).
STAGING = ".verifier-staging-"


def check_folder_name(text: str) -> str:
    """``text`` as a report folder's name; an empty or blank name (which would mean the
    current folder) is refused.

    Raises
    ------
    InputError
        ``text`` is empty or only whitespace.
    """
    if not str(text).strip():
        raise InputError("the report folder's name is empty (give a folder, e.g. --report-dir reports)")
    return text


def check_relative(rel) -> str:
    """A manifest entry's path, checked to stay inside the folder: relative, in normal form
    (``/`` separators, no ``.`` or ``..`` part, no empty part), not the manifest itself.

    Raises
    ------
    ValueError
        The entry is not such a path (the message says which).
    """
    if not isinstance(rel, str) or not rel or "\0" in rel:
        raise ValueError(f"{rel!r} is not a file name")
    path = PurePosixPath(rel)
    if path.is_absolute() or str(path) != rel or any(part in (".", "..") for part in path.parts):
        raise ValueError(f"{rel!r} is not a path inside the folder")
    if rel == MANIFEST:
        raise ValueError(f"{rel!r} names the manifest itself")
    return rel


def manifest_bytes(files: dict[str, str]) -> bytes:
    """The manifest listing ``files`` (relative path -> writer): keys sorted, so the same
    files give the same bytes."""
    doc = {"format": FORMAT, "files": dict(sorted(files.items()))}
    return (json.dumps(doc, indent=2, sort_keys=True) + "\n").encode()


def _manifest_files(doc) -> dict[str, str]:
    """The ``files`` of a parsed manifest; ValueError (one line) if it is not of the format
    (docs/schemas/manifest.schema.json) or names a path outside the folder."""
    from ..schemas import problem
    found = problem(doc, "manifest")
    if found is not None:
        raise ValueError(found)
    # The schema settles the shape and the writers; the normal form of a path is this check's.
    for rel in doc["files"]:
        check_relative(rel)
    return doc["files"]


def read_manifest(directory: Path) -> dict[str, str] | None:
    """The files (relative path -> writer) that the manifest of ``directory`` lists; None if
    it has no manifest.

    Raises
    ------
    InputError
        The manifest cannot be read, is not JSON of the format, or lists a path that
        leaves the folder (one line naming the file).
    """
    path = Path(directory) / MANIFEST
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the report folder's manifest: {exc.strerror or exc}") from None
    try:
        return _manifest_files(json.loads(data))
    except ValueError as exc:  # JSONDecodeError and UnicodeDecodeError too
        message = " ".join(str(exc).splitlines())
        raise InputError(f"{path}: not a report folder manifest ({message}); repair or delete it "
                         f"(a folder without one needs --force)") from None


def stale_files(old: dict[str, str], writer: str, written) -> list[str]:
    """The files ``writer`` wrote last time (``old``, the manifest) and not this time, sorted."""
    written = set(written)
    return sorted(rel for rel, who in old.items() if who == writer and rel not in written)


def merged_manifest(old: dict[str, str], writer: str, written) -> dict[str, str]:
    """The manifest after ``writer`` wrote ``written``: other writers' files as they were,
    this writer's replaced by ``written``."""
    files = {rel: who for rel, who in old.items() if who != writer}
    files.update({rel: writer for rel in written})
    return files


def _lstat(path: Path):
    try:
        return path.lstat()
    except FileNotFoundError:
        return None


def _real_folders(root: Path, folders) -> bool:
    """Whether each of the nested ``folders`` (path parts) under ``root`` is missing or a
    real folder (not a symlink, not a file): a path through a symlink could leave ``root``."""
    here = root
    for part in folders:
        here = here / part
        st = _lstat(here)
        if st is None:
            return True
        if not stat.S_ISDIR(st.st_mode):
            return False
    return True


def _regular_file(root: Path, rel: str) -> bool:
    """Whether ``root/rel`` is a regular file reached through real folders only."""
    st = _lstat(root / rel)
    return st is not None and stat.S_ISREG(st.st_mode) and _real_folders(root, PurePosixPath(rel).parts[:-1])


def _staged(stage: Path) -> tuple[list[str], list[str]]:
    """The files and the folders under ``stage``, as sorted relative paths."""
    files, folders = [], []
    for here, dirs, names in os.walk(stage):
        base = Path(here).relative_to(stage)
        folders += [(base / d).as_posix() for d in dirs]
        files += [(base / n).as_posix() for n in names]
    return sorted(files), sorted(folders)


class ReportFolder:
    """A report folder written by one command: a context manager that gives the staging
    folder to write into, and on a normal exit moves its files into place, removes the
    command's stale files and writes the manifest. The staging folder is removed in
    every case.

    Parameters
    ----------
    directory : str or os.PathLike
        The report folder; created if missing.
    writer : str
        The command writing (``check``, ``prove``, ``synthesize``).
    force : bool
        Write into a folder that holds files but no manifest, and over files of the
        same names that the manifest does not list; never delete any but the
        manifest's.

    Raises
    ------
    InputError
        (on entering, see :meth:`check`; on exit, when a file to write would replace a
        folder, a symlinked folder, or without ``force`` a file not in the manifest).
    """

    def __init__(self, directory, writer: str, force: bool = False):
        self.directory = Path(check_folder_name(directory) if isinstance(directory, str) else directory)
        self.writer = writer
        self.force = force
        self._old: dict[str, str] = {}
        self._stage: Path | None = None

    def check(self) -> dict[str, str]:
        """Check the folder before anything is written (a command calls it before its run
        too): it is missing, or a folder with a valid manifest, or empty, or ``force``.

        Returns
        -------
        dict of str to str
            The manifest's files (empty for a folder without one).

        Raises
        ------
        InputError
            The path is not a folder, its manifest is broken, or it holds files but no
            manifest and not ``force`` (one line naming it).
        """
        if self.directory.exists() and not self.directory.is_dir():
            raise InputError(f"{self.directory}: not a folder (--report-dir names the folder to write reports in)")
        if not self.directory.exists():
            return {}
        old = read_manifest(self.directory)
        if old is not None:
            return old
        if self.force or not any(not p.name.startswith(STAGING) for p in self.directory.iterdir()):
            return {}
        raise InputError(f"{self.directory}: the folder holds files that verify did not write (no {MANIFEST}); "
                         f"choose another --report-dir, or pass --force to write into it anyway")

    def __enter__(self) -> Path:
        self._old = self.check()
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            self._stage = Path(tempfile.mkdtemp(prefix=STAGING, dir=self.directory))
        except OSError as exc:
            raise InputError(f"{exc.filename or self.directory}: cannot create the report folder: "
                             f"{exc.strerror or exc}") from None
        return self._stage

    def __exit__(self, kind, value, traceback) -> None:
        try:
            if kind is None:
                self._commit()
        finally:
            shutil.rmtree(self._stage, ignore_errors=True)
            self._stage = None

    def _refusal(self, rel: str) -> str | None:
        """Why ``rel`` may not be written into the folder, or None."""
        if not _real_folders(self.directory, PurePosixPath(rel).parts[:-1]):
            return "a folder on its way is a file or a symlink"
        st = _lstat(self.directory / rel)
        if st is None:
            return None
        if stat.S_ISDIR(st.st_mode):
            return "a folder of that name is in the way"
        if rel not in self._old and not self.force:
            return "a file verify did not write is in the way (pass --force to write over it)"
        return None

    def _commit(self) -> None:
        files, folders = _staged(self._stage)
        for rel in folders:
            if not _real_folders(self.directory, PurePosixPath(rel).parts):
                raise InputError(f"{self.directory / rel}: cannot write the report: it is a file or a symlink, "
                                 f"not a folder")
        for rel in files:
            why = self._refusal(rel)
            if why:
                raise InputError(f"{self.directory / rel}: cannot write the report: {why}")
        # Claim the new files before they arrive: a run killed while moving them leaves a
        # manifest that lists every file of ours in the folder.
        self._write_manifest({**self._old, **merged_manifest(self._old, self.writer, files)})
        for rel in folders:
            (self.directory / rel).mkdir(exist_ok=True)
        for rel in files:
            os.replace(self._stage / rel, self.directory / rel)
        for rel in stale_files(self._old, self.writer, files):
            if _regular_file(self.directory, rel):
                (self.directory / rel).unlink()
        self._write_manifest(merged_manifest(self._old, self.writer, files))

    def _write_manifest(self, files: dict[str, str]) -> None:
        """Write the manifest atomically (a whole old one or a whole new one, never half)."""
        tmp = self._stage / MANIFEST
        tmp.write_bytes(manifest_bytes(files))
        os.replace(tmp, self.directory / MANIFEST)
