"""granmix.io: atomic writes give files the mode of an ordinary ``open()`` under the umask,
never replace a device, and fail with one WriteError naming the target path."""

import errno
import os
import stat

import numpy as np
import pytest

from granmix.io import (
    WriteError,
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_npz,
    atomic_write_stream,
    atomic_write_text,
    file_mode,
    make_folder,
)

WRITERS = {
    "text": lambda p: atomic_write_text(p, "x\n"),
    "json": lambda p: atomic_write_json(p, {"a": [1.0, float("nan")]}),
    "npz": lambda p: atomic_write_npz(p, a=np.arange(3.0)),
    "bytes": lambda p: atomic_write_bytes(p, b"\x89PNG"),
    "stream": lambda p: atomic_write_stream(p, lambda fh: fh.write("a,b\n1,2\n")),
}


def _mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


def test_file_mode_reads_the_umask_without_changing_it(umask):
    assert file_mode() == 0o666 & ~umask
    assert os.umask(umask) == umask  # unchanged by file_mode()


@pytest.mark.parametrize("kind", list(WRITERS))
def test_new_files_get_the_mode_of_open(tmp_path, umask, kind):
    ref = tmp_path / "ref"
    with open(ref, "w"):
        pass
    path = WRITERS[kind](tmp_path / "sub" / f"out.{kind}")
    assert _mode(path) == _mode(ref) == 0o666 & ~umask
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary left


@pytest.mark.parametrize("kind", list(WRITERS))
def test_an_existing_file_keeps_its_mode(tmp_path, umask, kind):
    path = tmp_path / f"out.{kind}"
    path.write_text("old")
    os.chmod(path, 0o640)
    WRITERS[kind](path)
    assert _mode(path) == 0o640 and path.read_bytes() != b"old"


def test_a_device_is_written_in_place_not_replaced():
    atomic_write_text(os.devnull, "discarded\n")
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_a_full_disk_is_one_write_error_naming_the_path():
    with pytest.raises(WriteError) as info:
        atomic_write_text("/dev/full", "x" * 100_000)
    assert info.value.errno == errno.ENOSPC and info.value.filename == "/dev/full"
    assert str(info.value) == "cannot write /dev/full: No space left on device"
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)  # still the device


def test_a_directory_target_is_refused(tmp_path):
    with pytest.raises(WriteError, match="is a directory"):
        atomic_write_json(tmp_path, {})


def test_a_file_in_the_way_of_the_folder(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(WriteError) as info:
        atomic_write_text(tmp_path / "f" / "x.txt", "")
    assert str(info.value) == f"cannot write {tmp_path / 'f' / 'x.txt'}: Not a directory"
    with pytest.raises(WriteError, match="cannot create the folder"):
        make_folder(tmp_path / "f" / "sub")


def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "a.json"
    atomic_write_json(path, {"old": 1})

    def write(fh):
        fh.write(b"{half")
        raise KeyboardInterrupt

    from granmix.io import _atomic

    with pytest.raises(KeyboardInterrupt):
        _atomic(path, write)
    assert path.read_text() == '{\n  "old": 1\n}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_is_permission_denied(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(WriteError) as info:
            atomic_write_text(ro / "x.txt", "")
        assert str(info.value) == f"cannot write {ro / 'x.txt'}: Permission denied"
    finally:
        ro.chmod(0o755)
