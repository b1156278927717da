"""The linux-x64 zip as a user gets it: built, installed from disk into a fresh user repository, enabled, used.

One subprocess (``python -I -S`` whose ``sys.path`` holds only the stdlib, bpy and numpy, so the venv's
scipy, cv2 and drapecap are invisible) installs the zip with ``extensions.package_install_files`` (what
"Install from Disk" runs) into a temporary ``BLENDER_USER_RESOURCES``, imports the Pose2Sim demo calibration
with the installed operator, and disables/re-enables the extension twice. It writes a JSON report that the
tests below check.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest

from drapecap.packaging.build import REPO, build_packages
from drapecap.packaging.extension_cli import validate
from drapecap.packaging.wheels import WheelDownloadError, pins_from_requirements

MODULE = "bl_ext.user_default.drapecap"
CALIBRATION = "calibration/pose2sim_Calib_scene.toml"
PROBE_TIMEOUT_S = 240

PROBE = textwrap.dedent('''
    import json, os, sys, traceback
    site_dir, zip_path, calibration, report_path, take = sys.argv[1:6]
    sys.path.insert(0, site_dir)
    report = {"sys_path": list(sys.path)}

    def save():
        with open(report_path, "w") as fh:
            json.dump(report, fh, indent=1)

    try:
        import bpy, addon_utils
        module = "%(module)s"
        report["user_resources"] = {k: bpy.utils.user_resource(k) for k in ("CONFIG", "SCRIPTS", "EXTENSIONS")}
        report["preloaded"] = sorted(m for m in ("scipy", "cv2", "drapecap") if m in sys.modules)

        def state():
            return {
                "types": sorted(n for n in dir(bpy.types) if n.startswith("DRAPECAP_")),
                "scene_prop": hasattr(bpy.types.Scene, "drapecap"),
                "ops": sorted(dir(bpy.ops.drapecap)),
                "enabled": list(addon_utils.check(module)),
            }

        def import_cameras():
            result = bpy.ops.drapecap.import_cameras(filepath=calibration)
            cams = [o for o in bpy.data.objects if "drapecap_camera" in o]
            return sorted(result), [
                {"name": o["drapecap_camera"], "location": list(o.matrix_world.translation),
                 "K": list(o["drapecap_K"])} for o in sorted(cams, key=lambda o: o.name)
            ]

        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
        report["install"] = sorted(bpy.ops.extensions.package_install_files(
            filepath=zip_path, repo="user_default", enable_on_install=True))
        report["repo_dir"] = next(r.directory for r in bpy.context.preferences.extensions.repos
                                  if r.module == "user_default")
        report["package_file"] = sys.modules[module].__file__
        report["state_enabled"] = state()
        report["import"], report["cameras"] = import_cameras()
        report["scene_calibration_path"] = bpy.context.scene.drapecap.calibration_path
        report["loaded_by_import"] = sorted(m for m in ("scipy", "cv2") if m in sys.modules)

        import numpy as np, scipy, cv2
        from scipy.spatial.transform import Rotation
        report["modules"] = {m.__name__: {"file": m.__file__, "version": m.__version__} for m in (np, scipy, cv2)}
        rv = np.array([0.3, -0.2, 0.5])
        report["rotation_scipy"] = Rotation.from_rotvec(rv).as_matrix().tolist()
        report["rotation_cv2"] = cv2.Rodrigues(rv)[0].tolist()
        report["drapecap_toplevel"] = "drapecap" in sys.modules

        report["cycles"] = []
        for _ in range(2):
            bpy.ops.preferences.addon_disable(module=module)
            disabled = state()
            bpy.ops.preferences.addon_enable(module=module)
            enabled = state()
            result, cams = import_cameras()
            report["cycles"].append({"disabled": disabled, "enabled": enabled, "import": result, "n_cameras": len(cams)})

        # track two frames of a tiny synthetic take with the installed copy's command-line helpers
        import argparse, importlib
        track_cli = importlib.import_module(module + ".cli.track")
        report["track_module"] = track_cli.__file__
        spec = track_cli.resolve_inputs(argparse.Namespace(take=take))
        a, b = track_cli.prepare_scene(spec, "")
        result = bpy.ops.drapecap.track(armature=spec["armature"], body=spec["body"], frame_start=a,
                                        frame_end=a + 1, icp_iterations=2)
        arm = bpy.data.objects[spec["armature"]]
        confidence = []
        for f in (a, a + 1):
            bpy.context.scene.frame_set(f)
            confidence.append(float(arm["drapecap_confidence"]))
        report["track"] = {"result": sorted(result), "frames": [a, a + 1], "confidence": confidence,
                           "thigh_rotated": any(abs(v) > 1e-6 for v in arm.pose.bones["thigh.L"].matrix_basis.to_euler())}
        report["modules_after_tracking"] = {m: sys.modules[m].__file__ for m in ("scipy", "cv2")}
    except Exception:
        report["error"] = traceback.format_exc()
    save()
''') % {"module": MODULE}


@pytest.fixture(scope="module")
def linux_zip(tmp_path_factory) -> Path:
    """The linux-x64 zip, built fresh from this checkout (wheels from the home cache, downloaded once)."""
    try:
        (built,) = build_packages(["linux-x64"], tmp_path_factory.mktemp("dist"))
    except WheelDownloadError as ex:
        pytest.skip(f"the bundled wheels are neither cached nor downloadable (offline?): {ex}")
    return built.path


@pytest.fixture(scope="module")
def probe_site(tmp_path_factory) -> Path:
    """A folder holding only symlinks to this venv's bpy and numpy (Blender's own numpy stands in)."""
    site = tmp_path_factory.mktemp("probe_site")
    for name in ("bpy", "numpy"):
        pkg = Path(importlib.util.find_spec(name).origin).parent
        (site / name).symlink_to(pkg)
        libs = pkg.parent / f"{name}.libs"
        if libs.is_dir():
            (site / libs.name).symlink_to(libs)
    return site


@pytest.fixture(scope="module")
def tiny_take(tmp_path_factory) -> Path:
    """Two frames of a walk without skirt, 160x120 (generated with this checkout's sample_scenes)."""
    from drapecap.sample_scenes import generate_tiny_take

    return generate_tiny_take(tmp_path_factory.mktemp("take") / "walk", motion="walk", frames=2, size=(160, 120),
                              skirt=False, distortion=False, preroll=6)


@pytest.fixture(scope="module")
def installed(linux_zip, probe_site, shared_data, tiny_take, tmp_path_factory) -> dict:
    """The probe's report, plus ``resources`` (the temporary BLENDER_USER_RESOURCES)."""
    tmp = tmp_path_factory.mktemp("installed")
    resources, script, report_path = tmp / "resources", tmp / "probe.py", tmp / "report.json"
    resources.mkdir()
    script.write_text(PROBE, encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("BLENDER_", "PYTHON"))}
    env["BLENDER_USER_RESOURCES"] = str(resources)
    cmd = [sys.executable, "-I", "-S", str(script), str(probe_site), str(linux_zip),
           str(shared_data / CALIBRATION), str(report_path), str(tiny_take)]
    run = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=PROBE_TIMEOUT_S)
    assert report_path.is_file(), f"probe wrote no report (exit {run.returncode}):\n{run.stdout}\n{run.stderr}"
    report = json.loads(report_path.read_text())
    assert "error" not in report, f"probe failed:\n{report['error']}\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}"
    report["resources"] = str(resources)
    return report


