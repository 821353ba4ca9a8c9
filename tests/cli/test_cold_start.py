"""A cold start of the command line that only prints (``--version``, ``--help``, a
command's ``--help``) imports none of the heavy libraries: sympy, numpy, lark, matplotlib,
dask, rich (each costs tenths of a second; the model, the solver and the report are
imported by the command that needs them, when it runs)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("sympy", "numpy", "lark", "matplotlib", "dask", "rich", "scipy")

# runs ``python -m critera ARGS`` in this process (runpy, as -m does) and prints the heavy
# modules it imported on stderr's last line, as JSON
DRIVER = """
import json, runpy, sys
args = json.loads(sys.argv[1])
sys.argv = ["critera", *args]
try:
    runpy.run_module("critera", run_name="__main__", alter_sys=True)
    code = 0
except SystemExit as exc:
    code = exc.code
heavy = sorted(m for m in sys.modules if m.split(".")[0] in %r)
print(json.dumps({"code": code, "heavy": heavy}), file=sys.stderr)
""" % (list(HEAVY),)


def _run(args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    r = subprocess.run([sys.executable, "-c", DRIVER, json.dumps(args)], capture_output=True,
                       text=True, cwd=ROOT, env=env, timeout=120)
    return r, json.loads(r.stderr.strip().splitlines()[-1])


@pytest.mark.parametrize("args", [["--version"], ["-V"], ["--help"], ["solve", "--help"],
                                  ["verify", "--help"], ["map", "--help"], ["place", "--help"],
                                  ["show", "--help"], ["export", "linuxcnc", "--help"]])
def test_printing_commands_import_no_heavy_library(args):
    r, seen = _run(args)
    assert seen["code"] == 0, r.stderr
    assert seen["heavy"] == [], seen["heavy"]
    assert r.stdout.strip()


def test_python_m_critera_version_imports_no_sympy_nor_numpy():
    """The same through ``python -X importtime -m critera --version``, as a user runs it."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    for args in (["--version"], ["--help"]):
        r = subprocess.run([sys.executable, "-X", "importtime", "-m", "critera", *args],
                           capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)
        assert r.returncode == 0, r.stderr
        imported = {line.rsplit("|", 1)[-1].strip() for line in r.stderr.splitlines()
                    if line.startswith("import time:")}
        assert "critera.cli" in imported  # the listing is read right
        assert not {m for m in imported if m.split(".")[0] in HEAVY}, args


def test_the_smooth_laws_of_the_command_line_are_the_models():
    """critera.cli.solving writes the choices of --smooth-law out (so that --help needs no
    model); they must be the model's."""
    from critera.cli import solving
    from critera.model.problem import SMOOTH_LAWS

    assert solving.SMOOTH_LAWS == SMOOTH_LAWS
    (opt,) = [p for p in solving.solve.params if p.name == "smooth_law"]
    assert tuple(opt.type.choices) == SMOOTH_LAWS


#: what a pose solve never needs: the CL data readers (APT/CLDATA, CSV poses), the
#: other commands, the program verifier, maps, placement, plots, Dask, rich (--quiet)
NOT_FOR_A_POSE = ("critera.model.cldata", "critera.model.apt_files", "critera.model.apt_cam",
                  "critera.model.apt_arcs", "critera.model.pose_csv_files",
                  "critera.cli.files", "critera.cli.maps", "critera.cli.placing",
                  "critera.cli.verifying", "critera.cli.views", "critera.cli.exporting",
                  "critera.verify", "critera.mapping", "critera.placement_search",
                  "critera.report.pose_plot", "critera.report.plots")


def _loaded(names, roots=("matplotlib", "dask", "distributed", "rich")):
    return sorted(m for m in names if m in NOT_FOR_A_POSE or m.split(".")[0] in roots
                  or any(m.startswith(p + ".") for p in NOT_FOR_A_POSE))


def test_a_quiet_pose_solve_imports_only_what_it_needs(tmp_path):
    """``critera solve pose.toml --quiet`` (and with ``--json``) imports no other command's
    module, no CL data reader, no verifier, map, placement, plot, Dask nor rich."""
    DRIVER_ALL = DRIVER.replace("m.split(\".\")[0] in %r" % (list(HEAVY),), "True")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    for extra in ([], ["--json", str(tmp_path / "pose.json")]):
        args = ["solve", "examples/paper/pose.toml", "--quiet", *extra]
        r = subprocess.run([sys.executable, "-c", DRIVER_ALL, json.dumps(args)], capture_output=True,
                           text=True, cwd=ROOT, env=env, timeout=300)
        seen = json.loads(r.stderr.strip().splitlines()[-1])
        assert seen["code"] == 0, r.stderr
        assert "critera.solver.pose" in seen["heavy"] and "numpy" in seen["heavy"]  # read right
        assert _loaded(seen["heavy"]) == [], extra


