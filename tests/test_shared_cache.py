"""The installation's shared cache (jointlang_kernel/shared_cache.py, written by
``python -m jointlang_kernel.prebuild``): a first kernel reads the parser tables and matplotlib's font
list from it, checked by what lark and matplotlib log about their own caches, and a file another user
could have planted is never read."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from jointlang_kernel import shared_cache
from jointlang_kernel.lang.parser import tables_name
from jointlang_kernel.shared_cache import seed_font_list, trusted

ROOT = Path(__file__).resolve().parents[1]


def _env(**extra: str) -> dict[str, str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def prebuilt(tmp_path_factory) -> Path:
    """A shared cache written by the image build's command."""
    folder = tmp_path_factory.mktemp("image") / "cache"
    done = subprocess.run([sys.executable, "-m", "jointlang_kernel.prebuild", str(folder)], env=_env(),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return folder


def _python(code: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], env=_env(**env), capture_output=True, text=True,
                          timeout=300)


def test_prebuild_writes_the_tables_the_font_list_and_the_bundle_readable_by_all_writable_by_none_else(prebuilt):
    tables = prebuilt / tables_name()
    (font_list,) = (prebuilt / "matplotlib").glob("fontlist-v*.json")
    (bundle,) = prebuilt.glob("meshcat-*.js.gz")
    for path in (tables, font_list, bundle):
        assert stat.S_IMODE(path.stat().st_mode) == 0o644
        assert trusted(path)
    for folder in (prebuilt, prebuilt / "matplotlib"):
        assert stat.S_IMODE(folder.stat().st_mode) == 0o755


def test_a_file_others_may_write_or_replace_is_not_trusted(tmp_path):
    folder = tmp_path / "cache"
    folder.mkdir()
    path = folder / "tables"
    path.write_bytes(b"x")
    path.chmod(0o644)
    assert trusted(path)
    path.chmod(0o664)
    assert not trusted(path)                        # the group may write the file
    path.chmod(0o644)
    folder.chmod(0o777)
    assert not trusted(path)                        # anyone may replace it
    folder.chmod(0o755)
    elsewhere = tmp_path / "open"
    elsewhere.mkdir(mode=0o777)
    elsewhere.chmod(0o777)
    (elsewhere / "planted").write_bytes(b"x")
    (folder / "link").symlink_to(elsewhere / "planted")
    assert not trusted(folder / "link")             # a link to a file in a folder anyone may write
    assert not trusted(folder)                      # not a file
    assert not trusted(folder / "missing")


@pytest.mark.skipif(os.getuid() != 0, reason="giving a file to another user needs root")
def test_a_file_of_another_user_is_not_trusted(tmp_path):
    path = tmp_path / "tables"
    path.write_bytes(b"x")
    path.chmod(0o644)
    os.chown(path, 12345, 12345)
    assert not trusted(path)


