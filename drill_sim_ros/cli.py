"""``drill-sim``: offline simulation, the derived model, and bag tools.

    drill-sim simulate CONFIG.yaml --duration S [--record-rate HZ] --out BAGDIR
                       [--summary S.json] [--plot P.png] [--window S] [--compression zstd|none]
    drill-sim params CONFIG.yaml
    drill-sim bag info BAGDIR
    drill-sim bag reindex BAGDIR
    drill-sim sweep SWEEP.yaml --out DIR [--workers N] [--scheduler ADDRESS|local]

Errors in the input are one line on stderr and exit code 2; nothing is written.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from .bag.errors import BagError
from .paramfile import ParamFileError, load_param_file
from .physics import ConfigError, RigConfig, StateError
from .physics.warmup import compile_kernels
from .rig_parameters import RigSettings

EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class UserError(Exception):
    """Bad input: printed as one line, exit code 2."""


def _load_config(path: str, node: str) -> RigConfig:
    try:
        params = load_param_file(path, node_name=node, on_warning=_warn)
        return RigSettings.from_params(params).config  # the node's run-time names are checked too
    except (ParamFileError, ConfigError) as exc:
        raise UserError(f"{path}: {exc}" if isinstance(exc, ConfigError) else str(exc)) from None


def _warn(message: str) -> None:
    print(f"drill-sim: warning: {message}", file=sys.stderr)


def _notice(message: str) -> None:
    print(f"drill-sim: {message}", file=sys.stderr, flush=True)


def _json_safe(value: Any) -> Any:
    """NaN and infinities become null (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def _writable_dir(directory: Path, option: str) -> None:
    """UserError unless a file can be created in ``directory`` (tried, not guessed: the
    permission bits say nothing for root or a read-only mount)."""
    if not directory.is_dir():
        raise UserError(f"{option}: directory {str(directory)!r} does not exist")
    try:
        tempfile.TemporaryFile(dir=directory).close()
    except OSError as exc:
        raise UserError(f"{option}: cannot write in {str(directory)!r} "
                        f"({exc.strerror or exc})") from None


def _writable_file(path: str | None, option: str) -> Path | None:
    if path is None:
        return None
    p = Path(path)
    _writable_dir(p.parent, option)
    if p.is_dir():
        raise UserError(f"{option}: {path!r} is a directory")
    if p.exists() and not os.access(p, os.W_OK):
        raise UserError(f"{option}: {path!r} is not writable")
    return p


def _figure_format(path: Path) -> None:
    """UserError unless matplotlib can write a figure with this file's extension."""
    from matplotlib.figure import Figure

    kinds = Figure().canvas.get_supported_filetypes()
    suffix = path.suffix.lstrip(".").lower()
    if suffix not in kinds:
        what = f"a {path.suffix!r} figure" if path.suffix else f"{str(path)!r} (no extension)"
        raise UserError(f"--plot: cannot draw {what}; use one of "
                        f"{', '.join('.' + k for k in sorted(kinds))}")


def cmd_simulate(args: argparse.Namespace) -> int:
    """Run the offline simulation into a bag; optional summary JSON and figure."""
    from tqdm import tqdm

    from .physics.instruments import instrument_topics
    from .simulate import OutputBag, record_stride, simulate

    config = _load_config(args.config, args.node)
    try:
        record_stride(config, args.record_rate)
        if not (math.isfinite(args.duration) and args.duration > 0):
            raise ConfigError("--duration", f"must be a positive number of seconds, "
                                            f"got {args.duration:g}")
        if not (math.isfinite(args.window) and args.window > 0):
            raise ConfigError("--window", f"must be a positive number of seconds, "
                                          f"got {args.window:g}")
    except ConfigError as exc:
        raise UserError(str(exc)) from None
    out = Path(args.out)
    if out.exists():
        raise UserError(f"--out: {args.out!r} already exists (bags are never overwritten)")
    _writable_dir(out.parent, "--out")
    summary_path = _writable_file(args.summary, "--summary")
    plot_path = _writable_file(args.plot, "--plot")
    if plot_path is not None:
        _figure_format(plot_path)

    try:
        bag = OutputBag(out, compression=args.compression, axial=config.axial is not None,
                        hydraulics=config.hydraulics is not None,
                        motor=config.motor is not None,
                        instruments=instrument_topics(config))
    except BagError as exc:
        raise UserError(f"--out: {exc}") from None
    compile_kernels(config, notice=_notice)
    progress = tqdm(total=args.duration, unit="sim s", disable=not sys.stderr.isatty(),
                    mininterval=0.1, bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s "
                    "[{elapsed}<{remaining}, {rate_fmt}]")
    try:
        result = simulate(config, args.duration, args.record_rate, bag=bag,
                          window=args.window, progress=progress)
    except KeyboardInterrupt:
        progress.close()
        bag.close()
        print(f"drill-sim: interrupted; the bag {args.out!r} holds what was simulated",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except (StateError, BagError, OSError) as exc:  # a diverging state, a full disk
        progress.close()
        reason = " ".join(str(exc).split())
        try:
            bag.close()
            kept = "holds the run up to that point"
        except (BagError, OSError):
            kept = "is incomplete; drill-sim bag reindex repairs what the disk holds"
        print(f"drill-sim: error: {reason}; the bag {args.out!r} {kept}", file=sys.stderr)
        return EXIT_FAILURE
    bag.close()
    summary = {"config": str(args.config), "bag": str(out), **result.summary}
    text = json.dumps(_json_safe(summary), indent=2)
    try:
        if summary_path is not None:
            summary_path.write_text(text + "\n", encoding="utf-8")
        if plot_path is not None:
            from .plots import paper_figure

            paper_figure(result.plot_rows, plot_path, title=f"drill-sim: {args.config}")
            if config.axial is not None:
                from .plots import drilling_figure

                drilling = plot_path.with_name(f"{plot_path.stem}_drilling{plot_path.suffix}")
                drilling_figure(result.plot_rows, drilling, title=f"drill-sim: {args.config}")
    except OSError as exc:  # checked before the run; the disk filled up since
        print(f"drill-sim: error: {exc.filename or args.summary}: {exc.strerror or exc}; the "
              f"bag {args.out!r} is complete", file=sys.stderr)
        return EXIT_FAILURE
    print(format_summary(summary))
    return 0


def format_summary(summary: dict[str, Any]) -> str:
    """A few human lines about a run."""
    m = summary["metrics"]

    def num(v: float | None, fmt: str) -> str:
        return "n/a" if v is None or not math.isfinite(v) else format(v, fmt)

    lines = [
        f"simulated {summary['duration_s']:.1f} s in {summary['wall_time_s']:.2f} s "
        f"({num(summary['real_time_factor'], '.0f')}x real time), "
        f"{summary['messages']} messages -> {summary['bag']}",
        f"window {m['window_start_s']:.1f}-{m['window_end_s']:.1f} s:",
        f"  stick-slip index (max-min)/(2 mean)  {num(m['stick_slip_index'], '.3f')}",
        f"  stick fraction                       {num(m['stick_fraction'], '.3f')}",
        f"  peak bit speed                       {num(m['peak_bit_speed_rad_s'], '.2f')} rad/s "
        f"({num(m['peak_over_top_drive_speed'], '.2f')}x top drive)",
        f"  stick-slip period                    {num(m['period_s'], '.3f')} s",
    ]
    if "rop_m_h" in m:
        lines += [
            f"  rate of penetration                  {num(m['rop_m_h'], '.2f')} m/h "
            f"(on bottom {m['on_bottom_fraction']:.0%} of the window)",
            f"  weight on bit, hook load             {m['wob_n'] / 1e3:.1f} kN, "
            f"{m['hook_load_n'] / 1e3:.1f} kN",
            f"  drilled in the window                {m['drilled_m']:.3f} m",
        ]
    return "\n".join(lines)


AXIAL_UNITS = {"mass": "kg", "axial_stiffness": "N/m", "axial_damping": "N*s/m",
               "contact_radius": "m", "string_mass": "kg", "buoyed_weight": "N",
               "line_stiffness": "N/m", "bit_contact_force": "N", "hole_depth": "m",
               "bit_off_bottom": "m",
               "path": {"md": "m", "inclination": "deg", "azimuth": "deg", "tvd": "m"},
               "wall_contact_force": "N", "hook_load_off_bottom": "N"}
HYDRAULIC_UNITS = {"flow_rate": "m^3/s", "losses": "Pa",
                   "string_loss_coefficient": "Pa*s^1.75/m^5.25",
                   "annulus_loss_coefficient": "Pa*s^1.75/m^5.25",
                   "nozzle_coefficient": "Pa*s^2/m^6", "bore_volume": "m^3",
                   "bulk_modulus": "Pa", "time_constant": "s", "wave_speed": "m/s"}
MOTOR_UNITS = {"no_load_speed": "rad/s", "no_load_rpm": "rev/min",
               "torque_per_pressure": "N*m/Pa", "stall_torque": "N*m",
               "speed_at_max_differential_pressure": "rad/s",
               "stalled_differential_pressure": "Pa"}


def cmd_params(args: argparse.Namespace) -> int:
    """Print the lumped model eqs (1)-(3) give, as JSON."""
    config = _load_config(args.config, args.node)
    static, coulomb = config.friction.torques()
    doc = {
        **config.chain.as_dict(),
        "elements": config.chain.elements,
        "static_torque": static,
        "coulomb_torque": coulomb,
        "stribeck_speed": config.friction.stribeck_speed,
        "stribeck_exponent": config.friction.stribeck_exponent,
        "drive_mode": config.drive.mode,
        "speed_setpoint": config.values["drive.speed_setpoint"],
        "rate_hz": config.rate_hz,
        "substeps_per_step": config.substeps(),
        **({"axial": config.axial.as_dict()} if config.axial is not None else {}),
        **({"hydraulics": config.hydraulics.as_dict()} if config.hydraulics is not None
           else {}),
        **({"motor": config.motor.as_dict(config.hydraulics.flow_rate)}
           if config.motor is not None else {}),
        "units": {"inertia": "kg*m^2", "stiffness": "N*m/rad", "damping": "N*m*s/rad",
                  "ground_damping": "N*m*s/rad", "static_torque": "N*m",
                  "coulomb_torque": "N*m", "stribeck_speed": "rad/s",
                  "speed_setpoint": "rad/s", "rate_hz": "Hz",
                  **({"axial": AXIAL_UNITS} if config.axial is not None else {}),
                  **({"hydraulics": HYDRAULIC_UNITS} if config.hydraulics is not None
                     else {}),
                  **({"motor": MOTOR_UNITS} if config.motor is not None else {})},
    }
    print(json.dumps(doc, indent=2))
    return 0


def cmd_bag(args: argparse.Namespace) -> int:
    """``bag info`` and ``bag reindex``."""
    from .bag import BagError, api

    try:
        if args.bag_command == "info":
            print(api.format_info(api.info(args.bag)))
        else:
            api.reindex(args.bag)
            print(f"reindexed {args.bag}: metadata.yaml rebuilt from its MCAP files")
    except BagError as exc:
        raise UserError(str(exc)) from None
    except BrokenPipeError:  # `drill-sim bag info BAG | head`: main() handles it
        raise
    except OSError as exc:  # a full disk, a file that vanished
        print(f"drill-sim: error: {args.bag}: {exc.strerror or exc}"
              + (f" ({exc.filename})" if exc.filename else ""), file=sys.stderr)
        return EXIT_FAILURE
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """Run (or continue) a sweep of cases into a results directory."""
    from .sweep.run import run_sweep, summary_line
    from .sweep.spec import SweepError

    try:
        outcome = run_sweep(args.sweep, args.out, workers=args.workers,
                            scheduler=args.scheduler, chunk=args.chunk_size, progress=True,
                            notice=_notice)
    except SweepError as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt:
        print(f"drill-sim: interrupted; finished cases are in {args.out!r}, the same command "
              f"continues", file=sys.stderr)
        return EXIT_INTERRUPTED
    if outcome.lost is not None:
        print(f"drill-sim: error: {outcome.lost}; {outcome.meta['cases_done']} of "
              f"{outcome.meta['cases']} cases are in {args.out!r}, the same command "
              f"continues", file=sys.stderr)
        return 1
    print(summary_line(outcome, args.out))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The command-line grammar."""
    parser = argparse.ArgumentParser(prog="drill-sim", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="run a configuration offline into a rosbag2 bag")
    sim.add_argument("config", help="ROS 2 parameter file (rig: ros__parameters: ...)")
    sim.add_argument("--duration", type=float, required=True, help="sim time, s")
    sim.add_argument("--record-rate", type=float, default=100.0,
                     help="bag rate, Hz (divides rate_hz; default 100)")
    sim.add_argument("--out", required=True, help="bag directory to create")
    sim.add_argument("--summary", help="write the metrics as JSON here")
    sim.add_argument("--plot", help="write the paper's figures (Figs 5-9) as one PNG here")
    sim.add_argument("--window", type=float, default=30.0,
                     help="metrics over the last S seconds (at most half the run; default 30)")
    sim.add_argument("--compression", choices=("zstd", "none"), default="zstd",
                     help="MCAP chunk compression (default zstd)")
    sim.add_argument("--node", default="/rig", help="node name in the file (default /rig)")
    sim.set_defaults(func=cmd_simulate)
    par = sub.add_parser("params", help="print the derived lumped model as JSON")
    par.add_argument("config")
    par.add_argument("--node", default="/rig", help="node name in the file (default /rig)")
    par.set_defaults(func=cmd_params)
    bag = sub.add_parser("bag", help="bag tools")
    bag_sub = bag.add_subparsers(dest="bag_command", required=True)
    info = bag_sub.add_parser("info", help="what `ros2 bag info` prints")
    info.add_argument("bag")
    reindex = bag_sub.add_parser("reindex", help="rebuild metadata.yaml from the MCAP files")
    reindex.add_argument("bag")
    bag.set_defaults(func=cmd_bag)
    swp = sub.add_parser("sweep", help="run a grid of cases (a stability map) into DIR")
    swp.add_argument("sweep", help="sweep file (base, duration, axes, ...)")
    swp.add_argument("--out", required=True, help="results directory (re-run to continue)")
    swp.add_argument("--workers", type=int, help="local processes (default: all cores)")
    swp.add_argument("--scheduler", help="'local' (a Dask LocalCluster on 127.0.0.1) or a "
                                         "Dask scheduler address tcp://HOST:PORT")
    swp.add_argument("--chunk-size", type=int, help="cases per task (default: about 8 "
                                                    "tasks per worker, at most 64)")
    swp.set_defaults(func=cmd_sweep)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``drill-sim`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except UserError as exc:
        print(f"drill-sim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `drill-sim params X | head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
