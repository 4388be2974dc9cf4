"""Results directories: each holds one run. Re-running the same command there resumes it; a
command with other settings is refused before it mixes its results into the old ones."""

from __future__ import annotations

import json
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


def claim_run_directory(out: Path, config: dict, *, fixed: tuple[str, ...], ignore: tuple[str, ...] = ()) -> None:
    """Write `config` to out/config.json, unless out already holds a run whose `fixed` settings
    differ from it (dotted names in `ignore` are not compared, e.g. "preset.source", the path a
    preset was read from). A setting recorded as None by older code matches anything, and a
    preset recorded by name alone matches a resolved preset of that name."""
    path = make_run_directory(out) / CONFIG_FILE
    if path.exists():
        try:
            recorded = json.loads(path.read_text())
        except (OSError, ValueError) as error:
            raise RunDirectoryError(f"{path}: unreadable ({error}); pick another --out") from None
        wanted = json.loads(json.dumps(config))
        for key in fixed:
            difference = _difference(key, recorded.get(key), wanted.get(key), ignore)
            if difference is not None:
                name, there, here = difference
                raise RunDirectoryError(f"--out: {out}: holds a run with {name} = {_short(there)}, not {_short(here)}; "
                                        "re-run its own command to resume it, or pick another --out")
    path.write_text(json.dumps(config, indent=2) + "\n")


def _difference(name: str, there, here, ignore: tuple[str, ...]):
    """The first (dotted name, recorded, wanted) that differs, or None."""
    if name in ignore or there is None:
        return None
    if isinstance(there, str) and isinstance(here, dict) and "name" in here:
        there = {**here, "name": there} if there == here["name"] else {"name": there}
        return None if there == here else (f"{name}.name", there["name"], here["name"])
    if isinstance(there, dict) and isinstance(here, dict):
        for key in sorted(set(there) | set(here), key=lambda k: (k != "name", k)):  # a name first
            difference = _difference(f"{name}.{key}", there.get(key), here.get(key), ignore)
            if difference is not None:
                return difference
        return None
    return None if there == here else (name, there, here)


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
