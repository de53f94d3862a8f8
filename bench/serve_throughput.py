"""Does a page slow the pipeline? The same full-speed replay (`--replay FILE --speed max
--loop`, the bench's unpaced file stream) through `kinedex serve`: with no page, with the
live page open in headless Chromium, and with that browser drawing the same page for
another server's paced stream (a browser's load on the cores without a tie to the measured
pipeline: 30 poses a second, more than the 5 a full-speed replay sends); side by side
with `kinedex replay --speed max` (no server). Every pass of the loop is a sample;
prints JSON (medians, ratios).

    python3 bench/serve_throughput.py build/bin/kinedex [--runs 5] [--seconds 600]"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "web"))
import cdp  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("kinedex")
parser.add_argument("--runs", type=int, default=5)
parser.add_argument("--seconds", type=int, default=600, help="length of the sim session replayed")
parser.add_argument("--browser-nice", type=int, default=0, help="run Chromium at this niceness")
args = parser.parse_args()
kinedex = os.path.abspath(args.kinedex)
work = tempfile.mkdtemp(prefix="kinedex-serve-bench-")


def run(*a):
    return subprocess.run([kinedex, *a], cwd=work, check=True, capture_output=True, text=True).stdout


def start_serve(*args):
    proc = subprocess.Popen([kinedex, "serve", "--port", "0", *args, "--patterns", *patterns], cwd=work,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    return proc, proc.stdout.readline().split()[2]


def serve_once(page_mode, settle=2.0, seconds=6.0):
    """The summaries of the replay's passes (--loop) over `seconds`, once `settle` has passed
    (with the page: after it has loaded, so that Chromium's start-up is not measured).
    page_mode: None (no browser), "connected" (the live page of this server), or "elsewhere"
    (the same page drawing a paced sim stream of another server: a browser's load on the
    cores without any tie to the measured pipeline, at 30 poses a second)."""
    proc, url = start_serve("--replay", "long.bvh", "--speed", "max", "--loop")
    other = None
    browser = None
    try:
        if page_mode == "elsewhere":
            other, other_url = start_serve("--device", "sim:show.bvh", "--loop")
            browser = cdp.Browser(nice=args.browser_nice)
            page = browser.open(other_url + "live.html")
            page.wait_for("window.kinedex && kinedex.poses > 0", 60, "the page's first pose")
        if page_mode == "connected":
            browser = cdp.Browser(nice=args.browser_nice)
            page = browser.open(url + "live.html")
            page.wait_for("window.kinedex && kinedex.poses > 0", 60, "the page's first pose")
        # Every pass's summary, as the server keeps it (the same reading with or without a
        # page; the page itself is sent at most four a second).
        poses = page.eval("kinedex.poses") if page_mode == "connected" else 0
        time.sleep(settle)
        seen, summaries = None, []
        deadline = time.time() + seconds
        while time.time() < deadline:
            with urllib.request.urlopen(url + "api/state") as r:
                summary = json.loads(r.read())["live"]["summary"]
            if summary and summary != seen:
                summaries.append(summary)
                seen = summary
            time.sleep(0.02)
        if page_mode == "connected":
            poses = page.eval("kinedex.poses") - poses
        return [x["frames_per_s"] for x in summaries], poses
    finally:
        if browser:
            browser.close()
        for p in (proc, other):
            if p:
                p.terminate()
                p.wait()


try:
    run("sim", "-o", "long.bvh", "--seconds", str(args.seconds), "--seed", "7")
    run("sim", "-o", "show.bvh", "--seconds", "60", "--seed", "99")
    run("sim", "-o", "teach.bvh", "--seconds", "40", "--seed", "1")
    patterns = [f"{action}.json" for action in ("squat", "jump", "wave")]
    for action in ("squat", "jump", "wave"):
        run("learn", "--labels", "teach.labels.tsv", "--class", action, "-o", f"{action}.json", "--name", action)
    results = {"replay": [], "serve_no_page": [], "serve_with_page": [], "serve_page_elsewhere": []}
    frames = 0
    poses = []
    for _ in range(args.runs):  # interleaved, so that the machine's drift falls on all three
        out = run("replay", "long.bvh", "--speed", "max", "--patterns", *patterns, "--json").splitlines()
        summary = json.loads(out[-1])["summary"]
        results["replay"].append(summary["frames_per_s"])
        frames = summary["frames"]
        results["serve_no_page"] += serve_once(None)[0]
        passes, seen = serve_once("connected")
        results["serve_with_page"] += passes
        poses.append(seen)
        results["serve_page_elsewhere"] += serve_once("elsewhere")[0]
    medians = {k: statistics.median(v) for k, v in results.items()}
    print(json.dumps({
        "frames": frames,
        "runs": args.runs,
        "passes": {k: len(v) for k, v in results.items()},
        "median_frames_per_s": medians,
        "with_page_over_no_page": medians["serve_with_page"] / medians["serve_no_page"],
        "with_page_over_replay": medians["serve_with_page"] / medians["replay"],
        # Against a browser drawing a performer's pace (30 poses a second) for another server.
        "with_page_over_page_elsewhere": medians["serve_with_page"] / medians["serve_page_elsewhere"],
        "poses_drawn_by_page": poses,
    }, indent=2))
finally:
    shutil.rmtree(work, ignore_errors=True)