@pytest.mark.parametrize("extra", [[], ["--json", "pose.json"]])
def test_a_pose_solve_with_a_warm_cache_imports_no_sympy(tmp_path, extra):
    """The second ``critera solve pose.toml --quiet`` with the same cache imports neither
    sympy nor lark (the criterion, its domain conditions and the pose's angles are read
    from the cache); the first, with an empty cache, parses with them, and both print the
    same JSON (timing left out); ``CRITERA_CACHE=off`` parses every time, the same again.
    None imports numpy.random or numpy.ma."""
    DRIVER_ALL = DRIVER.replace("m.split(\".\")[0] in %r" % (list(HEAVY),), "True")
    env = dict(os.environ, CRITERA_CACHE=str(tmp_path / "cache"))
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    outs = []
    for run, cache in enumerate((str(tmp_path / "cache"), str(tmp_path / "cache"), "off")):
        args = ["solve", "examples/paper/pose.toml", "--quiet",
                *[str(tmp_path / f"{run}-{e}") if e.endswith(".json") else e for e in extra]]
        r = subprocess.run([sys.executable, "-c", DRIVER_ALL, json.dumps(args)],
                           capture_output=True, text=True, cwd=ROOT,
                           env=dict(env, CRITERA_CACHE=cache), timeout=300)
        seen = json.loads(r.stderr.strip().splitlines()[-1])
        assert seen["code"] == 0, r.stderr
        assert "critera.solver.pose" in seen["heavy"]  # the listing is read right
        heavy = {m.split(".")[0] for m in seen["heavy"]} & {"sympy", "lark", "mpmath"}
        assert heavy == (set() if run == 1 else {"sympy", "lark", "mpmath"}), (run, heavy)
        # nor numpy's random and masked-array packages (the kernel's checks draw their own)
        assert [m for m in seen["heavy"] if m.split(".")[:2] in (["numpy", "random"],
                                                                ["numpy", "ma"])] == []
        if extra:
            out = json.loads((tmp_path / f"{run}-pose.json").read_text())
            out.pop("elapsed_s", None)
            out["provenance"].pop("command", None)
            outs.append(out)
    if extra:
        assert outs[0] == outs[1] == outs[2]


def test_every_command_is_in_its_module():
    """The lazy group's table (critera.cli.common.COMMAND_MODULES) names every command
    and the module that defines it, and no module defines a command it does not name."""
    import importlib

    from critera.cli.common import COMMAND_MODULES, main

    for module in set(COMMAND_MODULES.values()):
        importlib.import_module(f"critera.cli.{module}")
    assert sorted(main.commands) == sorted(COMMAND_MODULES)
    for name, module in COMMAND_MODULES.items():
        assert main.commands[name].callback.__module__ == f"critera.cli.{module}", name



@pytest.mark.parametrize("kernel_env", [None, "numpy", "nonsense"])
def test_version_without_click_prints_what_click_prints(kernel_env):
    """``python -m critera --version`` answers without click (critera.cli.run), with the
    very text of the click group's ``--version``, the bounding line included."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("CRITERA_KERNEL", None)
    if kernel_env is not None:
        env["CRITERA_KERNEL"] = kernel_env
    fast = ("import runpy, sys; sys.argv = ['critera', '--version']\n"
            "try:\n    runpy.run_module('critera', run_name='__main__', alter_sys=True)\n"
            "except SystemExit as exc:\n    assert not exc.code\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'click'), file=sys.stderr)")
    group = ("import sys; from critera.cli.common import main\n"
             "main(['--version'], prog_name='critera')")
    outs = []
    for code in (fast, group):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           cwd=ROOT, env=env, timeout=120)
        assert r.returncode == 0, r.stderr
        outs.append(r)
    assert outs[0].stderr.strip() == "[]"  # no click
    assert outs[0].stdout == outs[1].stdout
    assert outs[0].stdout.startswith("critera, version ")
    assert "\nbounding: " + ("numpy" if kernel_env == "numpy" else "") in outs[0].stdout


def test_a_pose_solve_with_the_arb_plugin_not_selected_imports_no_flint(tmp_path):
    """The critera-arb plugin registers its backend by its builder: a pose solve with a
    warm cache (sympy, which imports python-flint, not needed) that does not select it
    loads the plugin but imports neither python-flint nor the backend's module;
    ``--backend arb`` imports both (the listing is read right)."""
    from importlib import metadata

    if not any(ep.name == "arb" for ep in metadata.entry_points(group="critera")):
        pytest.skip("the critera-arb plugin is not installed")
    DRIVER_ALL = DRIVER.replace("m.split(\".\")[0] in %r" % (list(HEAVY),), "True")
    env = dict(os.environ, CRITERA_CACHE=str(tmp_path / "cache"))
    env.pop("CRITERA_PLUGINS", None)
    # this tree's plugin before the installed one's
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "plugins" / "critera-arb"),
                                         env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    for extra, built in (([], None), ([], False), (["--backend", "arb"], True)):
        args = ["solve", "examples/paper/pose.toml", "--quiet", *extra]
        r = subprocess.run([sys.executable, "-c", DRIVER_ALL, json.dumps(args)],
                           capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
        seen = json.loads(r.stderr.strip().splitlines()[-1])
        assert seen["code"] == 0, r.stderr
        assert "critera_arb" in seen["heavy"] and "critera.solver.pose" in seen["heavy"]
        if built is None:  # the first run, which fills the cache
            continue
        assert ("flint" in seen["heavy"]) is built, extra
        assert ("critera_arb.balls" in seen["heavy"]) is built, extra
