"""kinedex show's takes played and marked, in Debian's headless chromium (issue 35, items 5 and 6):

    test_show_takes.py KINEDEX [SCREENSHOT_DIR]

A show folder with a squat pattern and a take (a sim performer with a squat) put in by hand.
The page marks the take's timeline where `kinedex replay TAKE.bvh --patterns` fires with the
pattern at the slider's sensitivity, at the pixels that stand for those frames, and moves the
marks when the slider is dragged; the take plays as a skeleton at its rate, pauses and scrubs."""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402
import harness  # noqa: E402
from harness import check, fail, run  # noqa: E402

KINEDEX = os.path.abspath(sys.argv[1])
SHOTS = sys.argv[2] if len(sys.argv) > 2 else None
WORK = tempfile.mkdtemp(prefix="kinedex-show-takes-")
ORANGE, LANE_BACKGROUND = (0xFF, 0xB7, 0x4D), (0x26, 0x2A, 0x31)  # takes.js's first pattern's, a lane's
LANE_PX = 14


harness.use(KINEDEX, WORK)


def replay_frames(take, pattern_file, sensitivity):
    """Where `kinedex replay` fires on the take with the pattern's threshold times the sensitivity
    (a power of two: the product is exact in the float the pattern holds)."""
    with open(pattern_file) as f:
        pattern = json.load(f)
    pattern["threshold"] = pattern["threshold"] * sensitivity
    scaled = os.path.join(WORK, f"squat-x{sensitivity}.json")
    with open(scaled, "w") as f:
        json.dump(pattern, f)
    out = run("replay", take, "--patterns", scaled, "--speed", "max", "--json")
    return [j["frame"] for j in map(json.loads, out.splitlines()) if "trigger" in j]


def pixel(page, x, y):
    return tuple(page.eval(f"Array.from(document.querySelector('#take-lines canvas[data-take=\"take-0001\"]')"
                           f".getContext('2d').getImageData({x}, {y}, 1, 1).data.slice(0, 3))"))


