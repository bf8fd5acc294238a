"""Writing run results: nothing half-written, nothing silently lost, nothing mixed.

Every file is written to a temporary name in the target folder and renamed into place
(``os.replace`` is atomic on POSIX), so an interrupted run leaves either the previous
file or the complete new one.

An output folder (``--out``) is an :class:`OutputFolder`: checked and locked before
the run starts (a second railmj process writing into the same folder is refused), and
written as a whole when the run is done (:meth:`OutputFolder.commit`): the old
``summary.json`` goes first, then the new files, then railmj's stale files that the new
run does not write, and the new ``summary.json`` last. A folder with a
``summary.json`` therefore holds one run's complete, consistent set of files.
"""

from __future__ import annotations

import errno
import fnmatch
import json
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

import numpy as np

from railmj.core.errors import DataFileNotFoundError, OutputError
from railmj.core.keys import CONFIG, MANIFEST, OPTIMISE_FILES, RUN_FILES, SUMMARY, TIMESERIES
from railmj.core.tables import to_toml

__all__ = [
    "OPTIMISE_FILES",
    "RUN_FILES",
    "OutputFolder",
    "atomic_write",
    "save_frequency_run",
    "save_run",
    "write_json",
]


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then rename the temporary file onto ``path``."""
    path = Path(path)
    if not path.parent.is_dir():
        raise DataFileNotFoundError(f"output folder {str(path.parent)!r} does not exist")
    if path.is_dir():
        raise OutputError(f"cannot write {str(path)!r}: it is a folder")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        # mkstemp makes the file private (0600); give it the mode a plain open() would
        os.chmod(tmp_path, 0o666 & ~_umask())
        with tmp_path.open("rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp_path, path)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _jsonable(x):
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return x


def write_json(path: str | Path, obj) -> Path:
    text = json.dumps(_jsonable(obj), indent=2) + "\n"
    return atomic_write(path, lambda p: p.write_text(text))


class OutputFolder:
    """An output folder held by this process from before a run until its files are
    written (see the module docstring).

    ``owned`` lists railmj's files of this kind of folder (names or glob patterns);
    only those are ever removed. Use as a context manager::

        with OutputFolder(args.out, "--out", RUN_FILES) as folder:
            ...                                  # run (may fail: nothing is written)
            folder.commit({"summary.json": write_summary, ...})

    Entering checks the path (:func:`railmj.core.paths.output_folder_target`), creates the
    folder if needed and takes an exclusive lock on it (``flock``, released by the
    kernel when the process ends however it ends); another process holding it is an
    :class:`~railmj.core.errors.OutputError`. Leaving releases the lock and removes the
    folders it created if they are still empty (a run that failed leaves nothing).
    """

    def __init__(self, path: str | Path, what: str = "--out", owned: Iterable[str] = RUN_FILES):
        self.path = Path(path)
        self.what = what
        self.owned = tuple(owned)
        self._fd: int | None = None
        self._created: list[Path] = []
        self._opened = False
        self._before: dict[str, tuple[int, int, int]] = {}

    # -- lifetime
    def __enter__(self) -> OutputFolder:
        self.open()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def open(self) -> None:
        from railmj.core.paths import output_folder_target

        output_folder_target(self.path, self.what)
        missing = []
        p = self.path
        while not p.exists():
            missing.append(p)
            p = p.parent
        created = []
        try:
            for q in reversed(missing):  # outermost first; only what this process made
                try:
                    q.mkdir()
                    created.append(q)
                except FileExistsError:
                    pass
        except OSError as exc:
            self._created = created[::-1]
            self._remove_created()
            raise OutputError(
                f"{self.what} {str(self.path)!r} cannot be created: {exc.strerror or exc}"
            ) from None
        self._opened = True
        try:
            for _ in range(5):
                self._lock()
                if self._fd is None or self._same_folder():
                    break
                # the folder was removed and made again between our open and lock
                os.close(self._fd)
                self._fd = None
            else:
                raise OutputError(f"{self.what} {str(self.path)!r} keeps changing")
        except BaseException:
            self.close()
            raise
        # folders this process made are removed on closing if the run wrote nothing
        self._created = created[::-1]  # innermost first
        self._before = self._stamps()

    def _same_folder(self) -> bool:
        try:
            a, b = os.fstat(self._fd), os.stat(self.path)
        except OSError:
            return False
        return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)

    def _lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no locking
            return
        fd = os.open(self.path, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise OutputError(
                f"{self.what} {str(self.path)!r} is being written by another railmj process: "
                "wait for it to finish or choose another folder"
            ) from None
        except OSError as exc:
            os.close(fd)
            if exc.errno not in (errno.EBADF, errno.ENOLCK, errno.EOPNOTSUPP, errno.EINVAL):
                raise
            fd = self._lock_file(fcntl)
        self._fd = fd

    def _lock_file(self, fcntl) -> int:
        """Where a folder cannot be locked (some network file systems): a lock file."""
        fd = os.open(self.path / ".railmj.lock", os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise OutputError(
                f"{self.what} {str(self.path)!r} is being written by another railmj process "
                "(or cannot be locked): wait for it to finish or choose another folder"
            ) from None
        return fd

    def close(self) -> None:
        self._opened = False
        if self._fd is not None:
            # remove what this process made while it still holds the lock (an empty
            # folder only): no other writer can be inside it
            self._remove_created()
            os.close(self._fd)  # releases the lock
            self._fd = None
        self._created = []

    def _remove_created(self) -> None:
        for p in self._created:
            try:
                p.rmdir()  # only if still empty
            except OSError:
                break
        self._created = []

    # -- contents
    def _is_owned(self, name: str) -> bool:
        return name in self._manifest() or any(fnmatch.fnmatchcase(name, pat) for pat in self.owned)

    def _manifest(self) -> set[str]:
        try:
            names = json.loads((self.path / MANIFEST).read_text())
        except (OSError, ValueError):
            return set()
        if not isinstance(names, list):
            return set()
        return {n for n in names if isinstance(n, str) and "/" not in n and n != MANIFEST}

    def owned_files(self) -> list[Path]:
        """railmj's files of this kind now in the folder."""
        return sorted(p for p in self.path.iterdir() if p.is_file() and self._is_owned(p.name))

    def clear(self, keep: Iterable[str] = ()) -> None:
        """Remove railmj's files of this kind (the summary first), except ``keep``."""
        keep = set(keep)
        if SUMMARY not in keep:
            (self.path / SUMMARY).unlink(missing_ok=True)
        for p in self.owned_files():
            if p.name not in keep:
                p.unlink(missing_ok=True)
        (self.path / MANIFEST).unlink(missing_ok=True)

    def commit(self, files: Mapping[str, Callable[[Path], None]]) -> dict[str, Path]:
        """Write a complete set of files: ``{name: write(tmp_path)}``. The old summary
        is removed first, stale owned files that are not in ``files`` are removed, and
        ``summary.json`` (if given) is written last."""
        if not self._opened:
            raise OutputError(f"{self.what} {str(self.path)!r} was not opened")
        self._created = []  # it holds results now: keep it
        (self.path / SUMMARY).unlink(missing_ok=True)
        written = {}
        for name, write in files.items():
            if name != SUMMARY:
                written[name] = atomic_write(self.path / name, write)
        for p in self.owned_files():
            if p.name not in files and p.name != SUMMARY:
                p.unlink(missing_ok=True)
        if SUMMARY in files:
            written[SUMMARY] = atomic_write(self.path / SUMMARY, files[SUMMARY])
        return written

    def _stamps(self) -> dict[str, tuple[int, int, int]]:
        out = {}
        for p in self.path.iterdir():
            if p.is_file() and not p.name.startswith("."):
                st = p.stat()
                out[p.name] = (st.st_ino, st.st_mtime_ns, st.st_size)
        return out

    def keep(self, record: bool = False) -> None:
        """The folder holds results now (written by someone else, e.g. the optimiser):
        do not remove it on closing even if it is empty. With ``record``, the files
        written since the folder was opened (new or changed) are listed in the folder's
        manifest, so that the next fresh job removes them too (:meth:`clear`) whatever
        their names; a user's own files are never listed."""
        self._created = []
        if not record:
            return
        now = self._stamps()
        names = {n for n, st in now.items() if self._before.get(n) != st}
        names |= self._manifest() & set(now)
        write_json(self.path / MANIFEST, sorted(names))


