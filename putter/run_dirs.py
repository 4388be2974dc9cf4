"""Results directories: each holds one run. Re-running the same command there resumes it; a
command with other settings is refused before it mixes its results into the old ones."""

from __future__ import annotations

import json
import os
from pathlib import Path

CONFIG_FILE = "config.json"


class RunDirectoryError(ValueError):
    """A results directory that cannot be used: one line naming it and the setting."""


def make_run_directory(out: Path, *, flag: str = "--out") -> Path:
    """Create `out` (and its parents); an OSError becomes a RunDirectoryError naming `flag`."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise RunDirectoryError(f"{flag}: {out}: cannot create the directory: {error.strerror or error}") from None
    return out


def check_run_directory(out: Path, config: dict, *, fixed: tuple[str, ...], ignore: tuple[str, ...] = (),
                        unknown_if_none: tuple[str, ...] = ()) -> None:
    """Raise RunDirectoryError if out/config.json records a run whose `fixed` settings differ from
    `config`. Not compared: dotted names in `ignore` (e.g. "preset.source", the path a preset was
    read from), settings that older code did not record, and those in `unknown_if_none` that it
    recorded as None (its defaults); a preset recorded by name alone is compared by name."""
    path = out / CONFIG_FILE
    if not path.exists():
        return
    try:
        recorded = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise RunDirectoryError(f"{path}: unreadable ({error}); pick another --out") from None
    if not isinstance(recorded, dict):
        raise RunDirectoryError(f"{path}: not a putter run's configuration; pick another --out")
    wanted = json.loads(json.dumps(config))
    for key in fixed:
        if key not in recorded or (key in unknown_if_none and recorded[key] is None):
            continue
        difference = _difference(key, recorded[key], wanted.get(key), ignore)
        if difference is not None:
            name, there, here = difference
            raise RunDirectoryError(f"--out: {out}: holds a run with {name} = {_short(there)}, not {_short(here)}; "
                                    "re-run its own command to resume it, or pick another --out")


def write_run_config(out: Path, config: dict) -> None:
    """Write out/config.json at once (a kill leaves the old one)."""
    partial = make_run_directory(out) / (CONFIG_FILE + ".partial")
    partial.write_text(json.dumps(config, indent=2) + "\n")
    os.replace(partial, out / CONFIG_FILE)


def claim_run_directory(out: Path, config: dict, **check) -> None:
    """check_run_directory, then write_run_config: for a run that starts right away."""
    check_run_directory(out, config, **check)
    write_run_config(out, config)


def _difference(name: str, there, here, ignore: tuple[str, ...]):
    """The first (dotted name, recorded, wanted) that differs, or None; keys absent from the
    recorded dicts were not recorded, and are not compared."""
    if name in ignore:
        return None
    if isinstance(there, str) and isinstance(here, dict) and "name" in here:
        return None if there == here["name"] else (f"{name}.name", there, here["name"])
    if isinstance(there, dict) and isinstance(here, dict):
        for key in sorted(there, key=lambda k: (k != "name", k)):  # a name first
            difference = _difference(f"{name}.{key}", there[key], here.get(key), ignore)
            if difference is not None:
                return difference
        return None
    return None if there == here else (name, there, here)


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
