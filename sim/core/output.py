"""Files written whole or not at all: every output of the testbed goes through `PendingFile`."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from sim.errors import OutputError

__all__ = ["PendingFile", "atomic_write_bytes", "atomic_write_text", "output_target"]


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
