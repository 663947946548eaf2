"""`make colcon-check`'s isolated interpreter (tools/install_space_python.py) sees the install
space and the venv's third-party packages, never the source tree nor the venv's editable install
of this repository: a module that colcon did not install is missing there, as on an apt machine.
On fake install spaces; no colcon build, no ROS started."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
RUNNER = REPO / "tools" / "install_space_python.py"
VENV = Path(sys.prefix)
PYVER = f"python{sys.version_info.major}.{sys.version_info.minor}"


def fake_install(tmp_path: Path, modules: dict[str, str]) -> Path:
    """An install space whose site-packages holds `modules` (relative path -> text)."""
    site = tmp_path / "ws" / "install" / "lib" / PYVER / "site-packages"
    for rel, text in modules.items():
        (site / rel).parent.mkdir(parents=True, exist_ok=True)
        (site / rel).write_text(text)
    return tmp_path / "ws" / "install"


def iso(install: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-I", "-S", str(RUNNER), str(install), str(VENV), str(REPO), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=cwd)


def test_an_installed_module_runs_and_a_source_only_one_is_missing(tmp_path):
    install = fake_install(tmp_path, {"regrasp_fake/__init__.py": "VALUE = 42\n"})
    exe = tmp_path / "exe.py"
    exe.write_text(
        "import sys, regrasp_fake, yaml\n"  # yaml: a third-party package of the venv
        "print('fake', regrasp_fake.VALUE)\n"
        "try:\n"
        "    import regrasp_common\n"  # only the editable install has it
        "except ModuleNotFoundError:\n"
        "    print('no regrasp_common')\n"
        "else:\n"
        "    print('regrasp_common from', regrasp_common.__file__)\n"
    )
    # cwd in the repository: not on sys.path either (-I)
    out = iso(install, "run", str(exe), cwd=REPO / "src" / "regrasp_common")
    assert out.returncode == 0, out.stderr
    assert "fake 42" in out.stdout
    assert "no regrasp_common" in out.stdout, out.stdout


def test_import_mode_names_each_module_of_src_that_is_not_installed(tmp_path):
    src = tmp_path / "src"
    (src / "regrasp_a" / "regrasp_a").mkdir(parents=True)
    (src / "regrasp_a" / "package.xml").write_text("")
    (src / "regrasp_a" / "setup.py").write_text("")
    (src / "regrasp_a" / "regrasp_a" / "__init__.py").write_text("")
    (src / "regrasp_a" / "regrasp_a" / "kept.py").write_text("")
    (src / "regrasp_a" / "regrasp_a" / "left_out.py").write_text("")
    install = fake_install(tmp_path, {"regrasp_a/__init__.py": "", "regrasp_a/kept.py": "X = 1\n"})
    out = iso(install, "import", str(src), cwd=tmp_path)
    assert out.returncode == 1
    assert "not installed: regrasp_a.left_out" in out.stderr
    assert "regrasp_a.kept" not in out.stderr
    # with it installed, all is well
    (install / "lib" / PYVER / "site-packages" / "regrasp_a" / "left_out.py").write_text("")
    out = iso(install, "import", str(src), cwd=tmp_path)
    assert out.returncode == 0, out.stderr


def test_an_installed_module_that_fails_to_import_fails_the_check(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    install = fake_install(tmp_path, {"regrasp_b/__init__.py": "import regrasp_common\n"})
    out = iso(install, "import", str(src), cwd=tmp_path)
    assert out.returncode == 1
    assert "import regrasp_b: ModuleNotFoundError" in out.stderr


def test_refuses_to_run_without_isolation(tmp_path):
    out = subprocess.run(
        [sys.executable, str(RUNNER), str(tmp_path), str(VENV), str(REPO), "import", "x"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode != 0 and "python -I -S" in out.stderr
