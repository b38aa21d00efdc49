"""A run's results as they arrive: an append-only JSON-lines file, one row per trial.

The first line is the run's header: what the run is (command, its arguments, a digest of
the configuration); each following line one finished trial: its key (unique within the
run, e.g. "trial=17"), its full inputs and its figures. Every line is flushed and
fsync'ed as it is written, so a run killed at any point has lost no finished trial; a
line cut short by the kill is dropped when the file is resumed (and cut off the file
before anything is appended).

`--resume FILE` reads the rows back: a trial whose key is there with the same inputs is
not run again. A file from another run (another header) or a row whose inputs differ from
the trial of the same key is refused: mixing them would make a table of two experiments.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass, field


class ResultsFileError(Exception):
    """The results file cannot be used as asked: one line for the user."""


def digest(*objects) -> str:
    """A short stable digest of configuration objects (their reprs: frozen dataclasses)."""
    return hashlib.sha256(repr(objects).encode()).hexdigest()[:16]


def clean(value):
    """JSON has no NaN or inf: those become None (a figure that does not exist)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [clean(v) for v in value]
    return value


@dataclass
class ResultsFile:
    """Open with `create` (a new file) or `resume` (an existing one); then `append` rows."""

    path: str
    header: dict
    rows: dict[str, dict] = field(default_factory=dict)    # key -> row, as read back
    dropped_partial_line: bool = False

    @classmethod
    def create(cls, path: str, header: dict) -> ResultsFile:
        if os.path.isdir(path):
            raise ResultsFileError(f"--out {path}: is a folder, not a file")
        if os.path.exists(path):
            raise ResultsFileError(f"--out {path}: the file exists; continue it with "
                                   f"--resume {path}, or remove it")
        out = cls(path, header)
        try:
            with open(path, "x", encoding="utf-8") as stream:
                out._write(stream, {"header": header})
        except OSError as exc:
            raise ResultsFileError(f"--out {path}: cannot write ({exc.strerror or exc})") from None
        return out

    @classmethod
    def resume(cls, path: str, header: dict) -> ResultsFile:
        try:
            with open(path, "rb") as stream:
                data = stream.read()
        except OSError as exc:
            raise ResultsFileError(f"--resume {path}: cannot read "
                                   f"({exc.strerror or exc})") from None
        lines = data.split(b"\n")
        complete, partial = lines[:-1], lines[-1]     # after the last newline: cut short
        if not complete:
            raise ResultsFileError(f"--resume {path}: no header line (not a results file)")
        try:
            first = json.loads(complete[0])
        except ValueError:
            raise ResultsFileError(f"--resume {path}: line 1 is not JSON "
                                   "(not a results file)") from None
        if not isinstance(first, dict) or "header" not in first:
            raise ResultsFileError(f"--resume {path}: line 1 is not a results header")
        if first["header"] != clean(header):
            raise ResultsFileError(f"--resume {path}: written by another run "
                                   f"({_difference(first['header'], header)})")
        out = cls(path, header, dropped_partial_line=bool(partial.strip()))
        for number, line in enumerate(complete[1:], start=2):
            try:
                row = json.loads(line)
                key = row["key"]
            except (ValueError, KeyError, TypeError):
                raise ResultsFileError(f"--resume {path}: line {number} is not a "
                                       "results row") from None
            out.rows[key] = row
        if out.dropped_partial_line:
            try:
                with open(path, "r+b") as stream:
                    stream.truncate(len(data) - len(partial))
            except OSError as exc:
                raise ResultsFileError(f"--resume {path}: cannot write "
                                       f"({exc.strerror or exc})") from None
        return out

    def known(self, key: str, inputs: dict) -> dict | None:
        """The row already in the file for this trial, or None; ResultsFileError if the
        file ran this key with other inputs."""
        row = self.rows.get(key)
        if row is None:
            return None
        if row.get("inputs") != clean(inputs):
            raise ResultsFileError(f"--resume {self.path}: row {key} was run with other "
                                   f"inputs ({_difference(row.get('inputs') or {}, inputs)})")
        return row

    def append(self, key: str, inputs: dict, figures: dict) -> dict:
        row = {"key": key, "inputs": clean(inputs), "figures": clean(figures)}
        with open(self.path, "a", encoding="utf-8") as stream:
            self._write(stream, row)
        self.rows[key] = row
        return row

    @staticmethod
    def _write(stream, obj: dict) -> None:
        stream.write(json.dumps(obj, sort_keys=True, allow_nan=False) + "\n")
        stream.flush()
        os.fsync(stream.fileno())


def _difference(old: dict, new: dict) -> str:
    new = clean(new)
    for key in sorted(set(old) | set(new)):
        if old.get(key) != new.get(key):
            return f"{key}: {old.get(key)!r} in the file, {new.get(key)!r} now"
    return "no field differs"
