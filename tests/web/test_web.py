"""kinedex serve's pages in a real browser (Debian's headless chromium) and its endpoints
against the command's own output. One case per invocation (ctest runs each):

    test_web.py KINEDEX CASE [SCREENSHOT_DIR]      CASE: endpoints, library, live, flood, learn

Every case makes its sim sessions, patterns and index in a scratch folder, starts
`kinedex serve` on a free loopback port, and stops it at the end."""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.parse
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

KINEDEX = os.path.abspath(sys.argv[1])
CASE = sys.argv[2]
SHOTS = sys.argv[3] if len(sys.argv) > 3 else None
WORK = tempfile.mkdtemp(prefix="kinedex-web-")
ACTIONS = ("squat", "jump", "kick_left", "wave", "clap")


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def run(*args):
    return subprocess.run([KINEDEX, *args], cwd=WORK, check=True, capture_output=True, text=True).stdout


def labels(name):
    with open(os.path.join(WORK, name.replace(".bvh", ".labels.tsv"))) as f:
        rows = [line.rstrip("\n").split("\t") for line in f][1:]
    return [(r[0], int(r[1]), int(r[2])) for r in rows]


def make_library():
    """Three teaching performers, a pattern per action learned from them, a show, an index."""
    for seed in (1, 2, 3):
        run("sim", "-o", f"teach_{seed}.bvh", "--seconds", "40", "--seed", str(seed))
    run("sim", "-o", "show.bvh", "--seconds", "30", "--seed", "99")
    for action in ACTIONS:
        examples, negatives = [], []
        for seed in (1, 2, 3):
            for a, start, end in labels(f"teach_{seed}.bvh"):
                clip = f"teach_{seed}.bvh@{start}:{end}"
                if a == action:
                    examples.append(clip)
                else:
                    negatives += ["--negative", clip]
        run("learn", "-o", f"{action}.json", "--name", action, *examples, *negatives)
    run("index", "-o", "lib.kdx", "teach_1.bvh", "teach_2.bvh", "teach_3.bvh", "show.bvh")
    return [f"{a}.json" for a in ACTIONS]


class Server:
    def __init__(self, *args):
        self.err_path = os.path.join(WORK, f"serve-{time.monotonic_ns()}.err")
        self.err = open(self.err_path, "w")
        self.proc = subprocess.Popen([KINEDEX, "serve", "--port", "0", *args], cwd=WORK, stdout=subprocess.PIPE,
                                     stderr=self.err, text=True)
        line = self.proc.stdout.readline()
        found = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        if not found:
            fail(f"serve did not print its address: {line!r} {open(self.err_path).read()}")
        self.url = f"http://127.0.0.1:{found.group(1)}/"

    def get(self, path):
        try:
            with urllib.request.urlopen(self.url + path, timeout=30) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())

    def post(self, path):
        request = urllib.request.Request(self.url + path, data=b"", method="POST")
        try:
            with urllib.request.urlopen(request, timeout=30) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            fail("serve did not stop on SIGTERM within 30 s")
        self.err.close()
        # A sanitizer build's findings in the server (its threads: HTTP, the pipeline's, the viewer's).
        err = open(self.err_path).read()
        for marker in ("WARNING: ThreadSanitizer", "ERROR: AddressSanitizer", "runtime error:", "ERROR: LeakSanitizer"):
            if marker in err:
                fail("serve: " + err[err.index(marker):][:3000])


class Events(threading.Thread):
    """The server-sent events of /api/events, read on a thread: (name, data) in order."""

    def __init__(self, url):
        super().__init__(daemon=True)
        self.response = urllib.request.urlopen(url + "api/events", timeout=120)
        self.events, self.lock = [], threading.Lock()
        self.start()

    def run(self):
        name = None
        for raw in self.response:
            line = raw.decode().rstrip("\n")
            if line.startswith("event: "):
                name = line[7:]
            elif line.startswith("data: "):
                with self.lock:
                    self.events.append((name, json.loads(line[6:])))

    def of(self, name):
        with self.lock:
            return [d for n, d in self.events if n == name]

    def triggers(self, since=0, until=None):
        """The triggers (each message holds one or more) of messages [since, until)."""
        with self.lock:
            return [t for n, d in self.events[since:until] if n == "triggers" for t in d["triggers"]]

    def wait(self, condition, timeout, what):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if condition():
                return
            time.sleep(0.02)
        fail(f"timed out after {timeout} s waiting for {what}")


