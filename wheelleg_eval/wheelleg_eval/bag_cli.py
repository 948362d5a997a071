"""``bag`` command: info, recover, metrics, plot and compare wheelleg bags (no rclpy).

  python -m wheelleg_eval.bag_cli info BAG [--ns NS]          topics, types, counts, duration
  python -m wheelleg_eval.bag_cli recover BAG                 rebuild a bag cut short (kill -9)
  python -m wheelleg_eval.bag_cli metrics BAG [--ns NS] [--json F]  the metrics table(s)
  python -m wheelleg_eval.bag_cli plot BAG [--ns NS] [-o DIR] PNG figures (default BAG/plots)
  python -m wheelleg_eval.bag_cli compare A B [--ns NS] [--ns-b NS]  differences of two runs
  python -m wheelleg_eval.bag_cli video BAG [--out F] [--fps 30] [--camera follow|side|fixed]
                                  [--ns NS] [--gif]      MP4 (or GIF) of the run

``--ns robot2``: the robot in namespace /robot2 of a bag of several robots
(:mod:`wheelleg_bag.robots`). Without it: the bag's only robot; a bag of several gets
one metrics table per robot and a ``Robots:`` line each in info; plot, compare and video
refuse it, naming the robots.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wheelleg_bag.info import format_info
from wheelleg_bag.reader import Bag, BagError
from wheelleg_bag.robots import normalize

NS_HELP = "the robot's namespace (e.g. robot2) in a bag of several robots"


def _info(args: argparse.Namespace) -> int:
    with Bag(args.bag) as bag:
        print(format_info(bag, ns=args.ns))
    return 0


def _metrics(args: argparse.Namespace) -> int:
    from wheelleg_eval.metrics_report import main as metrics_main

    return metrics_main([args.bag] + (["--ns", args.ns] if args.ns else [])
                        + (["--json", args.json] if args.json else []))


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
    from wheelleg_eval.plot import plot_bag

    bag = Path(args.bag)
    out = Path(args.output) if args.output else (bag.parent if bag.is_file() else bag) / "plots"
    if args.ns and not args.output:  # BAG/plots/robot2
        out = out / normalize(args.ns).strip("/").replace("/", "_")
    from wheelleg_common.progress import Progress

    with Progress("plot", unit="figures") as bar:
        def progress(done: int, total: int, what: str) -> None:
            bar.total = total
            bar.update(done, what, force=True)

        report = plot_bag(bag, out, args.ns, progress=progress)
    for path in report.written:
        print(f"wrote {path}")
    for name, reason in report.skipped.items():
        print(f"skipped {name}: {reason}")
    return 0 if report.written else 1


def _video(args: argparse.Namespace) -> int:
    from wheelleg_eval.video import make_video
    from wheelleg_common.params import config_dir
    from wheelleg_common.progress import Progress

    bag = Path(args.bag)
    if args.out:
        out = Path(args.out)
    else:  # BAG/video.mp4, with --ns BAG/video_robot2.mp4
        suffix = "_" + normalize(args.ns).strip("/").replace("/", "_") if args.ns else ""
        out = (bag.parent if bag.is_file() else bag) / f"video{suffix}.mp4"
    from wheelleg_eval.video import bag_boxes, world_boxes

    # the boxes: --world FILE / none, else the bag's /world_description, else sim.yaml
    if args.world == "none":
        boxes, origin = [], "nowhere (--world none)"
    elif args.world:
        boxes, origin = world_boxes(Path(args.world)), args.world
    else:
        boxes = bag_boxes(bag)
        origin = "the bag (/world_description)"
        if boxes is None:
            fallback = config_dir() / "sim.yaml"
            boxes, origin = world_boxes(fallback), f"{fallback} (the bag has no /world_description)"
    with Progress("rendering", unit="frames") as bar:
        def on_frame(k: int, count: int, t: float) -> None:
            bar.total = count
            bar.update(k + 1, f"t = {t:.2f} s")

        report = make_video(bag, out, fps=args.fps, mode=args.camera, ns=args.ns,
                            width=args.width, height=args.height, start=args.start,
                            end=args.end, boxes=boxes, gif=args.gif, renderer=args.renderer,
                            on_frame=on_frame)
    rate = report.frames / report.seconds if report.seconds > 0 else float("nan")
    for path in report.written:
        print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB)")
    print(f"{report.frames} frames of {report.width} x {report.height} px at {args.fps:g} fps, "
          f"sim time {report.start:.3f}-{report.end:.3f} s, boxes from "
          f"{origin}; {report.renderer} "
          f"renderer, {report.seconds:.1f} s ({rate:.1f} frames/s)")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from wheelleg_eval.compare import compare_runs

    from wheelleg_bag.robots import robot_namespaces

    ns_b = args.ns_b
    if ns_b is None and args.ns:  # --ns where B holds that robot, else B's only robot
        with Bag(args.b) as bag:
            held = robot_namespaces(bag.topics)
        ns_b = args.ns if normalize(args.ns) in held or len(held) > 1 else None
    print(compare_runs(Path(args.a), Path(args.b), args.ns, ns_b).format())
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; exit code 2 on a bad bag or usage."""
    parser = argparse.ArgumentParser(
        prog="scripts/bag",
        description="Info, recover, plot, compare and video wheelleg bags (no rclpy needed).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="topics, types, message counts, duration (like ros2 bag info)")
    info.add_argument("bag", help="bag folder or .mcap file")
    info.add_argument("--ns", help=NS_HELP + ": its topics only")
    info.set_defaults(run=_info)
    rec = sub.add_parser("recover", help="rebuild a readable bag + metadata.yaml from a cut .mcap")
    rec.add_argument("bag", help="bag folder (or its .mcap file); the cut file is kept as .cut")
    rec.set_defaults(run=_recover)
    plot = sub.add_parser("plot", help="PNG figures of a run (cf. the paper's Figs. 4, 6-12)")
    plot.add_argument("bag", help="bag folder or .mcap file")
    plot.add_argument("--ns", help=NS_HELP + " (required there)")
    plot.add_argument("-o", "--output", help="folder for the PNG files (default BAG/plots, "
                      "with --ns BAG/plots/NS)")
    plot.set_defaults(run=_plot)
    metrics = sub.add_parser("metrics", help="the run's metrics beside the paper's "
                             "(python -m wheelleg_eval.metrics_report)")
    metrics.add_argument("bag", help="bag folder or .mcap file")
    metrics.add_argument("--ns", help=NS_HELP + " (default: every robot, a table each)")
    metrics.add_argument("--json", help="also write the metrics as JSON here")
    metrics.set_defaults(run=_metrics)
    cmp = sub.add_parser("compare", help="differences of two runs (e.g. a session and its "
                         "re-simulation) at their common sim-time stamps")
    cmp.add_argument("a", help="first bag")
    cmp.add_argument("b", help="second bag (may be the first: two robots of one run)")
    cmp.add_argument("--ns", help=NS_HELP + " (in both bags)")
    cmp.add_argument("--ns-b", help="the robot's namespace in the second bag (default: --ns "
                     "where the second bag holds that robot, else its only robot)")
    cmp.set_defaults(run=_compare)
    video = sub.add_parser("video", help="MP4 (or GIF) of the run from the bag alone: the URDF "
                           "posed from ground truth and joint states, offscreen (no display)")
    video.add_argument("bag", help="bag folder or .mcap file")
    video.add_argument("--out", help="video file, .mp4 or .gif (default BAG/video.mp4, with "
                       "--ns BAG/video_NS.mp4)")
    video.add_argument("--fps", type=float, default=30.0,
                       help="frames per second of sim time (default 30; one frame each 1/fps s)")
    video.add_argument("--camera", choices=("follow", "side", "fixed"), default="follow",
                       help="follow: tracks the torso from the side-front (default); side: "
                       "fixed lateral distance, moves with x; fixed: one place in the world")
    video.add_argument("--ns", help=NS_HELP + " (required there)")
    video.add_argument("--gif", action="store_true", help="also write a GIF beside the MP4")
    video.add_argument("--width", type=int, default=640,
                       help="image width [px] (even; default 640)")
    video.add_argument("--height", type=int, default=360,
                       help="image height [px] (even; default 360)")
    video.add_argument("--start", type=float,
                       help="first frame's sim time [s] (default: the run's start)")
    video.add_argument("--end", type=float,
                       help="sim time the video ends at [s] (default: the run's end)")
    video.add_argument("--world", help="simulator params file with the boxes (world.obstacle_*) "
                       "instead of the bag's /world_description (bags without one: "
                       "config/sim.yaml); 'none': no boxes")
    video.add_argument("--renderer", choices=("auto", "egl", "tiny"), default="auto",
                       help="PyBullet's EGL plugin or its TinyRenderer (default auto: EGL "
                       "if it loads)")
    video.set_defaults(run=_video)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (BagError, OSError, ValueError) as exc:
        print(f"bag {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