def check_marks(page, frames, take_frames, what):
    width = page.eval("document.querySelector('#take-lines canvas[data-take=\"take-0001\"]').width")
    y = 2 + LANE_PX // 2  # the first lane's middle
    xs = [f * width // take_frames for f in frames]  # takes.js: floor(frame / frames * width)
    for x in xs:
        check(pixel(page, x, y) == ORANGE, f"{what}: no mark at x {x} ({pixel(page, x, y)})")
    # Away from every mark (and the playhead at 0), the lane's background.
    quiet = [x for x in range(10, width, 7) if all(abs(x - m) > 3 for m in xs)]
    wrong = [x for x in quiet if pixel(page, x, y) != LANE_BACKGROUND]
    check(not wrong, f"{what}: marks where replay fires nothing, at x {wrong[:5]}")
    return xs


def main():
    run("sim", "-o", "teach.bvh", "--seconds", "40", "--seed", "1", "--actions", "squat,wave,clap")
    run("sim", "-o", "perf.bvh", "--seconds", "12", "--seed", "3", "--actions", "squat,wave,clap")
    run("sim", "-o", "loop.bvh", "--seconds", "8", "--seed", "5")
    show_dir = os.path.join(WORK, "myshow")
    os.makedirs(os.path.join(show_dir, "patterns"))
    os.makedirs(os.path.join(show_dir, "takes"))
    pattern = os.path.join(show_dir, "patterns", "squat.json")
    run("learn", "--labels", "teach.labels.tsv", "--class", "squat", "--name", "squat", "-o", pattern)
    take = os.path.join(show_dir, "takes", "take-0001.bvh")
    shutil.copy(os.path.join(WORK, "perf.bvh"), take)
    with open(os.path.join(show_dir, "takes", "take-0001.labels.tsv"), "w") as f:
        f.write("action\nsquat\n")
    want1, want4 = replay_frames(take, pattern, 1), replay_frames(take, pattern, 4)
    check(want1 and len(want4) > len(want1), f"the sensitivity must move replay's fires: {want1} and {want4}")
    with open(take) as f:
        head = f.read(1 << 16)
    take_frames = int(re.search(r"Frames:\s*(\d+)", head).group(1))
    take_fps = 1 / float(re.search(r"Frame Time:\s*([0-9.eE+-]+)", head).group(1))

    err = open(os.path.join(WORK, "show.err"), "w")
    proc = subprocess.Popen([KINEDEX, "show", show_dir, "--replay", "loop.bvh", "--loop", "--port", "0",
                             "--control-port", "0"], cwd=WORK, stdout=subprocess.PIPE, stderr=err, text=True)
    browser = None
    try:
        line = proc.stdout.readline()
        found = re.search(r"(http://127\.0\.0\.1:\d+/)show\.html\?token=([0-9a-f]{32})", line)
        check(found, f"show did not print its address: {line!r}")
        browser = cdp.Browser()
        page = browser.open(found.group(1) + "show.html?token=" + found.group(2))
        page.wait_for("window.kinedex && kinedex.review && kinedex.takes.length == 1", 60, "the take listed")
        marks = "kinedex.review.marks['take-0001'] && kinedex.review.marks['take-0001'].squat"
        # The marks' replay runs at the lowest priority (drivers/background.cpp) so that it never
        # slows a live stream: on a machine busy with other work it waits for idle time. These
        # waits guard against a hang, not a speed. The test runs alone (RUN_SERIAL): beside the
        # suite's builds the replay got no CPU for 300 s. Shorter than ctest's timeout, so that
        # a hang is reported by what it waited for.
        marks_wait_s = 120
        page.wait_for(f"{marks} && kinedex.review.asking == 0", marks_wait_s, "the take's marks")
        got = page.eval(marks)
        check(got["sensitivity"] == 1 and got["frames"] == want1,
              f"the marks at 1 are replay's fires: {got['frames']} against {want1}")
        check(got["take_frames"] == take_frames, f"the take's frames: {got['take_frames']} against {take_frames}")
        xs1 = check_marks(page, want1, take_frames, "sensitivity 1")

        # Dragged to 4 (the slider is log2 of it): the marks move to replay's at 4, before it is let go.
        page.eval("(() => { const s = document.querySelector('#patterns tr[data-pattern=\"squat\"] input[type=range]');"
                  " s.value = 2; s.dispatchEvent(new Event('input', {bubbles: true})); })()")
        page.wait_for(f"{marks} && {marks}.sensitivity == 4 && kinedex.review.asking == 0", marks_wait_s, "the marks at 4")
        got = page.eval(marks)
        check(got["frames"] == want4, f"the marks at 4 are replay's fires: {got['frames']} against {want4}")
        xs4 = check_marks(page, want4, take_frames, "sensitivity 4")

        # Played: the skeleton drawn, at the take's rate.
        page.eval("document.querySelector('#take-lines button[title=\"play take-0001\"]').click()")
        page.wait_for("kinedex.review.playing && kinedex.review.drawn > 5", 20, "the take to play")
        fps = take_fps  # a take of fewer than 4096 frames is played whole, at its rate
        i0, t0 = page.eval("kinedex.review.index"), time.time()
        time.sleep(1.5)
        i1, t1 = page.eval("kinedex.review.index"), time.time()
        rate = (i1 - i0) / (t1 - t0)
        check(0.6 * fps < rate < 1.4 * fps, f"played at {rate:.0f} poses/s, the take's rate is {fps:.0f}")
        inked = page.eval("kinedexInkedPixels(document.getElementById('take-skeleton'))")
        check(inked > 300, f"the take's skeleton is drawn ({inked} pixels)")
        # Paused, it stays; scrubbed, it shows the pose asked for.
        page.eval("document.getElementById('take-play').click()")
        stopped = page.eval("kinedex.review.index")
        time.sleep(0.4)
        check(page.eval("kinedex.review.index") == stopped and not page.eval("kinedex.review.playing"), "paused")
        page.eval("(() => { const s = document.getElementById('take-scrub'); s.value = 600;"
                  " s.dispatchEvent(new Event('input')); })()")
        check(page.eval("kinedex.review.index") == 600 and page.eval("kinedex.review.frame") == 600,
              f"scrubbed to pose 600: {page.eval('kinedex.review.index')}")
        if SHOTS:
            page.eval("document.getElementById('take-review').scrollIntoView()")
            page.screenshot(os.path.join(SHOTS, "show-takes.png"))
        print(f"show takes: marks at 1 {want1} (x {xs1}), at 4 {want4} (x {xs4}) as replay fires; "
              f"played at {rate:.0f} poses/s ({fps:.0f}), skeleton {inked} pixels")
    finally:
        if browser:
            browser.close()
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            fail("show did not stop on SIGTERM within 30 s")
        err.close()


try:
    main()
finally:
    shutil.rmtree(WORK, ignore_errors=True)
