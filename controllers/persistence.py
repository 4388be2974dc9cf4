"""Save and load learner state dicts as plain numeric arrays plus JSON; loading never unpickles.

A state dict maps names to numeric numpy arrays or to JSON values (numbers, strings, lists, dicts).
The file is an .npz archive whose `__meta__` entry is UTF-8 JSON bytes holding the format
version, the learner kind, the JSON values and the names of the arrays. Loading reads `__meta__`,
refuses another format version at once, and reads the arrays it lists only, each member's size
checked from its zip and .npy headers before it is read.
"""

import json
import math
import os
import zipfile

import numpy as np

FORMAT_VERSION = 3  # 3: the metadata lists the arrays; 2: the correctors' memory is {previous, bracket}
_META = "__meta__"
ABSENT = object()  # first_difference: a key one side lacks
# Sizes at most, checked before reading: a member's array (the largest a preset allows is RLS's
# covariance, 40 MB: controllers.presets.MAX_ANFIS_RULES), the JSON metadata, and all members together.
MAX_MEMBER_BYTES = 256 * 2**20
MAX_META_BYTES = 64 * 2**20
MAX_TOTAL_BYTES = 1 << 30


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
    meta["arrays"] = sorted(arrays)
    meta_bytes = np.frombuffer(json.dumps(meta, default=_json_scalar).encode("utf-8"), dtype=np.uint8)
    try:
        with open(path, "wb") as file:
            np.savez(file, **{_META: meta_bytes}, **arrays)
    except BaseException as error:  # a full disk, or an interrupt: leave no half-written file
        try:
            os.unlink(path)
        except OSError:
            pass
        if isinstance(error, OSError) and error.filename is None:  # a failed write names no file
            raise OSError(error.errno, error.strerror or str(error), os.fspath(path)) from None
        raise


def load_state(path, *, kind):
    """Read a state dict written by `save_state` for a learner of type `kind`; a file that is not
    one raises LearnedFileError naming it."""
    try:
        archive = zipfile.ZipFile(path)
    except FileNotFoundError:
        raise LearnedFileError(f"{path}: no such file") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, NotImplementedError) as error:
        raise LearnedFileError(f"{path}: not a learned .npz file ({error})") from None
    with archive:
        members = {info.filename[:-4]: info for info in archive.infolist() if info.filename.endswith(".npy")}
        if _META not in members:
            raise LearnedFileError(f"{path}: not a saved learner state (no {_META} entry)")
        try:
            meta = json.loads(_read_member(archive, members[_META], MAX_META_BYTES).tobytes().decode("utf-8"))
            if isinstance(meta, dict) and meta.get("format_version") != FORMAT_VERSION:
                raise LearnedFileError(f"{path}: state format version {meta.get('format_version')!r}; this code "
                                       f"reads version {FORMAT_VERSION}")
            found_kind, values, names = _check_meta(meta)
            if found_kind != kind:
                raise LearnedFileError(f"{path}: holds a {found_kind!r} state, expected {kind!r}")
            missing = sorted(set(names) - set(members))
            if missing:
                raise ValueError(f"the arrays {missing} it lists are missing")
            sizes = {name: _member_bytes(archive, members[name]) for name in names}
            for name, size in sizes.items():
                if size > MAX_MEMBER_BYTES:
                    raise ValueError(f"member {name}.npy holds {size} bytes, more than {MAX_MEMBER_BYTES}")
            if sum(sizes.values()) > MAX_TOTAL_BYTES:
                raise ValueError(f"its arrays hold {sum(sizes.values())} bytes, more than {MAX_TOTAL_BYTES}")
            state = {name: _read_member(archive, members[name], MAX_MEMBER_BYTES) for name in names}
        except LearnedFileError:
            raise
        except (OSError, ValueError, KeyError, TypeError, EOFError, RecursionError, zipfile.BadZipFile,
                NotImplementedError, RuntimeError) as error:  # RuntimeError: an encrypted member
            raise LearnedFileError(f"{path}: damaged learned file ({error})") from None
    state.update(values)
    return state


