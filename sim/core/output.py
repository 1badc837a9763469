"""Files written whole or not at all: every output of the testbed goes through `PendingFile`;
and before any work, whether an existing file may be replaced: never an input of the command,
and only a file of the kind the command writes, unless forced (`check_output`).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from sim.errors import BadInputError, OutputError

__all__ = [
    "HTML_PAGE",
    "JSON_DOCUMENT",
    "JUNIT_XML",
    "PNG_IMAGE",
    "VIDEO",
    "FileKind",
    "PendingFile",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_output",
    "csv_table",
    "file_head",
    "output_target",
    "same_file",
]

# How much of an existing file is read to tell its kind.
_HEAD_BYTES = 4096


def file_head(path: str | os.PathLike[str], size: int = _HEAD_BYTES) -> bytes:
    """The first `size` bytes of the file at `path` (fewer if it is shorter).

    Raises
    ------
    OSError
        If it cannot be read.
    """
    with open(path, "rb") as handle:
        return handle.read(size)


@dataclass(frozen=True, slots=True)
class FileKind:
    """A kind of file a command writes, to tell whether an existing file may be replaced.

    Attributes
    ----------
    description : str
        The kind in words, as messages say it: ``"a PNG image"``.
    matches : callable
        ``matches(path) -> bool``: whether the existing, non-empty file at `path` is of this
        kind; it may raise `OSError` if the file cannot be read.
    """

    description: str
    matches: Callable[[Path], bool]


def _starts_with(*prefixes: bytes, strip: bool = False) -> Callable[[Path], bool]:
    def matches(path: Path) -> bool:
        head = file_head(path)
        if strip:
            head = head.removeprefix(b"\xef\xbb\xbf").lstrip().lower()
        return head.startswith(prefixes)

    return matches


def csv_table(columns: Iterable[str]) -> FileKind:
    """The kind of a CSV table whose header starts with `columns` (as ``csv`` writes them)."""
    header = ",".join(columns).encode()
    return FileKind(f"a CSV table with the columns {header.decode()}", _starts_with(header))


def _is_video(path: Path) -> bool:
    head = file_head(path, 12)
    return head[4:8] == b"ftyp" or head.startswith((b"GIF87a", b"GIF89a"))


#: The JSON that ``plan --out`` and ``run --out`` write.
JSON_DOCUMENT = FileKind("a JSON document", _starts_with(b"{", b"[", strip=True))
#: A figure.
PNG_IMAGE = FileKind("a PNG image", _starts_with(b"\x89PNG\r\n\x1a\n"))
#: A video of a run.
VIDEO = FileKind("an MP4 or GIF video", _is_video)
#: A report page.
HTML_PAGE = FileKind("an HTML page", _starts_with(b"<!doctype html", b"<html", strip=True))
#: ``regress --junit``.
JUNIT_XML = FileKind("an XML file", _starts_with(b"<?xml", b"<testsuites", strip=True))


def same_file(first: str | os.PathLike[str], second: str | os.PathLike[str]) -> bool:
    """Whether the two paths name one file (through links too); False if either is missing."""
    try:
        return os.path.samefile(first, second)
    except (OSError, ValueError):
        return False


def check_output(
    path: str | os.PathLike[str],
    kind: FileKind,
    *,
    inputs: Iterable[str | os.PathLike[str]] = (),
    force: bool = False,
) -> None:
    """Refuse, before any work, to write `path` over one of `inputs`, or over an existing
    file that is not of `kind` unless `force`.

    An empty file, a missing one and a device (``/dev/null``) may always be written.

    Raises
    ------
    sim.errors.BadInputError
        If `path` is one of `inputs`, is a folder, or is a non-empty file not of `kind`
        (or one that cannot be read to tell), without `force`.
    """
    shown = os.fspath(path)
    for source in inputs:
        if same_file(path, source):
            raise BadInputError(f"{shown}: is an input of this command; write to another file")
    target, in_place = output_target(path)
    try:
        status = os.stat(target)
    except FileNotFoundError:
        return
    except (OSError, ValueError) as err:
        raise BadInputError(f"{shown}: cannot be written: {getattr(err, 'strerror', err)}") from err
    if stat.S_ISDIR(status.st_mode):
        raise BadInputError(f"{shown}: is a folder, not a file")
    if in_place or force or status.st_size == 0:
        return
    try:
        matches = kind.matches(target)
    except OSError as err:
        raise BadInputError(
            f"{shown}: exists and cannot be read to tell what it is ({err.strerror}); "
            "pass --force to replace it"
        ) from err
    if not matches:
        raise BadInputError(
            f"{shown}: exists and is not {kind.description}, which this command writes; pass "
            "--force to replace it"
        )


def output_target(path: str | os.PathLike[str]) -> tuple[Path, bool]:
    """The file that writing `path` replaces, and whether it must be written in place.

    A symlink is followed, so that its target is replaced rather than the link. A device or
    a FIFO (``/dev/null``) cannot be replaced by a rename: it is written in place.
    """
    target = Path(os.path.realpath(path))
    in_place = target.exists() and not target.is_file() and not target.is_dir()
    return target, in_place


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class PendingFile:
    """A temporary file beside `path` that replaces it on `commit`, or vanishes on `discard`.

    The folders of `path` that do not exist are made first, as ``mkdir -p`` does.

    The temporary file lies in the target's folder, so that the replacement is one rename on
    one file system; `suffix` keeps the extension writers such as ffmpeg read the format
    from. A device target such as ``/dev/null`` gets its temporary file in the system's
    temporary folder and is written in place by `commit`. Used as a context manager, the
    file is discarded when the block raises and must be committed inside it.

    Raises
    ------
    OutputError
        If the temporary file cannot be made, or the target cannot be replaced.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with PendingFile(folder / "out.txt") as pending:
    ...     _ = pending.temporary.write_text("done")
    ...     pending.commit()
    >>> (folder / "out.txt").read_text(), sorted(p.name for p in folder.iterdir())
    ('done', ['out.txt'])
    """

    def __init__(self, path: str | os.PathLike[str], suffix: str = ".part") -> None:
        self.path = os.fspath(path)
        self.target, self.in_place = output_target(path)
        try:
            if not self.in_place:
                self.target.parent.mkdir(parents=True, exist_ok=True)
            descriptor, temporary = tempfile.mkstemp(
                dir=None if self.in_place else self.target.parent,
                prefix=f".{self.target.name}.",
                suffix=suffix,
            )
        except OSError as err:
            raise OutputError(f"cannot write {self.path}: {err.strerror}") from err
        os.close(descriptor)
        self.temporary: Path | None = Path(temporary)

    def commit(self) -> None:
        """Move the written temporary file onto the target."""
        if self.temporary is None:
            raise RuntimeError(f"{self.path} was already committed or discarded")
        try:
            if self.in_place:
                shutil.copyfile(self.temporary, self.target)
                os.unlink(self.temporary)
            else:
                # mkstemp makes the file private; give it the mode a plain open() would.
                os.chmod(self.temporary, 0o666 & ~_current_umask())
                os.replace(self.temporary, self.target)
        except OSError as err:
            self.discard()
            raise OutputError(f"cannot write {self.path}: {err.strerror}") from err
        self.temporary = None

    def discard(self) -> None:
        """Remove the temporary file; the target stays as it was. Idempotent."""
        if self.temporary is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.temporary)
            self.temporary = None

    def __enter__(self) -> PendingFile:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.discard()


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write `data` to `path` whole or not at all (see `PendingFile`).

    Raises
    ------
    OutputError
        If the file cannot be written.
    """
    with PendingFile(path) as pending:
        temporary = pending.temporary
        assert temporary is not None  # a new PendingFile is neither committed nor discarded
        try:
            with open(temporary, "wb") as handle:
                handle.write(data)
                handle.flush()
                os.fsync(handle.fileno())
        except OSError as err:
            raise OutputError(f"cannot write {pending.path}: {err.strerror}") from err
        pending.commit()


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write `text` as UTF-8 to `path` whole or not at all (see `PendingFile`)."""
    atomic_write_bytes(path, text.encode("utf-8"))