def site_packages(report: dict) -> Path:
    """The user repository's wheel site-packages, where Blender unpacks bundled wheels."""
    python = f"python{sys.version_info.major}.{sys.version_info.minor}"  # the probe runs this same Python
    return Path(report["resources"], "extensions", ".local", "lib", python, "site-packages")


class TestLinuxZip:
    def test_listing_has_only_run_time_files(self, linux_zip):
        with zipfile.ZipFile(linux_zip) as zf:
            names = zf.namelist()
        tops = {n.split("/", 1)[0] for n in names}
        assert tops == {"__init__.py", "__main__.py", "README.md", "blender_manifest.toml",
                        "adapters", "addon", "cli", "core", "operators", "wheels"}
        assert not [n for n in names if "__pycache__" in n or n.endswith((".pyc", ".zip", ".blend1"))]

    def test_wheels_are_scipy_per_python_and_opencv_abi3_never_numpy(self, linux_zip):
        pins = pins_from_requirements(REPO / "requirements.txt")
        with zipfile.ZipFile(linux_zip) as zf:
            wheels = sorted(n.split("/", 1)[1] for n in zf.namelist() if n.startswith("wheels/"))
            manifest = tomllib.loads(zf.read("blender_manifest.toml").decode())
        assert [w.split("-")[:3] for w in wheels] == [
            ["opencv_contrib_python_headless", pins["opencv-contrib-python-headless"], "cp37"],
            ["scipy", pins["scipy"], "cp311"],
            ["scipy", pins["scipy"], "cp313"],
        ]
        assert all("x86_64" in w and "linux" in w for w in wheels)
        assert manifest["platforms"] == ["linux-x64"]
        assert manifest["wheels"] == [f"./wheels/{w}" for w in wheels]
        assert manifest["build"]["generated"]["platforms"] == ["linux-x64"]

    def test_validates(self, linux_zip):
        assert "Success" in validate(linux_zip)