def json_writer(obj) -> Callable[[Path], None]:
    """A writer for :meth:`OutputFolder.commit`: ``obj`` as indented JSON (serialised
    now, so a failure comes before any file is written)."""
    text = json.dumps(_jsonable(obj), indent=2) + "\n"
    return lambda p: p.write_text(text)


def toml_writer(cfg) -> Callable[[Path], None]:
    """A writer for :meth:`OutputFolder.commit`: a config as TOML (serialised now)."""
    text = to_toml(_jsonable(cfg))
    return lambda p: p.write_text(text)


def npz_writer(arrays: Mapping) -> Callable[[Path], None]:
    """A writer for :meth:`OutputFolder.commit`: named arrays as a compressed ``.npz``."""

    def write(p: Path) -> None:
        with p.open("wb") as f:
            np.savez_compressed(f, **{k: np.asarray(v) for k, v in arrays.items()})

    return write


def _open(out) -> tuple[OutputFolder, bool]:
    if isinstance(out, OutputFolder):
        return out, False
    folder = OutputFolder(out, "output folder", RUN_FILES)
    folder.open()
    return folder, True


def save_run(result, out_dir: str | Path | OutputFolder) -> dict[str, Path]:
    """Write ``summary.json``, ``timeseries.npz`` and the resolved ``config.toml``
    (the summary last: its presence marks a complete result)."""
    arrays = {"time": result.time, "track_s": result.track_s}
    for name, v in result.signals.items():
        arrays[name] = v
    for name, v in result.inputs.items():
        arrays[f"input__{name}"] = v
    for name, angle in result.flywheels.items():
        arrays["flywheel__" + name.replace("/", "__")] = angle
    folder, mine = _open(out_dir)
    try:
        files = folder.commit(
            {
                TIMESERIES: npz_writer(arrays),
                CONFIG: toml_writer(result.config),
                SUMMARY: json_writer(result.summary()),
            }
        )
    finally:
        if mine:
            folder.close()
    return {
        "timeseries": files[TIMESERIES],
        "config": files[CONFIG],
        "summary": files[SUMMARY],
    }


def save_frequency_run(summary: Mapping, config: Mapping, out_dir) -> dict[str, Path]:
    """Write a frequency-domain run: ``summary.json`` and the resolved ``config.toml``;
    a stale ``timeseries.npz`` of an earlier time-domain run is removed (the frequency
    method has no time series)."""
    folder, mine = _open(out_dir)
    try:
        files = folder.commit({CONFIG: toml_writer(config), SUMMARY: json_writer(summary)})
    finally:
        if mine:
            folder.close()
    return {"config": files[CONFIG], "summary": files[SUMMARY]}
