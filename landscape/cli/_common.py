"""What several commands share: tables, the common options, and their checks."""
from __future__ import annotations

import argparse
import contextlib
import os
import sys

from landscape.errors import InputError
from landscape.parallel import default_workers
from landscape.settings import HoppingSettings, MinimiserSettings, SurveySettings, check_seed


def format_table(headers: list[str], rows: list[list]) -> str:
    """Right-aligned columns under a dashed rule; floats with six decimals."""
    cells = [[str(h) for h in headers]] + [[cell(v) for v in row] for row in rows]
    widths = [max(len(r[k]) for r in cells) for k in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def cell(v) -> str:
    if isinstance(v, float):
        text = f"{v:.6f}"
        return text[1:] if text.startswith("-") and not text.strip("-0.") else text  # no "-0.000000"
    return str(v)


def progress_wanted(args) -> bool:
    """A progress bar only on a terminal and without --quiet."""
    return not getattr(args, "quiet", False) and sys.stderr.isatty()


@contextlib.contextmanager
def progress_bar(args, total: int, unit: str, desc: str):
    """A tqdm bar on stderr (only on a terminal, not with --quiet); yields tick(k), k more done,
    or None when there is no bar."""
    if not progress_wanted(args):
        yield None
        return
    from tqdm import tqdm
    bar = tqdm(total=total, unit=unit, desc=desc, leave=False)
    try:
        yield lambda k: bar.update(min(k, bar.total - bar.n))
    finally:
        bar.close()


def add_workers(p, scheduler: bool = False):
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: all cores); never changes the result")
    if scheduler:
        p.add_argument("--scheduler", default=None,
                       help="tcp://HOST:PORT of a Dask scheduler to run the tasks on (default: "
                            "$DASK_SCHEDULER_ADDRESS, else local processes); never changes the result")


def workers(args) -> int:
    """The --workers count; also points the parallel seam at --scheduler when given."""
    from landscape.parallel import use_scheduler
    if getattr(args, "scheduler", None):
        use_scheduler(args.scheduler)
    w = getattr(args, "workers", None)
    if w is not None and w < 1:
        raise InputError(f"--workers must be at least 1, got {w}")
    cores = default_workers()
    if w is not None and w > cores and not getattr(args, "scheduler", None):
        # more processes than cores only add forks and memory (the result is the same)
        print(f"note: --workers {w} is more than the {cores} cores here; using {cores}", file=sys.stderr)
        return cores
    return w or cores


def add_seed(p, default: int = 0):
    p.add_argument("--seed", type=int, default=default,
                   help=f"seed of every random draw, 0..2^63-1 (default {default})")


def seed(args) -> int:
    return check_seed(args.seed)


def add_selection(p, composition_help: str = "one or a comma list, e.g. 3S3L,2S4L (default: all)"):
    p.add_argument("--n", type=int, default=None, help="only clusters of this size N")
    p.add_argument("--composition", default=None, help=composition_help)


def check_figure_path(path: str | None, option: str) -> None:
    """A figure file name matplotlib can write: .png, .svg or .pdf, in a folder that exists."""
    if path and not path.lower().endswith((".png", ".svg", ".pdf")):
        raise InputError(f"{option} must end in .png, .svg or .pdf, got {path!r}")
    if path and os.path.dirname(path) and not os.path.isdir(os.path.dirname(path)):
        raise InputError(f"{option}: no such folder {os.path.dirname(path)!r}")


