"""Builds granmix's Python module with the project's own CMake build (no second build
system): configures with the interpreter running pip, builds the `_granmix` target and
puts it beside python/granmix/__init__.py in the wheel. See pyproject.toml."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(granmix VERSION ([0-9.]+)", text).group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        # GRANMIX_PIP_BUILD_DIR: reuse one CMake tree across installs (tests); default per build.
        build = Path(os.environ.get("GRANMIX_PIP_BUILD_DIR", Path(self.build_temp).resolve() / "cmake"))
        build.mkdir(parents=True, exist_ok=True)
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        f"-DPython3_EXECUTABLE={sys.executable}", "-DGRANMIX_BUILD_TESTS=OFF",
                        "-DGRANMIX_BUILD_BENCH=OFF", "-DGRANMIX_BUILD_APPS=OFF", "-DGRANMIX_BUILD_PYTHON=ON"],
                       check=True)
        jobs = str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build), "--target", "_granmix", "-j", jobs], check=True)
        built = next((build / "python" / "granmix").glob("_granmix*.so"))
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)


setup(
    version=project_version(),
    packages=["granmix"],
    package_dir={"granmix": "python/granmix"},
    ext_modules=[CMakeExtension("granmix._granmix")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