def test_a_kernel_reads_the_shared_parser_tables_and_writes_none_of_its_own(prebuilt, tmp_path):
    code = ("import logging, lark; lark.logger.setLevel(logging.DEBUG)\n"
            "from jointlang_kernel.lang.parser import parse; parse('int x = 1;')")
    done = _python(code, JOINTLANG_SHARED_CACHE=str(prebuilt), XDG_CACHE_HOME=str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert f"Loading grammar from cache: {prebuilt / tables_name()}" in done.stderr
    assert not (tmp_path / "jointlang" / tables_name()).exists()


def test_shared_parser_tables_others_may_replace_are_ignored_for_the_users_own(prebuilt, tmp_path):
    planted = tmp_path / "planted"
    planted.mkdir()
    (planted / tables_name()).write_bytes((prebuilt / tables_name()).read_bytes())
    planted.chmod(0o777)
    code = ("import logging, lark; lark.logger.setLevel(logging.DEBUG)\n"
            "from jointlang_kernel.lang.parser import parse; parse('int x = 1;')")
    done = _python(code, JOINTLANG_SHARED_CACHE=str(planted), XDG_CACHE_HOME=str(tmp_path / "user"))
    assert done.returncode == 0, done.stderr
    assert str(planted) not in done.stderr
    assert (tmp_path / "user" / "jointlang" / tables_name()).is_file()


def test_matplotlib_reads_the_copied_font_list_instead_of_scanning_the_fonts(prebuilt, tmp_path):
    home = tmp_path / "mpl"
    seeded = _python("from jointlang_kernel.shared_cache import seed_font_list; seed_font_list()",
                     JOINTLANG_SHARED_CACHE=str(prebuilt), MPLCONFIGDIR=str(home))
    assert seeded.returncode == 0, seeded.stderr
    (font_list,) = (prebuilt / "matplotlib").glob("fontlist-v*.json")
    assert (home / font_list.name).read_bytes() == font_list.read_bytes()
    code = ("import logging; logging.basicConfig(level=logging.DEBUG)\n"
            "import matplotlib.font_manager")
    done = _python(code, MPLCONFIGDIR=str(home))
    assert done.returncode == 0, done.stderr
    assert f"Using fontManager instance from {home / font_list.name}" in done.stderr
    assert "generated new fontManager" not in done.stderr


def test_a_users_own_font_list_is_kept(prebuilt, tmp_path, monkeypatch):
    (font_list,) = (prebuilt / "matplotlib").glob("fontlist-v*.json")
    own = tmp_path / font_list.name
    own.write_text("{}")
    monkeypatch.setenv(shared_cache.ENV_VAR, str(prebuilt))
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path))
    seed_font_list()
    assert own.read_text() == "{}"
    assert [p.name for p in tmp_path.iterdir()] == [font_list.name]   # no copy left half-written


def test_a_font_list_others_may_replace_is_not_copied(prebuilt, tmp_path, monkeypatch):
    planted = tmp_path / "planted"
    (planted / "matplotlib").mkdir(parents=True)
    for path in (prebuilt / "matplotlib").glob("fontlist-v*.json"):
        (planted / "matplotlib" / path.name).write_bytes(path.read_bytes())
    (planted / "matplotlib").chmod(0o777)
    monkeypatch.setenv(shared_cache.ENV_VAR, str(planted))
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
    seed_font_list()
    assert not (tmp_path / "mpl").exists()


def test_without_a_shared_cache_nothing_is_copied(tmp_path, monkeypatch):
    monkeypatch.setenv(shared_cache.ENV_VAR, str(tmp_path / "none"))
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
    seed_font_list()
    assert not (tmp_path / "mpl").exists()


_BUNDLE = ("from jointlang_kernel.viewer.widget import meshcat_bundle, meshcat_bundle_gzip\n"
           "import gzip; assert gzip.decompress(meshcat_bundle_gzip()) == meshcat_bundle()")


def test_a_view_reads_the_shared_compressed_bundle_and_writes_none_of_its_own(prebuilt, tmp_path):
    done = _python(_BUNDLE, JOINTLANG_SHARED_CACHE=str(prebuilt), XDG_CACHE_HOME=str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert not list((tmp_path / "jointlang").glob("meshcat-*"))


def test_a_shared_bundle_others_may_replace_or_cut_short_is_not_served(prebuilt, tmp_path):
    (bundle,) = prebuilt.glob("meshcat-*.js.gz")
    planted = tmp_path / "planted"
    planted.mkdir()
    (planted / bundle.name).write_bytes(b"\x1f\x8b" + b"alert(1)" + bundle.read_bytes()[-4:])
    planted.chmod(0o777)
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / bundle.name).write_bytes(bundle.read_bytes()[:-100])
    for folder in (planted, cut):
        user = tmp_path / f"user-{folder.name}"
        done = _python(_BUNDLE, JOINTLANG_SHARED_CACHE=str(folder), XDG_CACHE_HOME=str(user))
        assert done.returncode == 0, done.stderr
        assert (user / "jointlang" / bundle.name).is_file()     # made and kept in the user's own cache
