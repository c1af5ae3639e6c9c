"""Records saved on disk between runs, as JSON (and numpy arrays) and never as pickle.

A checkpoint folder may come from someone else, so loading one must not run
code: a record is a JSON document, optionally with one ``.npz`` of plain
numeric arrays loaded with ``allow_pickle=False``. Each record carries a
format tag and the full sha256 key of the run that wrote it, and matches
docs/schemas/checkpoint.schema.json (the records of :mod:`verifier.checking.batches` hold
finished batches); a record that is present but damaged is an
:class:`~verifier.errors.InputError` (one line naming the file), never silently
recomputed or half read. Files of other kinds left in the folder (the
``*.pickle`` of older versions, stray ``*.tmp``) are ignored.

>>> import tempfile
>>> with tempfile.TemporaryDirectory() as folder:
...     store = CheckpointStore(folder, "a run")
...     store.save("n3-b0", {"states": 7}, {"sizes": numpy.arange(3)})
...     doc, arrays = store.load("n3-b0")
...     store.json_path("n3-b0").name == store.key[:16] + "-n3-b0.json", doc, arrays["sizes"].tolist()
(True, {'states': 7}, [0, 1, 2])
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
from pathlib import Path

import numpy

from ..errors import InputError
from ..schemas import problem, quote

__all__ = ["CheckpointStore", "FORMAT"]

#: The format tag stored in every record.
FORMAT = "verifier-checkpoint/1"

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*\Z")


def _one_line(text: str) -> str:
    return " ".join(str(text).splitlines())


def _no_constants(name: str):
    raise ValueError(f"{name} is not JSON")


def _no_repeats(pairs) -> dict:
    # As for every file the tool reads: a repeated key would hide one of its values.
    doc = dict(pairs)
    if len(doc) < len(pairs):
        seen: set = set()
        repeated = next(key for key, _ in pairs if key in seen or seen.add(key))
        raise ValueError(f"duplicate key {quote(repeated)}")
    return doc


class CheckpointStore:
    """Named records in one folder, for one run.

    Parameters
    ----------
    directory : str or os.PathLike
        The folder; created if missing.
    key_text : str
        Everything that determines the records' content. Files are named
        ``<key16>-<name>.json`` (and ``.npz``), ``key16`` being the first 16 hex
        digits of the sha256 of ``key_text``; the full digest is stored inside
        each record and checked on loading.
    definition : str, optional
        What every record of the store is, among the ``$defs`` of
        docs/schemas/checkpoint.schema.json (``"batch_record"``); checked on loading.
        By default a record may hold any document.

    Raises
    ------
    InputError
        If the folder cannot be created.
    """

    def __init__(self, directory, key_text: str, definition: str | None = None):
        self.directory = Path(directory)
        self.key = hashlib.sha256(key_text.encode()).hexdigest()
        self.definition = definition
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(_one_line(f"{self.directory}: cannot create the checkpoint folder: "
                                       f"{exc.strerror or exc}")) from None

    def json_path(self, name: str) -> Path:
        """The JSON file of record ``name`` (present only once the record is complete)."""
        if not _NAME.match(name):
            raise ValueError(f"not a record name: {name!r}")
        return self.directory / f"{self.key[:16]}-{name}.json"

    def npz_path(self, name: str) -> Path:
        """The arrays file of record ``name``, if it has arrays."""
        return self.json_path(name).with_suffix(".npz")

    def save(self, name: str, doc: dict, arrays: dict[str, numpy.ndarray] | None = None) -> None:
        """Write record ``name`` atomically: the arrays first, the JSON last.

        Parameters
        ----------
        name : str
            Letters, digits, ``.``, ``_`` and ``-`` (it becomes part of the file name).
        doc : dict
            A JSON document: str keys, lists, str, int, finite float, bool, None.
        arrays : dict of str to numpy.ndarray, optional
            Saved with :func:`numpy.savez` next to the JSON; no object dtypes.

        Raises
        ------
        InputError
            If the folder cannot be written.
        TypeError, ValueError
            If ``doc`` is not plain JSON or an array holds Python objects.
        """
        record = {"format": FORMAT, "key": self.key, "name": name, "arrays": None, "doc": doc}
        if arrays is not None:
            arrays = {k: numpy.asarray(v) for k, v in arrays.items()}
            for k, a in arrays.items():
                if a.dtype.hasobject:
                    raise TypeError(f"array {k!r} of record {name!r} holds Python objects")
            buffer = io.BytesIO()
            numpy.savez(buffer, **arrays)
            data = buffer.getvalue()
            record["arrays"] = {"names": list(arrays), "sha256": hashlib.sha256(data).hexdigest()}
            self._write(self.npz_path(name), data)
        text = json.dumps(record, ensure_ascii=False, allow_nan=False, separators=(",", ":")) + "\n"
        self._write(self.json_path(name), text.encode())

    def _write(self, path: Path, data: bytes) -> None:
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        try:
            with open(tmp, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except OSError as exc:
            tmp.unlink(missing_ok=True)
            raise InputError(_one_line(f"{path}: cannot write: {exc.strerror or exc}")) from None

    def load(self, name: str) -> tuple[dict, dict[str, numpy.ndarray]] | None:
        """Record ``name``: its document and its arrays (``{}`` if it has none).

        Returns
        -------
        tuple of (dict, dict of str to numpy.ndarray) or None
            None when the record is absent (no JSON file).

        Raises
        ------
        InputError
            If the record is present but cannot be read, is not JSON, is
            truncated, has another format tag, was written for another key or
            under another name, lacks a field, or its arrays file is missing,
            altered or refused by numpy (object arrays are never loaded).
            The message is one line and names the file.
        """
        path = self.json_path(name)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            return None
        except OSError as exc:
            raise self._refuse(path, f"cannot read: {exc.strerror or exc}") from None
        try:
            record = json.loads(data, parse_constant=_no_constants, object_pairs_hook=_no_repeats)
        except (ValueError, RecursionError) as exc:
            # JSONDecodeError and UnicodeDecodeError are ValueErrors; truncation lands here too.
            raise self._refuse(path, f"not a JSON document ({exc})") from None
        if not isinstance(record, dict) or "format" not in record:
            raise self._refuse(path, "not a checkpoint record (no format tag)")
        if record["format"] != FORMAT:
            raise self._refuse(path, f"format {quote(record['format'])}, expected {FORMAT!r}")
        wrong = problem(record, "checkpoint", self.definition)
        if wrong is not None:
            raise self._refuse(path, f"not a checkpoint record: {wrong}")
        if record["key"] != self.key:
            raise self._refuse(path, f"written for another run (key {record['key'][:16]}..., "
                                     f"this run's is {self.key[:16]}...)")
        if record["name"] != name:
            raise self._refuse(path, f"holds record {record['name']!r}, not {name!r}")
        arrays = {} if record["arrays"] is None else self._load_arrays(path, self.npz_path(name), record["arrays"])
        return record["doc"], arrays

    def _load_arrays(self, path: Path, npz: Path, meta: dict) -> dict[str, numpy.ndarray]:
        names, digest = meta["names"], meta["sha256"]
        try:
            data = npz.read_bytes()
        except OSError as exc:
            raise self._refuse(npz, f"arrays of {path.name} cannot be read: {exc.strerror or exc}") from None
        if hashlib.sha256(data).hexdigest() != digest:
            raise self._refuse(npz, f"not the arrays that {path.name} was saved with (sha256 differs)")
        try:
            with numpy.load(io.BytesIO(data), allow_pickle=False) as npzfile:
                arrays = {k: npzfile[k] for k in npzfile.files}
        except Exception as exc:  # numpy refuses it, whatever the reason (object arrays among them)
            raise self._refuse(npz, f"numpy refuses it ({type(exc).__name__}: {exc})") from None
        if sorted(arrays) != sorted(names):
            raise self._refuse(npz, f"holds arrays {sorted(arrays)}, {path.name} lists {sorted(names)}")
        return {k: arrays[k] for k in names}

    def refuse(self, name: str, what: str) -> InputError:
        """The error to raise when record ``name`` loads but its document is not what the
        caller expects (``what`` says how); one line naming the file."""
        return self._refuse(self.json_path(name), what)

    @staticmethod
    def _refuse(path: Path, what: str) -> InputError:
        # The JSON is the record; an arrays file goes with it.
        also = f" and {path.with_suffix('.json').name}" if path.suffix == ".npz" else ""
        return InputError(_one_line(f"checkpoint {path}: {what}; delete it{also} to recompute"))
