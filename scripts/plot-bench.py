#!/usr/bin/python3
"""Plot a vkrot_bench JSON file: throughput (Mpts/s, log scale) against N, one panel per operation.

    scripts/plot-bench.py bench.json docs/bench.png

Each path is one line (median, with the min..max over repetitions as error bars); the in-place
stream limits are dashed grey, vkrot's own paths thick. Needs python3 and matplotlib only; the
shebang names Debian's /usr/bin/python3, where apt's python3-matplotlib lives (a pyenv or venv
python3 earlier on PATH may not have it).
"""
import argparse
import json
import math
import sys

try:
    import matplotlib
except ImportError:
    sys.exit(f"plot-bench: {sys.executable} has no matplotlib (Debian: apt-get install python3-matplotlib, "
             "and run this script with /usr/bin/python3)")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)


def size_label(n):
    if n >= 1 << 20 and n % (1 << 20) == 0:
        return f"{n >> 20}M"
    if n >= 1 << 10 and n % (1 << 10) == 0:
        return f"{n >> 10}K"
    return str(n)


def style(kind, path_id, colours):
    if kind == "limit":
        return dict(color="0.45" if path_id == "limit-all" else "0.7", linestyle="--", linewidth=1.5, marker="")
    if path_id not in colours:
        palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        colours[path_id] = palette[len(colours) % len(palette)]
    if kind == "vkrot":
        return dict(color=colours[path_id], linestyle="-", linewidth=2.6, marker="o", markersize=5)
    if kind == "reference":
        return dict(color=colours[path_id], linestyle=":", linewidth=1.8, marker="s", markersize=4)
    return dict(color=colours[path_id], linestyle="-", linewidth=1.2, marker=".", markersize=6)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("json", help="vkrot_bench --json output")
    parser.add_argument("png", help="the image to write")
    args = parser.parse_args()

    with open(args.json) as f:
        data = json.load(f)
    ops = data["ops"]
    if not ops or not data["results"]:
        sys.exit(f"{args.json}: no results to plot")

    cols = 2 if len(ops) > 1 else 1
    rows = math.ceil(len(ops) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(7.5 * cols, 5.2 * rows), squeeze=False)
    colours = {}
    for ax, op in zip(axes.flat, ops):
        results = [r for r in data["results"] if r["op"] == op["key"]]
        paths = []
        for r in results:
            if r["path_id"] not in [p[0] for p in paths]:
                paths.append((r["path_id"], r["path"], r["kind"]))
        for path_id, name, kind in paths:
            pts = sorted((r["n"], r["mpts"]) for r in results if r["path_id"] == path_id)
            xs = [n for n, _ in pts]
            ys = [m["median"] for _, m in pts]
            err = [[m["median"] - m["min"] for _, m in pts], [m["max"] - m["median"] for _, m in pts]]
            ax.errorbar(xs, ys, yerr=err, label=name, capsize=2, **style(kind, path_id, colours))
        sizes = sorted({r["n"] for r in results})
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xticks(sizes)
        ax.set_xticklabels([size_label(n) for n in sizes])
        ax.set_xlabel("N (elements per call)")
        ax.set_ylabel("Mpts/s (median; bars: min..max)")
        ax.set_title(f'{op["title"]}\n({op["bytes_per_element"]:g} B/element read + written)', fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in list(axes.flat)[len(ops):]:
        ax.set_visible(False)

    m = data["machine"]
    devices = "; ".join(f'{d["name"]}, {d["driver"]}' for d in data["devices"]) or "no Vulkan device"
    fig.suptitle(
        f'vkrot_bench {data["vkrot_version"]}: {m["cpu"]}, {m["logical_cpus"]} CPUs; {m["compiler"]} '
        f'{m["build_type"]} ({m["flags"].split(" -std")[0]})\nVulkan: {devices}; '
        f'load average {m["load_start"]} -> {m["load_end"]}',
        fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(args.png, dpi=110)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
