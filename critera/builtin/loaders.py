"""Built-in file loaders: robot TOML files and MAPLE trajectory files."""

from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Loader


def _robot(path):
    from critera.model.robot import load_robot

    return load_robot(path)


def _maple(path):
    from critera.model.loaders import load_trajectory_file

    return load_trajectory_file(path)


@hookimpl
def register_loaders(register):
    register(Loader("toml-robot", "robot", (".toml",), _robot, "robot geometry in TOML (SPEC §4.3)"))
    register(Loader("maple-trajectory", "trajectory", (".mpl", ".maple", ".txt"), _maple,
                    "MAPLE-style tool path x y z p t as functions of T (SPEC §4.2)"))
