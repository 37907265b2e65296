"""`cmake --install` puts a working package (with its models and scenarios) into the
interpreter's site-packages: imported from elsewhere, without FSSIM_DATA_DIR, it finds its
shipped files beside itself and runs the default scenario."""

import os
import pathlib
import subprocess
import sys


def test_installed_package_runs_from_anywhere(tmp_path):
    build = os.environ["FSSIM_BUILD_DIR"]
    cmake = os.environ.get("FSSIM_CMAKE", "cmake")
    dest = tmp_path / "dest"
    env = dict(os.environ, DESTDIR=str(dest))
    subprocess.run([cmake, "--install", build, "--component", "python"], env=env, check=True,
                   capture_output=True)
    [init] = list(dest.rglob("fssim/__init__.py"))
    pkg = init.parent
    assert (pkg / "models" / "fss_marsman_nominal.yaml").is_file()
    assert (pkg / "scenarios" / "default.yaml").is_file()
    assert list(pkg.glob("_fssim*.so"))

    env = {k: v for k, v in os.environ.items() if k not in ("FSSIM_DATA_DIR", "PYTHONPATH")}
    env["PYTHONPATH"] = str(pkg.parent)
    code = ("import fssim, os; print(fssim.__file__); print(fssim.data_dirs()[0]); "
            "r = fssim.run(max_duration=0.5); print(r.scenario.file, r.complete)")
    work = tmp_path / "elsewhere"
    work.mkdir()
    p = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True,
                       text=True, check=True)
    lines = p.stdout.splitlines()
    assert pathlib.Path(lines[0]).parent == pkg
    assert pathlib.Path(lines[1]) == pkg
    assert lines[2] == f"{pkg / 'scenarios' / 'default.yaml'} True"