class TestInstallFromDisk:
    def test_installed_into_the_temporary_user_repository(self, installed):
        res = Path(installed["resources"])
        assert installed["install"] == ["FINISHED"]
        assert installed["state_enabled"]["enabled"] == [True, True]
        assert Path(installed["repo_dir"]) == res / "extensions" / "user_default"
        assert Path(installed["package_file"]) == res / "extensions" / "user_default" / "drapecap" / "__init__.py"
        for path in installed["user_resources"].values():
            assert Path(path).is_relative_to(res)

    def test_probe_never_saw_the_test_environment(self, installed):
        venv_site = Path(importlib.util.find_spec("scipy").origin).parents[1]
        assert str(venv_site) not in installed["sys_path"]
        assert installed["preloaded"] == []
        assert installed["drapecap_toplevel"] is False


class TestBundledWheels:
    def test_scipy_and_cv2_come_from_the_bundled_wheels(self, installed):
        pins = pins_from_requirements(REPO / "requirements.txt")
        site = site_packages(installed)
        mods = installed["modules"]
        assert Path(mods["scipy"]["file"]) == site / "scipy" / "__init__.py"
        assert Path(mods["cv2"]["file"]) == site / "cv2" / "__init__.py"
        assert mods["scipy"]["version"] == pins["scipy"]
        assert mods["cv2"]["version"] == pins["opencv-contrib-python-headless"].rsplit(".", 1)[0]

    def test_the_extension_itself_loaded_cv2(self, installed):
        assert "cv2" in installed["loaded_by_import"]

    def test_numpy_is_blenders_not_bundled(self, installed):
        assert not Path(installed["modules"]["numpy"]["file"]).is_relative_to(site_packages(installed))
        assert not (site_packages(installed) / "numpy").exists()
        assert installed["modules"]["numpy"]["version"] == np.__version__

    def test_bundled_scipy_and_cv2_agree_on_a_rotation(self, installed):
        rv = np.array([0.3, -0.2, 0.5])
        expected = cv2.Rodrigues(rv)[0]
        np.testing.assert_allclose(installed["rotation_cv2"], expected, rtol=0, atol=1e-15)
        np.testing.assert_allclose(installed["rotation_scipy"], expected, rtol=0, atol=1e-15)


class TestImportCameras:
    def test_pose2sim_demo_rig_from_the_installed_operator(self, installed, shared_data):
        calib = tomllib.loads((shared_data / CALIBRATION).read_text())
        cams = {k: v for k, v in calib.items() if k != "metadata"}
        assert installed["import"] == ["FINISHED"]
        assert installed["scene_calibration_path"] == str((shared_data / CALIBRATION).resolve())
        got = {c["name"]: c for c in installed["cameras"]}
        assert sorted(got) == sorted(v["name"] for v in cams.values())
        for cam in cams.values():
            R = cv2.Rodrigues(np.array(cam["rotation"]))[0]
            centre = -R.T @ np.array(cam["translation"])
            # matrix_world is single precision: ~3 m centres hold about 1e-7 m.
            np.testing.assert_allclose(got[cam["name"]]["location"], centre, rtol=0, atol=1e-6)
            np.testing.assert_array_equal(got[cam["name"]]["K"], np.array(cam["matrix"]).reshape(-1))


class TestTracking:
    def test_tracks_a_tiny_synthetic_take(self, installed):
        track = installed["track"]
        assert track["result"] == ["FINISHED"]
        assert Path(installed["track_module"]).is_relative_to(Path(installed["resources"]))
        assert all(0.0 <= c <= 1.0 for c in track["confidence"]) and track["thigh_rotated"]
        site = Path(installed["resources"]) / "extensions" / ".local"
        for name, path in installed["modules_after_tracking"].items():
            assert Path(path).is_relative_to(site), f"{name} from {path}"


class TestDisableEnable:
    def test_disable_leaves_nothing_and_reenable_works_twice(self, installed):
        full = installed["state_enabled"]
        assert {"DRAPECAP_OT_import_cameras", "DRAPECAP_PT_cameras"} <= set(full["types"])
        assert full["scene_prop"] is True
        assert "import_cameras" in full["ops"]
        assert len(installed["cycles"]) == 2
        for cycle in installed["cycles"]:
            assert cycle["disabled"] == {"types": [], "scene_prop": False, "ops": [], "enabled": [False, False]}
            assert cycle["enabled"] == full
            assert cycle["import"] == ["FINISHED"]
            assert cycle["n_cameras"] == len(installed["cameras"])