def clip_of(file, action):
    """The first clip of an action in a sim session's labels."""
    start, end = next((s, e) for a, s, e in labels(file) if a == action)
    return file, start, end


def case_endpoints():
    patterns = make_library()
    server = Server("--index", "lib.kdx", "--patterns", *patterns)
    try:
        queries = [(*clip_of("teach_1.bvh", "jump"), "all", "adaptive"),
                   (*clip_of("teach_1.bvh", "hop"), "all", "fuzzy"),
                   (*clip_of("teach_2.bvh", "punch"), "lower", "adaptive"),
                   (*clip_of("show.bvh", "wave"), "upper", "exact")]
        for file, start, end, feature_set, mode in queries:
            clip = f"{file}@{start}:{end}"
            cli = json.loads(run("query", "lib.kdx", "--example", clip, "--set", feature_set, "--mode", mode, "--json"))
            status, served = server.get("api/query?" + urllib.parse.urlencode({"clip": clip, "set": feature_set, "mode": mode}))
            check(status == 200, f"query {clip}: status {status}: {served}")
            check(served["hits"] == cli["hits"], f"query {clip} {feature_set} {mode}: the page's hits differ from kinedex query's")
            print(f"query {clip} --set {feature_set} --mode {mode}: {len(cli['hits'])} hits, as kinedex query")
        cli = json.loads(run("search", "lib.kdx", *patterns, "--json"))
        status, served = server.get("api/search?" + urllib.parse.urlencode([("pattern", p) for p in patterns]))
        check(status == 200 and served["hits"] == cli["hits"], "search: the page's hits differ from kinedex search's")
        print(f"search with {len(patterns)} patterns: {len(cli['hits'])} hits, as kinedex search")
        status, served = server.get("api/query?clip=missing.bvh")
        check(status == 400 and "missing.bvh" in served["error"], f"a missing clip: {status} {served}")
        status, served = server.get("api/poses?motion=99")
        check(status == 400 and "no motion 99" in served["error"], f"a motion the index lacks: {status} {served}")
        status, served = server.post("api/record/start")
        check(status == 400 and "--device" in served["error"], f"recording without a stream: {status} {served}")
    finally:
        server.stop()


def case_library():
    patterns = make_library()
    file, start, end = clip_of("teach_1.bvh", "jump")
    expected = json.loads(run("query", "lib.kdx", "--example", f"{file}@{start}:{end}", "--json"))
    check(len(expected["hits"]) >= 3, "the query finds a few hits")
    server = Server("--index", "lib.kdx", "--patterns", *patterns)
    browser = cdp.Browser()
    try:
        page = browser.open(server.url + f"library.html?motion=0&start={start}&end={end}")
        shown = min(60, len(expected["hits"]))
        page.wait_for(f"window.kinedex && kinedex.drawn === {shown}", 60, "every hit card's clip")
        hits = page.eval("kinedex.hits")
        check(hits == len(expected["hits"]), f"the page lists {hits} hits, kinedex query {len(expected['hits'])}")
        check(page.eval("document.querySelectorAll('.hit').length") == shown, "a card per hit")
        time.sleep(0.5)  # the clips play
        inked = page.eval("kinedexInkedPixels(document.querySelector('.hit canvas'))")
        check(inked > 200, f"the first hit's skeleton canvas is blank ({inked} pixels drawn)")
        page.eval("document.querySelectorAll('.hit')[1].click()")
        page.wait_for("!document.getElementById('detail').hidden && kinedexInkedPixels(document.getElementById('hit-view')) > 500 && "
                      "kinedexInkedPixels(document.getElementById('query-view')) > 500", 20, "the hit beside the query")
        print(f"library page: {hits} hits for {file}@{start}:{end}, as kinedex query; "
              f"first card {inked} pixels drawn")
        if SHOTS:
            page.screenshot(os.path.join(SHOTS, "library.png"))
    finally:
        browser.close()
        server.stop()