def _check_meta(meta) -> tuple:
    """(kind, values, array names) of the JSON metadata, its schema checked."""
    check_json("metadata", meta, {"format_version": int, "kind": str, "values": dict, "arrays": [str]})
    return meta["kind"], dict(meta["values"]), [name for name in meta["arrays"] if name != _META]


def _member_bytes(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> int:
    """The bytes of data a member's .npy header states (reading the header only); a member that is not
    a numeric array raises ValueError."""
    fmt = np.lib.format
    with archive.open(info) as file:
        version = fmt.read_magic(file)
        if version not in ((1, 0), (2, 0)):
            raise ValueError(f"member {info.filename}: npy format version {version}, need 1.0 or 2.0")
        read_header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
        shape, _, dtype = read_header(file)
    if dtype.hasobject or dtype.kind not in "biuf":
        raise ValueError(f"member {info.filename}: dtype {dtype} is not numeric")
    return math.prod(shape) * dtype.itemsize


def _read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, limit: int) -> np.ndarray:
    """One member's array, refused before reading if its header states more than `limit` bytes."""
    size = _member_bytes(archive, info)
    if size > limit:
        raise ValueError(f"member {info.filename} holds {size} bytes, more than {limit}")
    with archive.open(info) as file:
        return np.lib.format.read_array(file, allow_pickle=False)


class Nullable:
    """A schema for check_json: None, or a value fitting `schema`."""

    def __init__(self, schema):
        self.schema = schema


def check_json(name, value, schema, *, optional=()):
    """Raise ValueError naming `name` unless JSON `value` fits `schema`: a type (float takes any finite
    number, int an integer, bool, str, dict, list: any such value), Nullable(schema), [schema] (a list
    of any length), a tuple of schemas (a list of that length) or a dict {key: schema} (exactly those
    keys, less those named in `optional`)."""
    if isinstance(schema, Nullable):
        if value is not None:
            check_json(name, value, schema.schema)
        return
    if isinstance(schema, type):
        if schema is float:
            fits = _finite_number(value)
        elif schema is int:
            fits = isinstance(value, int) and not isinstance(value, bool)
        else:
            fits = isinstance(value, schema)
        if not fits:
            raise ValueError(f"{name} must be {'a finite number' if schema is float else schema.__name__}, "
                             f"got {_brief(value)}")
        return
    if isinstance(schema, (list, tuple)):
        if not isinstance(value, (list, tuple)) or (isinstance(schema, tuple) and len(value) != len(schema)):
            length = f"a list of {len(schema)} items" if isinstance(schema, tuple) else "a list"
            raise ValueError(f"{name} must be {length}, got {_brief(value)}")
        for i, item in enumerate(value):
            check_json(f"{name}[{i}]", item, schema[i] if isinstance(schema, tuple) else schema[0])
        return
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be an object with keys {sorted(schema)}, got {_brief(value)}")
    missing = sorted(set(schema) - set(value) - set(optional))
    unknown = sorted(set(value) - set(schema))
    if missing or unknown:
        raise ValueError(f"{name} must have the keys {sorted(schema)}, got {sorted(value)}")
    for key, item in value.items():
        check_json(f"{name}.{key}", item, schema[key])


def schema_of(value):
    """The check_json schema that JSON `value` fits exactly: its types, list lengths and keys."""
    for kind in (bool, int, float, str):  # bool first: True is an int too
        if isinstance(value, kind):
            return kind
    if value is None:
        return type(None)
    if isinstance(value, (list, tuple)):
        return tuple(schema_of(item) for item in value)
    if isinstance(value, dict):
        return {key: schema_of(item) for key, item in value.items()}
    return object


def _finite_number(value) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer beyond the floats
        return False


def _brief(value) -> str:
    text = json.dumps(value) if not isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def restore_from(path, restore, state):
    """`restore(state)`, with a state that does not fit (KeyError, ValueError, TypeError) reported as
    a LearnedFileError naming `path`."""
    try:
        return restore(state)
    except (KeyError, ValueError, TypeError, RecursionError) as error:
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
    differs, its value there ABSENT, unless the other side's value is null (an optional table, such as a
    preset's [perception], that was added since and is not used); the dotted names in `ignore` are not
    compared."""
    if name in ignore or (there is ABSENT and here is None) or (here is ABSENT and there is None):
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
