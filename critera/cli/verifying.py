"""The command line: verify: a program certified as the controller runs it (the task:
:func:`critera.tasks.verify.run_verify`; the verdict drawn by :class:`VerifyView`)."""

from __future__ import annotations

import sys

import click

from critera.cli.common import handle_errors, main, make_console


@main.command()
@click.argument("program", type=click.Path())
@click.option("--robot", type=click.Path(), default=None, help="The robot file (leg limits, joints).")
@click.option("--problem", "problem_file", type=click.Path(), default=None,
              help="Take the robot, criterion, load and thresholds from a problem file instead.")
@click.option("--criterion", type=click.Path(), default=None,
              help="A criteria file: also bound it on every segment (certified).")
@click.option("--wrench", default=None, metavar="FILE|Fx=…,…|zero",
              help="The load of --criterion: a MAPLE load file, components, or zero.")
@click.option("--det-min", type=float, default=None, help="Singularity threshold on |det M|.")
@click.option("--det-rel-min", type=float, default=None,
              help="Scale-free singularity threshold on |det J_n|.")
@click.option("--accuracy", type=float, default=None,
              help="Width of the criterion's bracket per segment (default: 0.1 % of it).")
@click.option("--post", default="linuxcnc-genhexkins", show_default=True,
              help="The dialect: a post-processor with a reader.")
@click.option("-o", "--json", "json_out", type=click.Path(), default=None,
              help="Write the verdict as JSON (docs/verify.md); '-': standard output.")
@click.option("--plot", "plot_out", type=click.Path(), default=None,
              help="Draw the criterion's certified bounds along the program into OUT.png.")
@click.option("--cl", "cl_file", type=click.Path(), default=None,
              help="Also measure how far the program strays from this CL data (APT or CSV; "
                   "default: the CL data of --problem's trajectory, if any): exit 1 beyond "
                   "--path-tolerance or --axis-tolerance-deg. With a [tool] in --problem, "
                   "the program's tool tip is measured.")
@click.option("--path-tolerance", type=float, default=None,
              help="The largest distance of the tool point from the CL path, in the robot's "
                   "length unit [default: 0.005 mm, 0.0002 in].")
@click.option("--axis-tolerance-deg", type=float, default=None,
              help="The largest angle of the tool axis from the CL path's, degrees "
                   "[default: 0.01].")
@click.option("--from", "from_pose", default=None, metavar='"X Y Z A B C"',
              help="The machine's pose before the program (x y z in the robot's unit, A B C "
                   "in degrees; overrides the robot file's [machine] start): the first move "
                   "is certified from it. Without one only its end pose is.")
@click.option("-q", "--quiet", is_flag=True, help="No summary on the terminal.")
@handle_errors
def verify(program, robot, problem_file, criterion, wrench, det_min, det_rel_min, accuracy,
           post, json_out, plot_out, quiet, cl_file=None, path_tolerance=None,
           axis_tolerance_deg=None, from_pose=None):
    """Certify a program as the controller runs it: every leg within its limits and the
    singularity measure above its threshold at every pose between every two blocks
    (the controller's linear interpolation), and with --criterion a certified bound of
    it on every segment.  Exit codes: 0 all proved, 1 a violation or an undecided
    segment, 2 bad input (docs/verify.md)."""
    from critera.api import default_registry
    from critera.tasks.verify import run_verify

    registry = default_registry()
    sys.exit(run_verify(program, VerifyView(), registry, robot=robot, problem_file=problem_file,
                        criterion=criterion, wrench=wrench, det_min=det_min,
                        det_rel_min=det_rel_min, accuracy=accuracy, post=post,
                        json_out=json_out, plot_out=plot_out, quiet=quiet, cl_file=cl_file,
                        path_tolerance=path_tolerance, axis_tolerance_deg=axis_tolerance_deg,
                        from_pose=from_pose))


class VerifyView:
    """What ``critera verify`` shows: the verdict, the path's distance from the CL path
    (when measured) and the tolerances, on standard output (standard error when the JSON
    goes to standard output)."""

    def verdict(self, result, path, program, prob, to_stderr: bool) -> None:
        from rich.text import Text

        from critera.model.tolerance import COVERS_VERIFY, tolerance_words
        from critera.report.verify_summary import print_verify
        from critera.verify.cl_path_command import print_path

        con = make_console(stderr=to_stderr)
        print_verify(con, result)
        if path is not None:
            print_path(con, path, program)
        con.print(Text(tolerance_words(prob.robot, covers=COVERS_VERIFY),
                       style="yellow" if not prob.robot.has_tolerances else ""))
