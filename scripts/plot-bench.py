#!/usr/bin/python3
"""Plot a vkrot_bench JSON file: throughput (Mpts/s, log scale) against N, one panel per operation.

    scripts/plot-bench.py bench.json docs/bench.png
    scripts/plot-bench.py bench.json docs/bench.png --markdown docs/bench.md   (also the tables)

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
        # tab10 without its grey, which the limits use
        palette = [c for c in plt.rcParams["axes.prop_cycle"].by_key()["color"] if c != "#7f7f7f"]
        colours[path_id] = palette[len(colours) % len(palette)]
    if kind == "vkrot":
        return dict(color=colours[path_id], linestyle="-", linewidth=2.6, marker="o", markersize=5)
    if kind == "reference":
        return dict(color=colours[path_id], linestyle=":", linewidth=1.8, marker="s", markersize=4)
    return dict(color=colours[path_id], linestyle="-", linewidth=1.2, marker=".", markersize=6)


def rate(x):
    return f"{x:.0f}" if x >= 100 else f"{x:.1f}" if x >= 10 else f"{x:.2f}" if x >= 1 else f"{x:.3f}"


def md(text):
    """Text for a Markdown table cell: angle brackets would be taken for HTML tags."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("|", "\\|")


def markdown(data):
    """The run's tables in Markdown: per operation, Mpts/s of every path at each N, and the full
    row detail at the largest N (what BENCHMARKS.md shows)."""
    out = []
    for op in data["ops"]:
        results = [r for r in data["results"] if r["op"] == op["key"]]
        if not results:
            continue
        sizes = sorted({r["n"] for r in results})
        paths = []
        for r in results:
            if r["path_id"] not in [p[0] for p in paths]:
                paths.append((r["path_id"], r["path"], r["kind"]))
        out.append(f'### {op["title"]} ({op["bytes_per_element"]:g} B/element)\n')
        out.append("Mpts/s, median; for vkrot rows (ratio to the best peer, % of the all-threads stream).\n")
        out.append("| path | " + " | ".join(size_label(n) for n in sizes) + " |")
        out.append("|---|" + "---:|" * len(sizes))
        for path_id, name, kind in paths:
            cells = []
            for n in sizes:
                r = next((r for r in results if r["path_id"] == path_id and r["n"] == n), None)
                if r is None:
                    cells.append("-")
                elif kind in ("vkrot", "reference"):
                    cells.append(f'{rate(r["mpts"]["median"])} ({r["ratio_best_peer"]:.2f}×, '
                                 f'{r["pct_bandwidth_all_threads"]:.0f}%)')
                else:
                    cells.append(rate(r["mpts"]["median"]))
            label = f"**{md(name)}**" if kind == "vkrot" else md(name)
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        n = sizes[-1]
        out.append(f"\nAt N = {size_label(n)}:\n")
        out.append("| path | Mpts/s | min..max | GB/s | % BW all | % BW 1T | × best peer | CPU | reps | check |")
        out.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
        for r in (r for r in results if r["n"] == n):
            t = r["seconds_per_pass"]
            reps = f'{t["reps"]}' + (f'×{t["passes_per_rep"]}' if t["passes_per_rep"] > 1 else "")
            check = r.get("check")
            check = "-" if check is None else (f'ok {check["max_error"]:.1e}' if check["ok"] else
                                               f'FAILED {check["max_error"]:.1e}')
            ratio = "-" if r["kind"] == "limit" else f'{r["ratio_best_peer"]:.2f}'
            out.append(f'| {md(r["path"])} | {rate(r["mpts"]["median"])} | {rate(r["mpts"]["min"])}..'
                       f'{rate(r["mpts"]["max"])} | {rate(r["gbs"])} | {r["pct_bandwidth_all_threads"]:.0f}% | '
                       f'{r["pct_bandwidth_1_thread"]:.0f}% | {ratio} | {100 * t["cpu_per_wall"]:.0f}% | {reps} | {check} |')
        out.append("")
    if data["fixed_costs"]:
        out.append("### Vulkan fixed costs\n")
        out.append("| device | what | median | min..max | n | note |")
        out.append("|---|---|---:|---:|---:|---|")

        def dur(s):
            return f"{s:.2f} s" if s >= 1 else f"{s * 1e3:.2f} ms" if s >= 1e-3 else f"{s * 1e6:.1f} µs"
        for f in data["fixed_costs"]:
            t = f["seconds"]
            n = f'{t["reps"]}' + (f'×{t["passes_per_rep"]}' if t["passes_per_rep"] > 1 else "")
            out.append(f'| {md(f["device"])} | {md(f["what"])} | {dur(t["median"])} | {dur(t["min"])}..{dur(t["max"])} | '
                       f'{n} | {md(f["note"])} |')
        out.append("")
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("json", help="vkrot_bench --json output")
    parser.add_argument("png", help="the image to write")
    parser.add_argument("--markdown", metavar="FILE", help="also write the tables as Markdown to FILE")
    args = parser.parse_args()

    with open(args.json) as f:
        data = json.load(f)
    ops = data["ops"]
    if not ops or not data["results"]:
        sys.exit(f"{args.json}: no results to plot")

    cols = 2 if len(ops) > 1 else 1
    rows = math.ceil(len(ops) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(10.5 * cols, 5.2 * rows), squeeze=False)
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
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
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
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(markdown(data))
        print(f"wrote {args.markdown}")


if __name__ == "__main__":
    main()