def add_quiet(p):
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def add_hopping_options(p):
    """The completeness check's options: its budget, the basin hopping, the quenches."""
    d, s = HoppingSettings, SurveySettings
    p.add_argument("--effort", type=float, default=s.effort,
                   help=f"trials of basin hopping and of the random quenches per catalogued minimum of the "
                        f"composition, at least {s.MIN_TRIALS} each (default {s.effort:g})")
    p.add_argument("--steps", type=int, default=None, help="basin-hopping steps per chain (default: from --effort)")
    p.add_argument("--quenches", type=int, default=None,
                   help="random quenches per composition, the second search (default: from --effort; 0 = none)")
    p.add_argument("--packing", type=float, default=s.packing,
                   help=f"area fraction of the quenches' random box (default {s.packing})")
    p.add_argument("--perturbations", type=int, default=s.perturbations,
                   help=f"the neighbourhood survey, the third search: displaced copies of each catalogued "
                        f"minimum, and of each new one in turn (default {s.perturbations}; 0 = none)")
    p.add_argument("--perturbation-step", type=float, default=s.perturbation_step,
                   help=f"std of the survey's Gaussian displacement of each bubble, sigma_LL "
                        f"(default {s.perturbation_step})")
    p.add_argument("--perturbation-pull", type=float, default=s.perturbation_pull,
                   help=f"centroid pull of the survey's copies before their tight minimisation, "
                        f"eps_LL/sigma_LL^2 (default {s.perturbation_pull:g}: none; --pull is the other searches')")
    p.add_argument("--mode-amplitudes", type=amplitudes, default=s.mode_amplitudes, metavar="A,A,...",
                   help="lengths of the survey's displacements of each minimum along each of its normal modes, "
                        "both ways, sigma_LL for the (12,6) well, scaled to the potential's well (default "
                        + ",".join(f"{a:g}" for a in s.mode_amplitudes) + "; 0 = none)")
    p.add_argument("--newton-from", type=float, default=s.newton_from,
                   help=f"max|grad| at which the check's trials hand over from L-BFGS to Newton polish "
                        f"(default {s.newton_from:g}; the catalogue's minimiser: {MinimiserSettings.newton_from:g}; "
                        "with --pull 0 the random quenches run faster at the latter)")
    p.add_argument("--chains", type=int, default=d.chains,
                   help=f"independent chains per composition (default {d.chains})")
    add_seed(p, d.seed)
    p.add_argument("--step-size", type=float, default=d.step_size,
                   help=f"std of the Gaussian displacement, sigma_LL (default {d.step_size})")
    p.add_argument("--temperature", type=float, default=d.temperature,
                   help=f"Metropolis temperature, eps_LL (default {d.temperature})")
    p.add_argument("--swap", type=float, default=d.swap_probability,
                   help=f"probability of an S<->L swap move (default {d.swap_probability})")
    p.add_argument("--pull", type=float, default=d.pull,
                   help=f"centroid pull before each tight minimisation, eps_LL/sigma_LL^2 (default {d.pull}; 0 = none)")


def amplitudes(text: str) -> tuple:
    """'0.6,1.2' -> (0.6, 1.2); '0' or 'none' -> () (SurveySettings checks each value)."""
    if text.strip().lower() in ("0", "none", ""):
        return ()
    try:
        return tuple(float(t) for t in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {text!r}") from None


def hopping_settings(args) -> HoppingSettings:
    """The chains' settings (a check replaces `steps` per composition: SurveySettings.steps_for)."""
    return HoppingSettings(args.steps or HoppingSettings.steps, args.chains, args.step_size, args.temperature,
                           args.swap, args.pull, args.seed)


def survey_settings(args) -> SurveySettings:
    return SurveySettings(effort=args.effort, steps=args.steps, quenches=args.quenches, packing=args.packing,
                          perturbations=args.perturbations, perturbation_step=args.perturbation_step,
                          perturbation_pull=args.perturbation_pull, newton_from=args.newton_from,
                          mode_amplitudes=args.mode_amplitudes)


def counts_table(catalog) -> str:
    """Clusters per composition by contact class, the extra same-label variants, and how many of
    the minima (clusters and variants) growth did not find: first found by basin hopping, only by
    the random quenches, only by the neighbourhood survey, by a transition-state search (`clusters
    connect`), or added by `clusters identify --add`."""
    from landscape.model.records import count_rows
    return format_table(*count_rows(catalog))

