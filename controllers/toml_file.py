"""Read a TOML file (a preset or a green's sidecar) into a table; every failure is one TomlFileError."""

import os
import tomllib
from pathlib import Path

MAX_TOML_BYTES = 1 << 20  # 1 MiB: a bundled preset is 3 kB, a sidecar with a 10 000-point outline 0.4 MB


class TomlFileError(ValueError):
    """A TOML file that cannot be read: `field` ("file" or "toml") and a one-line `problem`."""

    def __init__(self, field: str, problem: str):
        super().__init__(f"{field}: {problem}")
        self.field, self.problem = field, problem


def read_toml(path: str | os.PathLike) -> dict:
    """The table of the UTF-8 TOML file at `path`, at most MAX_TOML_BYTES long."""
    try:
        with open(Path(path), "rb") as file:
            if os.fstat(file.fileno()).st_size > MAX_TOML_BYTES:
                raise TomlFileError("file", f"larger than {MAX_TOML_BYTES} bytes")
            data = file.read(MAX_TOML_BYTES + 1)
    except FileNotFoundError:
        raise TomlFileError("file", "file not found") from None
    except OSError as error:
        raise TomlFileError("file", f"cannot be read ({error.strerror or error})") from None
    if len(data) > MAX_TOML_BYTES:  # a file that grew while being read, or one that reports no size
        raise TomlFileError("file", f"larger than {MAX_TOML_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise TomlFileError("file", f"not UTF-8 text ({error.reason} at byte {error.start})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise TomlFileError("toml", f"syntax error: {error}") from None
    except RecursionError:
        raise TomlFileError("toml", "nested too deeply to read") from None