def case_live():
    patterns = make_library()
    expected = [json.loads(line) for line in run("replay", "show.bvh", "--speed", "max", "--patterns", *patterns,
                                                  "--json").splitlines()]
    expected = [(e["trigger"], e["frame"]) for e in expected if "trigger" in e]
    check(len(expected) >= 5, "the show fires a few triggers")
    server = Server("--device", "sim:show.bvh?speed=2", "--patterns", *patterns, "--start-on-connect")
    browser = cdp.Browser()
    try:
        page = browser.open(server.url + "live.html")
        page.wait_for("window.kinedex && kinedex.triggers.length >= 2 && kinedex.poses > 20", 60, "poses and triggers")
        check("at 120 frames/s" in page.eval("document.getElementById('source').textContent"), "the page names its stream")
        inked = page.eval("kinedexInkedPixels(document.getElementById('skeleton'))")
        strip = page.eval("kinedexInkedPixels(document.getElementById('strip'))")
        check(inked > 500, f"the skeleton canvas is blank ({inked} pixels drawn)")
        check(strip > 500, f"the feature strip is blank ({strip} pixels drawn)")
        if SHOTS:
            page.screenshot(os.path.join(SHOTS, "live.png"))
        page.wait_for("kinedex.ended && kinedex.summary", 60, "the stream's end")
        triggers = page.eval("kinedex.triggers")
        got = sorted((t["pattern"], t["frame"]) for t in triggers)
        check(got == sorted(expected), f"the page's triggers {got} differ from kinedex replay's {sorted(expected)}")
        check(all(t["delay_ms"] is not None for t in triggers), "every trigger drawn on the page")
        delays = sorted(t["delay_ms"] for t in triggers)
        received = sorted(t["received_ms"] for t in triggers)
        check(delays[-1] < 100, f"a trigger showed on the page {delays[-1]:.1f} ms after its frame (over 100 ms)")
        print(f"live page: {len(triggers)} triggers, as kinedex replay; frame -> event at the page median "
              f"{received[len(received) // 2]:.1f} ms, max {received[-1]:.1f} ms; -> drawn median "
              f"{delays[len(delays) // 2]:.1f} ms, max {delays[-1]:.1f} ms; skeleton {inked} pixels drawn")
    finally:
        browser.close()
        server.stop()


def case_flood():
    """A replay looped as fast as it goes fires thousands of triggers a second: the server
    sends five poses a second and the triggers four times a second, the page draws every
    pose it gets and says why there are few, lists the newest hundred triggers and counts
    the rest, gets a summary at most four times a second, and keeps a bounded record (it
    may stay open for hours)."""
    patterns = make_library()
    server = Server("--replay", "show.bvh", "--speed", "max", "--loop", "--patterns", *patterns)
    browser = cdp.Browser()
    try:
        page = browser.open(server.url + "live.html")
        page.wait_for("window.kinedex && kinedex.poses > 0 && kinedex.triggers.length > 0", 60, "poses and triggers")
        poses, summaries = page.eval("kinedex.poses"), page.eval("kinedex.summaries.length")
        drawn = page.eval("kinedex.drawn")
        first = server.get("api/state")[1]["live"]
        start = time.time()
        time.sleep(3)
        last = server.get("api/state")[1]["live"]
        seconds = time.time() - start
        passes = last["runs"] - first["runs"]
        poses, summaries = page.eval("kinedex.poses") - poses, page.eval("kinedex.summaries.length") - summaries
        drawn = page.eval("kinedex.drawn") - drawn
        listed = page.eval("document.querySelectorAll('#triggers li').length")
        kept, unlisted = page.eval("kinedex.triggers.length"), page.eval("kinedex.unlisted")
        check(passes > 4 * seconds + 2, f"the loop ran only {passes} passes in {seconds:.1f} s")
        check(summaries <= 4 * seconds + 2, f"{summaries} summaries reached the page in {seconds:.1f} s (at most 4/s)")
        check(3 * seconds <= poses <= 5 * seconds + 2, f"{poses} poses reached the page in {seconds:.1f} s (5/s)")
        # A list that held the drawing back would leave poses undrawn.
        check(drawn >= poses - 1, f"the page drew {drawn} of the {poses} poses it got under the flood")
        check("the skeleton shows 5 poses a second" in page.eval("document.getElementById('source').textContent"),
              "the page does not say why it shows few poses")
        check(0 < listed <= 100, f"{listed} triggers listed")
        # Triggers fired a second: at most 20 a message and a message every 250 ms list 80 a
        # second, so past that some must go unlisted (a sanitizer's build may not get there).
        fired = passes * last["summary"]["triggers"] / seconds
        check(fired < 100 or unlisted > 0, f"the server listed every trigger of {fired:.0f} a second")
        check(kept <= 20000, f"the page keeps {kept} trigger records")
        check(not unlisted or "more fired faster than listed" in page.eval("document.getElementById('unlisted').textContent"),
              "the page says how many it did not list")
        print(f"flood: {passes} passes in {seconds:.1f} s ({fired:.0f} triggers a second); "
              f"the page got {summaries} summaries, drew "
              f"{drawn} of {poses} poses, lists {listed} triggers, keeps {kept}, {unlisted} unlisted")
    finally:
        browser.close()
        server.stop()


