"""The report in a real browser: headless Chromium (Debian chromium) loads report.html of the
paper's scenario 1 (registration and evaluation) from the file system, offline. Fails on any
console error or uncaught exception, on a 3D view that drew nothing, on tables that do not hold
the summary's figures; keeps a screenshot (--keep DIR)."""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np

CHROMIUM_FLAGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                  "--enable-unsafe-swiftshader", "--window-size=1400,2400", "--virtual-time-budget=20000",
                  "--enable-logging=stderr", "--v=0", "--no-first-run", "--disable-extensions",
                  "--disable-background-networking", "--disable-component-update"]


def run(args, **kw):
    r = subprocess.run(args, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"{' '.join(map(str, args))} failed ({r.returncode}):\n{r.stderr[-3000:]}")
    return r


def chromium(args, url, extra):
    return subprocess.run([args.chromium, *CHROMIUM_FLAGS, *extra, url], capture_output=True, text=True,
                          timeout=180)


def console_errors(stderr):
    """Uncaught errors of the page in Chromium's log. Chromium logs every console message at
    INFO, whatever its level (WebGL's performance notes from SwiftShader among them), so
    console.error is caught by the page itself (template.html) and shown in its #errors."""
    return [l for l in stderr.splitlines() if "CONSOLE" in l and "Uncaught" in l]


def fmt(x, digits=4):
    """The page's number format (report.js fmt)."""
    if x == 0:
        return "0"
    a = abs(x)
    if 1e-3 <= a < 1e5:
        t = f"{x:.{digits}g}"
        if "e" in t:
            t = f"{x:.{max(digits - 1 - int(np.floor(np.log10(a))), 0)}f}"
        return t.rstrip("0").rstrip(".") if "." in t else t
    m, e = f"{x:.{digits - 1}e}".split("e")
    return f"{m}e{int(e):+d}"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bcid", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--chromium", default="/usr/bin/chromium")
    p.add_argument("--keep", default=None, help="folder for the screenshot and the report")
    args = p.parse_args()
    failures = []
    with tempfile.TemporaryDirectory() as d:
        ex = os.path.join(args.source, "examples")
        run([args.bcid, "simulate", os.path.join(ex, "beam-fixed-both-ends.json"), "--out", "truth", "-q"], cwd=d)
        run([args.bcid, "register", "--source", os.path.join(ex, "beam.vtu"), "--target", "truth/surface.stl",
             "--young-modulus", "5000", "--poisson-ratio", "0.45", "--density", "1000", "--gravity", "0", "-9.81", "0",
             "--out", "reg", "--report", "-q"], cwd=d)
        run([args.bcid, "evaluate", "--truth", "truth/deformed.vtu", "--registered", "reg/registered.vtu",
             "--out", "eval", "--report", "-q"], cwd=d)
        # The standalone command gives the same file as --report on evaluate.
        run([args.bcid, "report", "reg", "--evaluation", "eval", "-o", "again.html", "-q"], cwd=d)
        report = os.path.join(d, "eval", "report.html")
        page = open(report).read()
        if open(os.path.join(d, "again.html")).read() != page:
            failures.append("bcid report and evaluate --report differ")
        if re.search(r"<script[^>]+src=|<link[^>]+href=\"?https?:", page):
            failures.append("the report loads something from outside the file")
        summary = json.load(open(os.path.join(d, "reg", "summary.json")))
        bc = json.load(open(os.path.join(d, "reg", "boundary_conditions.json")))
        metrics = json.load(open(os.path.join(d, "eval", "metrics.json")))

        url = "file://" + report
        dom = chromium(args, url, ["--dump-dom"])
        errors = console_errors(dom.stderr)
        if errors:
            failures.append("console errors: " + "; ".join(errors[:5]))
        html = dom.stdout
        if 'data-ready="1"' not in html:
            failures.append("the page's script did not finish (no data-ready)")
        if re.search(r'<div id="errors">[^<]+</div>', html):
            failures.append("the page reported errors: " + re.search(r'<div id="errors">([^<]+)</div>', html).group(1))
        tables = {name: re.search(rf'<table id="{name}">(.*?)</table>', html, re.S) for name in
                  ("summary", "regions", "truth-summary")}
        for name, t in tables.items():
            if not t:
                failures.append(f"no table {name}")
        if not failures:
            s, r, tr = (tables[n].group(1) for n in ("summary", "regions", "truth-summary"))
            for needle in (f"<td class=\"text\">{summary['control_points']}</td>", fmt(summary["total_weight_N"]),
                           f"{summary['iterations']} ({summary['approach']['iterations']})", "yes"):
                if needle not in s:
                    failures.append(f"summary table lacks {needle!r}")
            rows = re.findall(r"<tr>(.*?)</tr>", r, re.S)
            if len(rows) != 1 + len(bc["regions"]):
                failures.append(f"regions table has {len(rows) - 1} rows, boundary_conditions.json {len(bc['regions'])}")
            for n, region in enumerate(bc["regions"]):
                cells = re.findall(r"<td[^>]*>(.*?)</td>", rows[n + 1])
                if cells[:3] != [str(n), region["kind"], str(region["nodes"])]:
                    failures.append(f"regions row {n}: {cells[:3]}")
                if cells[3] != fmt(region["area_m2"]):
                    failures.append(f"regions row {n}: area {cells[3]} != {fmt(region['area_m2'])}")
            loc = metrics["forces"]["localisation"]
            if f"{fmt(loc['precision'], 3)}, {fmt(loc['recall'], 3)}" not in tr:
                failures.append("truth table lacks the precision and recall")
            if fmt(100 * metrics["von_mises_rel_error"]["median"], 3) + " %" not in tr:
                failures.append("truth table lacks the median error")

        shot = os.path.join(d, "screenshot.png")
        r = chromium(args, url, [f"--screenshot={shot}"])
        if not os.path.exists(shot):
            failures.append(f"no screenshot: {r.stderr[-500:]}")
        else:
            import matplotlib.image
            img = matplotlib.image.imread(shot)[..., :3]
            # The 3D view sits under the page's title (about y 170 to 790 px): coloured pixels
            # (the Viridis surface, the cones) must cover a good part of it.
            view = img[180:780, 200:1200]
            chroma = view.max(axis=2) - view.min(axis=2)
            coloured = float((chroma > 0.15).mean())
            print(f"3D view: {100 * coloured:.1f} % coloured pixels")
            if coloured < 0.03:
                failures.append(f"the 3D view drew nothing ({100 * coloured:.2f} % coloured pixels)")
        if args.keep:
            os.makedirs(args.keep, exist_ok=True)
            for f in (shot, report):
                if os.path.exists(f):
                    shutil.copy(f, args.keep)
    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    if failures:
        sys.exit(1)
    print("report: loads offline in Chromium, no console errors, 3D view drawn, tables hold the summary's figures")


if __name__ == "__main__":
    main()
