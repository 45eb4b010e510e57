import os
import stat

import pytest

from prr3.files import atomic_path, write_text_atomic


def test_write_text_atomic_creates_folder_and_normal_permissions(tmp_path):
    p = write_text_atomic(tmp_path / "sub" / "t.md", "a\nb\n")
    assert p.read_text() == "a\nb\n"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask
    assert sorted(x.name for x in p.parent.iterdir()) == ["t.md"]


def test_failure_leaves_old_file_and_no_temporary(tmp_path):
    p = write_text_atomic(tmp_path / "t.csv", "old\n")
    with pytest.raises(RuntimeError, match="disk full"):
        with atomic_path(p) as tmp:
            tmp.write_text("half")
            raise RuntimeError("disk full")
    assert p.read_text() == "old\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["t.csv"]