def case_learn():
    """Record a gesture from the running stream, learn it, and see it fire without a restart."""
    run("sim", "-o", "teach_1.bvh", "--seconds", "40", "--seed", "1")
    run("sim", "-o", "loop.bvh", "--actions", "jump,squat,wave,clap,kick_left", "--seconds", "30", "--seed", "5")
    run("learn", "--labels", "teach_1.labels.tsv", "--class", "squat", "-o", "squat.json", "--name", "squat")
    acts = labels("loop.bvh")
    jumps = [(s, e) for a, s, e in acts if a == "jump"]
    others = [(s, e) for a, s, e in acts if a not in ("jump", "squat")]
    check(len(jumps) >= 2, "the looped show has two jumps")
    server = Server("--device", "sim:loop.bvh?speed=3", "--loop", "--patterns", "squat.json", "--start-on-connect")
    try:
        events = Events(server.url)
        frame = lambda: (events.of("pose") or [{"frame": -1}])[-1]["frame"]  # noqa: E731
        # Examples as a performer makes them: press record as the move starts, stop as it ends.
        plan = sorted([(s, e, "jump") for s, e in jumps[:2]] + [(s, e, "other") for s, e in others[:3]])
        for start, end, label in plan:
            events.wait(lambda: frame() >= start, 60, f"frame {start}")
            status, _ = server.post("api/record/start")
            check(status == 200, "record/start")
            events.wait(lambda: frame() >= end, 60, f"frame {end}")
            status, kept = server.post("api/record/stop?label=" + label)
            check(status == 200, f"record/stop: {kept}")
        # The events from here on: the swap's may come before learn's answer does.
        swapped_at = len(events.events)
        status, learned = server.post("api/learn?label=jump")
        check(status == 200 and learned["live"], f"learn: {learned}")
        check(learned["negatives"] == 3 and learned["features"] == "relational31", f"learn: {learned}")
        events.wait(lambda: any(n == "patterns" for n, _ in events.events[swapped_at:]), 20, "the new patterns")
        names = [p["name"] for p in events.of("patterns")[-1]["patterns"]]
        check(names == ["squat", "jump"], f"patterns after learning: {names}")
        # The next pass of the loop: the learned jump fires, and so does the squat, as before.
        events.wait(lambda: any(t["pattern"] == "jump" for t in events.triggers(swapped_at)), 60,
                    "a trigger of the learned jump")
        before = [t for t in events.triggers(0, swapped_at) if t["pattern"] == "squat"]
        events.wait(lambda: any(t["pattern"] == "squat" for t in events.triggers(swapped_at)), 60,
                    "a squat trigger after the swap")
        check(len(before) >= 1, "squat fired before the swap")
        status, pattern = server.get("api/pattern?name=jump")
        check(status == 200 and pattern["name"] == "jump", "the learned pattern can be saved")
        print(f"learn: jump learned from {learned['examples']} recorded examples and {learned['negatives']} negatives "
              f"(threshold {learned['threshold']:.3f}), fired after the swap; squat fired before and after")
    finally:
        server.stop()


try:
    {"endpoints": case_endpoints, "library": case_library, "live": case_live, "flood": case_flood,
     "learn": case_learn}[CASE]()
finally:
    shutil.rmtree(WORK, ignore_errors=True)
