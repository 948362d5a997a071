"""``bag`` command: info, recover, plot and compare wheelleg bags (no rclpy needed).

  python -m wheelleg_bag.bag info BAG          topics, types, counts, duration
  python -m wheelleg_bag.bag recover BAG       rebuild a bag cut short (kill -9)
  python -m wheelleg_bag.bag plot BAG [-o DIR] PNG figures (default BAG/plots)
  python -m wheelleg_bag.bag compare A B       trajectory/torque differences of two runs
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wheelleg_bag.info import format_info
from wheelleg_bag.reader import Bag, BagError


def _info(args: argparse.Namespace) -> int:
    with Bag(args.bag) as bag:
        print(format_info(bag))
    return 0


def _recover(args: argparse.Namespace) -> int:
    from wheelleg_bag.recover import recover

    report = recover(Path(args.bag))
    span = (report.end_ns - report.start_ns) * 1e-9
    print(f"recovered {report.message_count} messages on {report.topic_count} topics "
          f"({span:.2f} s) into {report.mcap_path} + metadata.yaml")
    print(f"read stopped: {report.stop_reason}; cut file kept as {report.cut_path}")
    if report.skipped_messages:
        print(f"skipped {report.skipped_messages} messages whose channel record was lost")
    return 0


def _plot(args: argparse.Namespace) -> int:
    from wheelleg_bag.plot import plot_bag

    bag = Path(args.bag)
    out = Path(args.output) if args.output else (bag.parent if bag.is_file() else bag) / "plots"
    report = plot_bag(bag, out)
    for path in report.written:
        print(f"wrote {path}")
    for name, reason in report.skipped.items():
        print(f"skipped {name}: {reason}")
    return 0 if report.written else 1


def _compare(args: argparse.Namespace) -> int:
    from wheelleg_bag.compare import compare_runs

    print(compare_runs(Path(args.a), Path(args.b)).format())
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; exit code 2 on a bad bag or usage."""
    parser = argparse.ArgumentParser(
        prog="scripts/bag",
        description="Info, recover, plot and compare wheelleg bags (no rclpy needed).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="topics, types, message counts, duration (like ros2 bag info)")
    info.add_argument("bag", help="bag folder or .mcap file")
    info.set_defaults(run=_info)
    rec = sub.add_parser("recover", help="rebuild a readable bag + metadata.yaml from a cut .mcap")
    rec.add_argument("bag", help="bag folder (or its .mcap file); the cut file is kept as .cut")
    rec.set_defaults(run=_recover)
    plot = sub.add_parser("plot", help="PNG figures of a run (cf. the paper's Figs. 4, 6-12)")
    plot.add_argument("bag", help="bag folder or .mcap file")
    plot.add_argument("-o", "--output", help="folder for the PNG files (default BAG/plots)")
    plot.set_defaults(run=_plot)
    cmp = sub.add_parser("compare", help="differences of two runs (e.g. a session and its "
                         "re-simulation) at their common sim-time stamps")
    cmp.add_argument("a", help="first bag")
    cmp.add_argument("b", help="second bag")
    cmp.set_defaults(run=_compare)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (BagError, OSError, ValueError) as exc:
        print(f"bag {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
