"""Save and load learner state dicts as plain numeric arrays plus JSON; loading never unpickles.

A state dict maps names to numeric numpy arrays or to JSON values (numbers, strings, lists, dicts).
The file is an .npz archive whose `__meta__` entry is UTF-8 JSON bytes holding the format
version, the learner kind and the JSON values.
"""

import json
import zipfile

import numpy as np

FORMAT_VERSION = 1
_META = "__meta__"
ABSENT = object()  # first_difference: a key one side lacks


class LearnedFileError(ValueError):
    """A learned file that cannot be read, or does not fit the learner: "<path>: <problem>"."""


class PresetMismatchError(LearnedFileError):
    """A learned file that records another preset than the learner's."""


def save_state(path, state, *, kind):
    """Write `state` to `path` (exactly that name) as a learner of type `kind`."""
    arrays, values = {}, {}
    for name, value in state.items():
        if name == _META:
            raise ValueError(f"state key {_META!r} is reserved")
        if isinstance(value, np.ndarray):
            if value.dtype.kind not in "biuf":
                raise TypeError(f"state[{name!r}] must be a numeric array, got dtype {value.dtype}")
            arrays[name] = value
        else:
            values[name] = value
    meta = {"format_version": FORMAT_VERSION, "kind": kind, "values": values}
    meta_bytes = np.frombuffer(json.dumps(meta, default=_json_scalar).encode("utf-8"), dtype=np.uint8)
    with open(path, "wb") as file:
        np.savez(file, **{_META: meta_bytes}, **arrays)


def load_state(path, *, kind):
    """Read a state dict written by `save_state` for a learner of type `kind`; a file that is not
    one raises LearnedFileError naming it."""
    try:
        archive = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise LearnedFileError(f"{path}: not a learned .npz file ({error})") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise LearnedFileError(f"{path}: not a learned .npz file (a single array)")
    with archive:
        if _META not in archive.files:
            raise LearnedFileError(f"{path}: not a saved learner state (no {_META} entry)")
        try:
            meta = json.loads(archive[_META].tobytes().decode("utf-8"))
            version, found_kind, values = meta.get("format_version"), meta.get("kind"), dict(meta["values"])
            state = {name: archive[name] for name in archive.files if name != _META}
        except (OSError, ValueError, KeyError, TypeError, AttributeError, EOFError, zipfile.BadZipFile) as error:
            raise LearnedFileError(f"{path}: damaged learned file ({error})") from None
    if version != FORMAT_VERSION:
        raise LearnedFileError(f"{path}: state format version {version!r}; this code reads version {FORMAT_VERSION}")
    if found_kind != kind:
        raise LearnedFileError(f"{path}: holds a {found_kind!r} state, expected {kind!r}")
    state.update(values)
    return state


def restore_from(path, restore, state):
    """`restore(state)`, with a state that does not fit (KeyError, ValueError, TypeError) reported as
    a LearnedFileError naming `path`."""
    try:
        return restore(state)
    except (KeyError, ValueError, TypeError) as error:
        raise LearnedFileError(f"{path}: {error.args[0] if error.args else error}") from None


def check_preset(path, recorded, preset: dict, *, ignore=("source",)) -> None:
    """Raise PresetMismatchError unless `recorded` (a learned file's preset: a dict, or its JSON
    text) equals `preset` in every field but those in `ignore` (where each was read from)."""
    if isinstance(recorded, str):
        try:
            recorded = json.loads(recorded)
        except ValueError:
            recorded = None
    if not isinstance(recorded, dict):
        raise PresetMismatchError(f"{path}: records no preset to compare with {preset.get('name')!r}")
    difference = first_difference(recorded, json.loads(json.dumps(preset)), ignore=ignore)
    if difference is not None:
        name, there, here = difference
        raise PresetMismatchError(f"{path}: learned with preset {recorded.get('name')!r}, not {preset.get('name')!r} "
                                  f"({name} = {short_json(there)}, not {short_json(here)})")


def first_difference(there, here, *, ignore=(), name=""):
    """The first (dotted name, there, here) where two JSON values differ, or None. Dicts are
    compared key by key ("format", "kind" and "name" first, then sorted): a key that one side lacks
    differs, its value there ABSENT; the dotted names in `ignore` are not compared."""
    if name in ignore:
        return None
    if isinstance(there, dict) and isinstance(here, dict):
        first = {"format": 0, "kind": 1, "name": 2}
        for key in sorted(set(there) | set(here), key=lambda k: (first.get(k, 3), k)):
            difference = first_difference(there.get(key, ABSENT), here.get(key, ABSENT), ignore=ignore,
                                          name=f"{name}.{key}" if name else key)
            if difference is not None:
                return difference
        return None
    return None if there == here else (name, there, here)


def short_json(value, limit=60) -> str:
    """`value` as JSON, cut to `limit` characters; ABSENT as "(none)"."""
    text = "(none)" if value is ABSENT else json.dumps(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def check_state(state, expected):
    """Check `state` has every key of `expected` ({name: shape or None}) with matching array shapes."""
    missing = sorted(set(expected) - set(state))
    if missing:
        raise KeyError(f"state dict lacks {missing}")
    for name, shape in expected.items():
        if shape is not None and np.shape(state[name]) != tuple(shape):
            raise ValueError(f"state[{name!r}] must have shape {tuple(shape)}, got {np.shape(state[name])}")


def _json_scalar(value):
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"state value of type {type(value).__name__} is neither a numeric array nor JSON")
