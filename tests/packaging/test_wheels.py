"""packaging/wheels.py: requirement pins, wheel-name tag matching, cache lookup, pip command, METADATA check."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import pytest

import drapecap.packaging.wheels as wheels_module

from drapecap.packaging.platforms import PLATFORMS, PYTHONS
from drapecap.packaging.wheels import (
    BUNDLED, WheelDownloadError, WheelName, cache_root, cached_wheels, ensure_wheels, normalize,
    pins_from_requirements, pip_download_command, unbundled_requirements,
)

SCIPY_311 = "scipy-1.17.1-cp311-cp311-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl"
SCIPY_313 = "scipy-1.17.1-cp313-cp313-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl"
OPENCV = "opencv_contrib_python_headless-4.11.0.86-cp37-abi3-manylinux_2_17_x86_64.manylinux2014_x86_64.whl"
PINS = {"scipy": "1.17.1", "opencv-contrib-python-headless": "4.11.0.86"}


class TestNormalize:
    def test_pep503(self):
        assert normalize("Opencv_Contrib.Python--Headless") == "opencv-contrib-python-headless"


class TestPinsFromRequirements:
    def test_reads_the_bundled_pins(self, tmp_path):
        req = tmp_path / "requirements.txt"
        req.write_text("# c\nbpy==5.0.1\nSciPy == 1.17.1  # pinned\nopencv_contrib_python_headless==4.11.0.86\n")
        assert pins_from_requirements(req) == PINS

    def test_repo_requirements_pin_every_bundled_package(self):
        pins = pins_from_requirements(Path(__file__).resolve().parents[2] / "requirements.txt")
        assert sorted(pins) == sorted(BUNDLED)

    def test_missing_package_names_file_and_package(self, tmp_path):
        req = tmp_path / "requirements.txt"
        req.write_text("scipy==1.17.1\n")
        with pytest.raises(ValueError, match=r"requirements\.txt.*opencv-contrib-python-headless"):
            pins_from_requirements(req)

    def test_unpinned_package_is_an_error(self, tmp_path):
        req = tmp_path / "requirements.txt"
        req.write_text("scipy>=1.17\nopencv-contrib-python-headless==4.11.0.86\n")
        with pytest.raises(ValueError, match=r"'scipy' must be pinned.*'>=1\.17'"):
            pins_from_requirements(req)


class TestWheelName:
    def test_parse_compound_platform_tags(self):
        w = WheelName.parse(SCIPY_311)
        assert (w.dist, w.version, w.python_tags, w.abi_tags) == ("scipy", "1.17.1", ("cp311",), ("cp311",))
        assert w.platform_tags == ("manylinux_2_27_x86_64", "manylinux_2_28_x86_64")

    def test_per_python_wheel_serves_only_its_python(self):
        w = WheelName.parse(SCIPY_311)
        assert w.serves("scipy", "1.17.1", "cp311")
        assert not w.serves("scipy", "1.17.1", "cp313")
        assert not w.serves("scipy", "1.17.0", "cp311")

    def test_stable_abi_serves_later_pythons_only(self):
        w = WheelName.parse(OPENCV)
        assert all(w.serves("opencv-contrib-python-headless", "4.11.0.86", cp) for _, cp in PYTHONS)
        assert not w.serves("opencv-contrib-python-headless", "4.11.0.86", "cp36")

    def test_bad_names(self):
        with pytest.raises(ValueError, match="no .whl suffix"):
            WheelName.parse("scipy-1.17.1.tar.gz")
        with pytest.raises(ValueError, match="found 3"):
            WheelName.parse("scipy-1.17.1-any.whl")


class TestCacheRoot:
    def test_xdg_then_home(self, monkeypatch, tmp_path):
        monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
        assert cache_root() == tmp_path / "drapecap-wheels"
        monkeypatch.delenv("XDG_CACHE_HOME")
        monkeypatch.setenv("HOME", str(tmp_path / "home"))
        assert cache_root() == tmp_path / "home" / ".cache" / "drapecap-wheels"


class TestCachedWheels:
    def test_finds_each_pin_for_each_python(self, tmp_path):
        for name in (SCIPY_311, SCIPY_313, OPENCV, "scipy-1.16.0-cp311-cp311-manylinux_2_28_x86_64.whl"):
            (tmp_path / name).touch()
        assert [p.name for p in cached_wheels(tmp_path, PINS, "cp311")] == [SCIPY_311, OPENCV]
        assert [p.name for p in cached_wheels(tmp_path, PINS, "cp313")] == [SCIPY_313, OPENCV]

    def test_missing_pin_means_not_cached(self, tmp_path):
        (tmp_path / SCIPY_311).touch()
        assert cached_wheels(tmp_path, PINS, "cp311") is None
        assert cached_wheels(tmp_path / "absent", PINS, "cp311") is None


class TestPipDownloadCommand:
    def test_binary_only_no_deps_one_platform_and_python(self, tmp_path):
        cmd = pip_download_command(PLATFORMS["linux-x64"], "3.13", "cp313", PINS, tmp_path)
        joined = " ".join(cmd)
        assert cmd[1:4] == ["-m", "pip", "download"]
        for part in ("--only-binary=:all:", "--no-deps", "--implementation cp", "--python-version 3.13",
                     "--abi cp313", "--platform manylinux_2_28_x86_64", "--platform manylinux2014_x86_64",
                     f"--dest {tmp_path}"):
            assert part in joined
        assert cmd[-2:] == ["scipy==1.17.1", "opencv-contrib-python-headless==4.11.0.86"]
        assert "numpy" not in joined


def _fake_wheel(path: Path, requires: list[str]) -> Path:
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("x-1.0.dist-info/METADATA", "Name: x\n" + "".join(f"Requires-Dist: {r}\n" for r in requires))
    return path


class TestUnbundledRequirements:
    def test_numpy_and_extras_are_fine(self, tmp_path):
        w = _fake_wheel(tmp_path / "x-1.0-py3-none-any.whl",
                        ["numpy<2.7,>=1.26.4", 'pytest>=8; extra == "test"', 'mpmath; extra=="test"'])
        assert unbundled_requirements(w) == []

    def test_other_runtime_dependency_is_reported(self, tmp_path):
        w = _fake_wheel(tmp_path / "x-1.0-py3-none-any.whl", ["numpy", 'pillow>=10; python_version >= "3.9"'])
        assert unbundled_requirements(w) == ['pillow>=10; python_version >= "3.9"']


class TestEnsureWheels:
    def _cache(self, root: Path) -> Path:
        plat = root / "linux-x64"
        plat.mkdir(parents=True)
        for name in (SCIPY_311, SCIPY_313, OPENCV):
            _fake_wheel(plat / name, ["numpy"])
        return plat

    def test_warm_cache_needs_no_pip(self, tmp_path, monkeypatch):
        self._cache(tmp_path)
        monkeypatch.setattr(wheels_module, "_download_into", lambda *a: pytest.fail("pip was called"))
        got = ensure_wheels(PLATFORMS["linux-x64"], PINS, tmp_path)
        assert [p.name for p in got] == sorted([OPENCV, SCIPY_311, SCIPY_313])

    def test_failed_download_is_a_wheel_download_error(self, tmp_path, monkeypatch):
        failed = subprocess.CompletedProcess([], 1, "", "ERROR: network is unreachable")
        monkeypatch.setattr(wheels_module, "_download_into", lambda *a: failed)
        with pytest.raises(WheelDownloadError, match=r"(?s)linux-x64 / Python 3\.11.*network is unreachable"):
            ensure_wheels(PLATFORMS["linux-x64"], PINS, tmp_path)

    def test_corrupt_cached_wheel_names_the_file(self, tmp_path):
        (self._cache(tmp_path) / SCIPY_313).write_bytes(b"truncated")
        with pytest.raises(RuntimeError, match=r"scipy-1\.17\.1-cp313.*corrupt cached wheel"):
            ensure_wheels(PLATFORMS["linux-x64"], PINS, tmp_path)

    def test_unbundled_dependency_is_refused(self, tmp_path):
        _fake_wheel(self._cache(tmp_path) / OPENCV, ["numpy", "pillow"])
        with pytest.raises(RuntimeError, match=r"opencv_contrib.*needs \['pillow'\]"):
            ensure_wheels(PLATFORMS["linux-x64"], PINS, tmp_path)
