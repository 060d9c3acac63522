"""The console script leaves MuJoCo's OpenGL unloaded for commands that draw nothing, and only for them."""

import os
import subprocess
import sys

from bondbench.compare.console import gl_backend


def test_commands_that_draw_nothing_disable_opengl():
    for argv in (["run", "truck"], ["validate"], ["bench", "--drive"], ["drive", "loader"], ["sweep", "x.toml"], []):
        assert gl_backend(argv, {}) == "disable", argv


def test_render_and_a_chosen_backend_are_left_alone():
    assert gl_backend(["render", "loader_turn"], {}) is None
    assert gl_backend(["run", "truck"], {"MUJOCO_GL": "egl"}) is None
    assert gl_backend(["run", "truck"], {"MUJOCO_GL": ""}) is None


def test_the_installed_script_runs_without_opengl_loaded():
    code = (
        "import sys\nfrom bondbench.compare.console import main\nsys.argv = ['bondbench', 'scenarios']\n"
        "assert main() == 0\nprint('loaded:', *(m for m in ('glfw', 'mujoco.egl') if m in sys.modules))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0 and proc.stdout.splitlines()[-1] == "loaded:", proc.stdout + proc.stderr
