"""The kernel cache of ``cosim.models``: one folder per package content, shared by
identical copies (source tree, FMU extractions), new on any change in any file."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from cosim.models.mbs import jit
from cosim.models.rider import kernels

MODELS = Path(jit.__file__).resolve().parents[1]


def _copy_package(dest: Path) -> Path:
    root = dest / "cosim" / "models"
    shutil.copytree(MODELS, root, ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _locator(root: Path):
    func = kernels.contact_wrenches.py_func
    return jit.PackageCacheLocator.from_function(func, str(root / "rider" / "kernels.py"))


def test_identical_copies_share_a_cache_and_a_change_anywhere_makes_a_new_one(
        tmp_path, monkeypatch) -> None:  # fmt: skip
    monkeypatch.setenv("COSIM_NUMBA_CACHE", str(tmp_path / "cache"))
    a, b = _copy_package(tmp_path / "a"), _copy_package(tmp_path / "b")
    la, lb = _locator(a), _locator(b)
    assert la.get_cache_path() == lb.get_cache_path()
    assert la.get_source_stamp() == lb.get_source_stamp() == jit.sources_digest(MODELS)
    assert Path(la.get_cache_path()).relative_to(tmp_path / "cache").parts[1] == "rider"
    # a law edited in another file than the kernel's own: a different cache
    law = b / "rider" / "contacts.py"
    law.write_text(law.read_text() + "\n# edited\n")
    jit.sources_digest.cache_clear()
    lb2 = _locator(b)
    assert lb2.get_source_stamp() != la.get_source_stamp()
    assert lb2.get_cache_path() != la.get_cache_path()


def test_files_outside_the_package_are_left_to_numba(tmp_path) -> None:
    other = tmp_path / "elsewhere" / "k.py"
    other.parent.mkdir()
    other.write_text("x = 1\n")
    assert jit.package_root(other) is None
    assert jit.PackageCacheLocator.from_function(kernels.contact_wrenches.py_func,
                                                 str(other)) is None  # fmt: skip


def test_unwritable_cache_falls_back(tmp_path, monkeypatch) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("COSIM_NUMBA_CACHE", str(blocker / "cache"))
    assert _locator(_copy_package(tmp_path / "a")) is None


def test_old_versions_are_pruned(tmp_path, monkeypatch) -> None:
    cache = tmp_path / "cache"
    for k in range(jit.KEEP_VERSIONS + 3):
        (cache / f"old{k:02d}").mkdir(parents=True)
    monkeypatch.setenv("COSIM_NUMBA_CACHE", str(cache))
    loc = _locator(_copy_package(tmp_path / "a"))
    versions = [d for d in cache.iterdir() if d.is_dir()]
    assert len(versions) == jit.KEEP_VERSIONS
    assert Path(loc.get_cache_path()).parent in versions


@pytest.mark.parametrize("kernel", [kernels.contact_wrenches, kernels.euler_advance])
def test_project_kernels_use_the_package_locator(kernel) -> None:
    impl = kernel._cache._impl
    assert isinstance(impl.locator, jit.PackageCacheLocator)
