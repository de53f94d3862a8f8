"""kinedex serve's pages in a real browser (Debian's headless chromium) and its endpoints
against the command's own output. One case per invocation (ctest runs each):

    test_web.py KINEDEX CASE [SCREENSHOT_DIR]

CASE: endpoints, library, live, flood, learn, performers, first_performer; hostile, limits, crossorigin (issue 33: the
server against hostile clients, its limits, and another site's page in the same browser).

Every case makes its sim sessions, patterns and index in a scratch folder, starts
`kinedex serve` on a free loopback port, and stops it at the end."""
import json
import os
import re
import socket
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
import harness  # noqa: E402
from harness import check, fail, run  # noqa: E402

KINEDEX = os.path.abspath(sys.argv[1])
CASE = sys.argv[2]
SHOTS = sys.argv[3] if len(sys.argv) > 3 else None
WORK = tempfile.mkdtemp(prefix="kinedex-web-")
ACTIONS = ("squat", "jump", "kick_left", "wave", "clap")


harness.use(KINEDEX, WORK)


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
    def __init__(self, *args, env=None):
        self.err_path = os.path.join(WORK, f"serve-{time.monotonic_ns()}.err")
        self.err = open(self.err_path, "w")
        self.proc = subprocess.Popen([KINEDEX, "serve", "--port", "0", *args], cwd=WORK, stdout=subprocess.PIPE,
                                     stderr=self.err, text=True, env=env)
        line = self.proc.stdout.readline()
        found = re.search(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32}) ", line)
        if not found:
            fail(f"serve did not print its address with its token: {line!r} {open(self.err_path).read()}")
        self.port = int(found.group(1))
        self.url = f"http://127.0.0.1:{self.port}/"
        self.token = found.group(2)

    def page(self, path):
        """The address the operator opens: the page with the run's token."""
        return self.url + path + ("&" if "?" in path else "?") + "token=" + self.token

    def request(self, path, data=None, method="GET", headers=None):
        hdrs = {"X-Kinedex-Token": self.token, **(headers or {})}
        if data is not None:
            hdrs.setdefault("Content-Type", "application/json")
        request = urllib.request.Request(self.url + path, data=data, method=method, headers=hdrs)
        try:
            with urllib.request.urlopen(request, timeout=30) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())

    def get(self, path):
        return self.request(path)

    def post(self, path, body=None):
        return self.request(path, data=json.dumps(body or {}).encode(), method="POST")

    def stop(self):
        if self.err.closed:
            return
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
        self.response = urllib.request.urlopen(url, timeout=120)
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
        check(page_hidden_detail(browser, server), "the Query/Hit boxes show before a hit is chosen")
        page = browser.open(server.page(f"library.html?motion=0&start={start}&end={end}&mode=adaptive"))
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
        check_skeleton_view(page)
        page = check_template_query(browser, server)
        if SHOTS:
            page.wait_for(f"kinedex.drawn === Math.min(60, kinedex.hits)", 60, "the default query's hit cards")
            page.eval("document.querySelectorAll('.hit')[1].click()")
            page.wait_for("!document.getElementById('detail').hidden && "
                          "kinedexInkedPixels(document.getElementById('query-view')) > 500", 20, "the hit beside the query")
            time.sleep(0.5)
            page.screenshot(os.path.join(SHOTS, "library.png"))
    finally:
        browser.close()
        server.stop()


def page_hidden_detail(browser, server):
    """Whether the library page keeps its Query/Hit boxes out of sight until a hit is chosen."""
    page = browser.open(server.page("library.html"))
    page.wait_for("window.kinedex && kinedex.loaded", 30, "the library page")
    return page.eval("getComputedStyle(document.getElementById('detail')).display") == "none"


def check_template_query(browser, server):
    """The page's default query of a clip finds the other takes of its action: a template
    learned from the clip alone, searched in the library; the page says how."""
    file, start, end = clip_of("teach_1.bvh", "jump")
    page = browser.open(server.page(f"library.html?motion=0&start={start}&end={end}"))
    page.wait_for("window.kinedex && kinedex.hits >= 0", 60, "the default query's hits")
    hits = page.eval("kinedex.hitList")
    how = page.eval("document.getElementById('how').textContent")
    check("template learned from this clip" in how, f"the page says how it found the hits: {how!r}")
    jumps = {f: [(s, e) for a, s, e in labels(f) if a == "jump"] for f in ("teach_2.bvh", "teach_3.bvh", "show.bvh")}
    other_takes = [h for h in hits if os.path.basename(h["file"]) in jumps and
                   any(h["start"] < e and s < h["end"] for s, e in jumps[os.path.basename(h["file"])])]
    takes = sum(len(v) for v in jumps.values())
    check(len(other_takes) >= takes // 2,
          f"the default query finds {len(other_takes)} of the {takes} jumps of other sessions: {hits}")
    print(f"library page, default query of {file}@{start}:{end}: {len(hits)} hits, {len(other_takes)} on the "
          f"{takes} jumps of other sessions ({how})")
    return page


def check_skeleton_view(page):
    """The skeleton is drawn from the body's front whatever its facing (its left hand on
    the screen's right), at the scale of its standing height, which a crouch keeps."""
    view = page.eval("""(() => {
      const c = document.createElement('canvas'); c.width = 300; c.height = 340;
      const v = new SkeletonView(c);
      // A T-pose facing -x (its left towards +z), in metres, turned by yaw about the vertical;
      // bent at hip and knee by `bend` radians (a crouch: the same bone lengths, lower).
      const pose = (yaw, bend) => {
        const J = new Array(72).fill(0);
        const drop = 0.9 * (1 - Math.cos(bend));
        const put = (j, x, y, z) => {
          const c = Math.cos(yaw), s = Math.sin(yaw);
          J[3 * j] = x * c + z * s; J[3 * j + 1] = y; J[3 * j + 2] = -x * s + z * c;
        };
        const hipY = 1 - drop;
        put(0, 0, hipY, 0);
        [[9, 0.2], [10, 0.4], [11, 0.55], [12, 0.7]].forEach(([j, up]) => put(j, 0, hipY + up, 0));
        for (const [side, base] of [[1, 1], [-1, 5]]) {
          const kx = -0.45 * Math.sin(bend), ky = hipY - 0.45 * Math.cos(bend);  // the knee forward (-x)
          put(base, 0, hipY, 0.1 * side); put(base + 1, kx, ky, 0.1 * side);
          put(base + 2, 0, 0.1, 0.1 * side); put(base + 3, -0.1, 0, 0.1 * side);
        }
        for (const [side, base] of [[1, 14], [-1, 19]])
          for (let k = 0; k < 5; ++k) put(base + k, 0, hipY + 0.5, side * (0.1 + 0.175 * k));
        return J;
      };
      v.draw(pose(0, 0));
      const front = [v.screen(pose(0, 0), 18)[0], v.screen(pose(0, 0), 23)[0], v.height];
      for (let i = 0; i < 60; ++i) v.draw(pose(Math.PI / 2, 0));  // turned to face +z
      const turned = [v.screen(pose(Math.PI / 2, 0), 18)[0], v.screen(pose(Math.PI / 2, 0), 23)[0]];
      for (let i = 0; i < 30; ++i) v.draw(pose(Math.PI / 2, 0.8));  // a crouch
      return { front, turned, crouched: v.height };
    })()""")
    # By hand: standing height = leg 0.1 + 0.45 + 0.45 + 0.1414 plus spine 0.7 = 1.8414 m;
    # scale 0.8 * 340 / 1.8414 px/m; the hands 1.6 m apart seen 0.35 rad off the front.
    height = 0.1 + 0.45 + 0.45 + 2 ** 0.5 * 0.1 + 0.7
    span = 0.8 * 340 / height * 1.6 * 0.9394
    left, right, drawn_height = view["front"]
    check(abs(drawn_height - height) < 1e-6, f"the standing height {drawn_height}, by hand {height}")
    check(left > right and abs((left - right) - span) < 2, f"a body facing -x drawn from the front: the left hand at "
          f"{left:.1f} px, the right at {right:.1f} (by hand {span:.1f} px apart, left on the right)")
    left, right = view["turned"]
    check(left > right and abs((left - right) - span) < 4, f"after a quarter turn the view follows: left {left:.1f}, "
          f"right {right:.1f} px")
    check(abs(view["crouched"] - height) < 1e-6, f"a crouch keeps the scale: height {view['crouched']}")


def case_live():
    patterns = make_library()
    expected = [json.loads(line) for line in run("replay", "show.bvh", "--speed", "max", "--patterns", *patterns,
                                                  "--json").splitlines()]
    expected = [(e["trigger"], e["frame"]) for e in expected if "trigger" in e]
    check(len(expected) >= 5, "the show fires a few triggers")
    server = Server("--device", "sim:show.bvh?speed=2", "--patterns", *patterns, "--start-on-connect")
    browser = cdp.Browser()
    try:
        page = browser.open(server.page("live.html"))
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
        arrived = [t["frame"] for t in triggers]
        check(arrived == sorted(arrived), f"the triggers reached the page out of their frames' order: {arrived}")
        check(all(t["delay_ms"] is not None for t in triggers), "every trigger drawn on the page")
        # How soon (frame -> event -> drawn, the 100 ms target) is bench/page_latency.py's.
        print(f"live page: {len(triggers)} triggers, as kinedex replay, in their frames' order, every one drawn; "
              f"skeleton {inked} pixels drawn")
        # A page opened after the stream started names it from `hello` (not "connecting...").
        # Opened only now: a page in the background draws nothing, and the first must draw.
        late = browser.open(server.page("live.html"))
        late.wait_for("document.getElementById('source').textContent.includes('show.bvh')", 20,
                      "a page opened late naming the stream")
        # The server stops: nothing looks live, and the page says why.
        server.stop()
        page.wait_for("document.getElementById('source').textContent.includes('server is gone')", 20,
                      "the page saying that the server is gone")
        check(page.eval("kinedexInkedPixels(document.getElementById('skeleton'))") == 0,
              "the skeleton is cleared once the server is gone")
        print("live page: a page opened late names the stream; a stopped server is said, the skeleton cleared")
    finally:
        browser.close()
        server.stop()


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def case_first_performer():
    """The live page's first performer is number 0 of the stream (the events' performer_index),
    as MIDI's CCs are, whichever body's pose arrives first: a stream of one whose second body is
    taken in late, performer 1's pose first. The events are handed to the page's own event
    source, in the order a late body's first tick may bring them; the bars follow performer 0's
    progress, not performer 1's, and the skeletons are in the stream's order (issue 34)."""
    port = free_udp_port()
    server = Server("--device", f"xsens:127.0.0.1:{port}?wait=600")
    browser = cdp.Browser()
    try:
        page = browser.open(server.page("live.html"))
        page.wait_for("window.kinedex && kinedex.connected", 30, "the page connected")
        page.eval("setPatterns([{name: 'wave', kind: 'template'}])")
        standing = [round(0.05 * j, 3) for j in range(3 * 24)]

        def give(kind, data):
            page.eval(f"events.dispatchEvent(new MessageEvent({json.dumps(kind)}, "
                      f"{{data: {json.dumps(json.dumps(data))}}}))")

        def pose(name, index, frame):
            give("pose", {"frame": frame, "t": frame / 120, "joints": standing, "features": "0" * 31,
                          "tap_dropped": 0, "performer": name, "performer_index": index})

        def progress(name, index, value):
            give("progress", {"frame": 1, "t": 0, "performer": name, "performer_index": index,
                              "patterns": [{"name": "wave", "progress": value, "distance": 0.5, "on": value > 0.5}]})

        check(page.eval("kinedex.performers.length") == 0, "a stream of one names no performer")
        pose("", 0, 1)  # the stream of one
        page.wait_for("kinedex.drawn >= 1", 10, "the first pose drawn")
        pose("Late", 1, 2)  # the late body's pose before the first one's, named
        pose("First", 0, 3)
        page.wait_for("kinedex.performers[0] === 'First' && kinedex.performers[1] === 'Late'", 10,
                      "the performers by their number")
        figures = page.eval("[...document.querySelectorAll('#bodies .body figcaption')].map(f => f.textContent)")
        check(figures == ["First", "Late"], f"the skeletons in the stream's order: {figures}")
        check(page.eval("document.querySelector('#skeleton').closest('figure').dataset.performer") == "First",
              "performer 0 draws on the first canvas")
        check(page.eval("document.getElementById('bars-whose').textContent") == "(performer First)",
              "the bars say whose: performer 0's")
        progress("Late", 1, 0.9)
        progress("First", 0, 0.25)
        progress("Late", 1, 0.8)
        page.wait_for("document.querySelector('[data-pattern=\"wave\"] .fill').style.transform === 'scaleX(0.25)'",
                      10, "the bars at performer 0's progress, not performer 1's")
        page.wait_for("(kinedex.drawnOf['First'] || 0) >= 1", 10, "performer 0's pose drawn")
        drawn = page.eval("kinedex.drawn")
        pose("Late", 1, 4)
        page.wait_for("(kinedex.drawnOf['Late'] || 0) >= 1", 10, "the late body's pose drawn")
        check(page.eval("kinedex.drawn") == drawn, "the feature strip follows performer 0, not the late body")
        print("first performer: performer 0 by its number, its bars and strip; the late body's pose first")
    finally:
        browser.close()
        server.stop()


def case_performers():
    """Two sim performers in one Xsens MVN stream (`kinedex send --to xsens:... A --with B`):
    the live page draws a skeleton for each, named by its MVN character ("0", "1"), tags every
    trigger with its performer, and each performer's triggers are as many as `kinedex replay`
    of its clip alone fires (within the network sources' tolerance, tests/live_fixtures.hpp).
    Learn from the first performer's recording goes live with both performers (issue 34)."""
    patterns = make_library()
    run("sim", "-o", "other.bvh", "--seconds", "30", "--seed", "98")
    alone = {}
    for name, clip in (("0", "show.bvh"), ("1", "other.bvh")):
        lines = run("replay", clip, "--speed", "max", "--patterns", *patterns, "--json").splitlines()
        alone[name] = sorted(e["trigger"] for e in map(json.loads, lines) if "trigger" in e)
    port = free_udp_port()
    server = Server("--device", f"xsens:127.0.0.1:{port}?performers=2&wait=60", "--patterns", *patterns)
    browser = cdp.Browser()
    sender = None
    try:
        page = browser.open(server.page("live.html"))
        page.wait_for("window.kinedex && kinedex.connected", 30, "the page connected")
        sender = subprocess.Popen([KINEDEX, "send", "--to", f"xsens:127.0.0.1:{port}", "show.bvh", "--with", "other.bvh",
                                   "--speed", "2"], cwd=WORK, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        page.wait_for("kinedex.performers.join() === '0,1' && (kinedex.drawnOf['0'] || 0) > 5 && "
                      "(kinedex.drawnOf['1'] || 0) > 5", 60, "both performers' skeletons drawn")
        page.wait_for("new Set(kinedex.triggers.map(t => t.performer)).size === 2", 60, "both performers' triggers")
        figures = page.eval("[...document.querySelectorAll('#bodies .body')].map(f => "
                            "[f.querySelector('figcaption').textContent, kinedexInkedPixels(f.querySelector('canvas'))])")
        check([f[0] for f in figures] == ["0", "1"], f"the skeletons are named {figures}")
        check(all(f[1] > 300 for f in figures), f"a skeleton is blank: {figures}")
        tagged = page.eval("[...document.querySelectorAll('#triggers li')].map(li => li.dataset.performer + ' ' + "
                           "li.textContent)")
        check(tagged and all(t.split(" ")[0] in ("0", "1") and t.split(" ")[1].startswith(t.split(" ")[0] + ":")
                             for t in tagged), f"a listed trigger names no performer: {tagged[:5]}")
        if SHOTS:
            page.screenshot(os.path.join(SHOTS, "live-performers.png"))
        # Learn with two performers: the first one's recording, learned, live in both stages.
        status, r = server.post("api/record/start")
        check(status == 200, f"record start: {status} {r}")
        # A second and a half of the first performer's poses recorded (by the stream's frames,
        # not the test's clock: a crowded machine may stream slower than real time).
        deadline = time.time() + 60
        while server.get("api/state")[1]["live"]["recording_s"] < 1.5 and time.time() < deadline:
            time.sleep(0.1)
        status, r = server.post("api/record/stop", {"label": "sway"})
        check(status == 200, f"record stop: {status} {r}")
        status, r = server.post("api/learn", {"label": "sway"})
        check(status == 200 and r.get("live") is True, f"learn with two performers did not go live: {status} {r}")
        page.wait_for("kinedex.patterns.includes('sway')", 20, "the learned pattern on the page")
        check(sender.wait(timeout=120) == 0, f"kinedex send failed: {sender.stderr.read()}")
        time.sleep(2)
        got = {}
        for t in page.eval("kinedex.triggers"):
            if t["pattern"] != "sway":
                got.setdefault(t["performer"], []).append(t["pattern"])
        for name in ("0", "1"):
            mine = sorted(got.get(name, []))
            check(abs(len(mine) - len(alone[name])) <= max(2, len(alone[name]) // 10),
                  f"performer {name}: the page has {len(mine)} triggers {mine}, its clip replayed alone "
                  f"{len(alone[name])} {alone[name]}")
        print(f"performers page: two skeletons named {[f[0] for f in figures]} ({[f[1] for f in figures]} pixels), "
              f"triggers tagged, {len(got.get('0', []))} and {len(got.get('1', []))} as replay's "
              f"{len(alone['0'])} and {len(alone['1'])}; learn went live with two performers")
    finally:
        if sender and sender.poll() is None:
            sender.terminate()
            sender.wait()
        browser.close()
        server.stop()


def case_flood():
    """A replay looped as fast as it goes fires thousands of triggers a second: the server
    sends at most five poses a second and the triggers at most four times a second, the page
    draws the poses it gets and says why there are few, lists the newest hundred triggers and
    counts the rest, gets a summary at most four times a second, and keeps a bounded record
    (it may stay open for hours). Behaviour, not speed: the limits are upper bounds over a
    window measured from outside (a loaded machine sends less, never more), and what must
    keep coming is waited for; the throughput with a page open is bench/serve_throughput.py's."""
    patterns = make_library()
    server = Server("--replay", "show.bvh", "--speed", "max", "--loop", "--patterns", *patterns)
    browser = cdp.Browser()
    try:
        page = browser.open(server.page("live.html"))
        page.wait_for("window.kinedex && kinedex.poses > 0 && kinedex.triggers.length > 0", 60, "poses and triggers")
        start = time.time()
        first = server.get("api/state")[1]["live"]
        poses, summaries = page.eval("kinedex.poses"), page.eval("kinedex.summaries.length")
        drawn = page.eval("kinedex.drawn")
        time.sleep(3)
        # The flood goes on with the page open, and the poses keep coming and being drawn.
        page.wait_for(f"kinedex.poses >= {poses + 3} && kinedex.drawn >= {drawn + 2}", 120, "more poses drawn")
        deadline = time.time() + 120
        while server.get("api/state")[1]["live"]["runs"] < first["runs"] + 2:
            check(time.time() < deadline, "the looped replay did not go round twice in 120 s with the page open")
            time.sleep(0.2)
        last = server.get("api/state")[1]["live"]
        poses, summaries = page.eval("kinedex.poses") - poses, page.eval("kinedex.summaries.length") - summaries
        drawn = page.eval("kinedex.drawn") - drawn
        listed = page.eval("document.querySelectorAll('#triggers li').length")
        kept, unlisted = page.eval("kinedex.triggers.length"), page.eval("kinedex.unlisted")
        seconds = time.time() - start  # at least the time the counts above span
        passes = last["runs"] - first["runs"]
        check(summaries <= 4 * seconds + 2, f"{summaries} summaries reached the page in {seconds:.1f} s (at most 4/s)")
        check(poses <= 5 * seconds + 2, f"{poses} poses reached the page in {seconds:.1f} s (at most 5/s)")
        # A list that held the drawing back would leave the poses undrawn; two poses in one
        # animation frame make one drawing (a busy browser may merge some).
        check(2 * drawn >= poses, f"the page drew {drawn} times for the {poses} poses it got under the flood")
        check("the skeleton shows 5 poses a second" in page.eval("document.getElementById('source').textContent"),
              "the page does not say why it shows few poses")
        check(0 < listed <= 100, f"{listed} triggers listed")
        # Triggers fired a second: at most 20 a message and a message every 250 ms list 80 a
        # second, so past that some must go unlisted (a loaded or sanitizer's build may not
        # get there; then this says nothing).
        fired = passes * last["summary"]["triggers"] / seconds
        check(fired < 100 or unlisted > 0, f"the server listed every trigger of {fired:.0f} a second")
        check(kept <= 20000, f"the page keeps {kept} trigger records")
        check(not unlisted or "more fired faster than listed" in page.eval("document.getElementById('unlisted').textContent"),
              "the page says how many it did not list")
        print(f"flood: {passes} passes in {seconds:.1f} s ({fired:.0f} triggers a second); "
              f"the page got {summaries} summaries, drew "
              f"{drawn} times for {poses} poses, lists {listed} triggers, keeps {kept}, {unlisted} unlisted")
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
        events = Events(server.url + "api/events?token=" + server.token)
        frame = lambda: (events.of("pose") or [{"frame": -1}])[-1]["frame"]  # noqa: E731
        # Examples as a performer makes them: press record as the move starts, stop as it ends.
        plan = sorted([(s, e, "jump") for s, e in jumps[:2]] + [(s, e, "other") for s, e in others[:3]])
        for start, end, label in plan:
            events.wait(lambda: frame() >= start, 60, f"frame {start}")
            status, _ = server.post("api/record/start")
            check(status == 200, "record/start")
            events.wait(lambda: frame() >= end, 60, f"frame {end}")
            status, kept = server.post("api/record/stop", {"label": label})
            check(status == 200, f"record/stop: {kept}")
        # The events from here on: the swap's may come before learn's answer does.
        swapped_at = len(events.events)
        status, learned = server.post("api/learn", {"label": "jump"})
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


# Hostile clients (issue 33): raw sockets on loopback, every count and time bounded.
import socket  # noqa: E402


def raw(port, data, timeout=5.0, read=True):
    """Sends bytes on a fresh connection; the answer's status and JSON body (None, None when closed without one)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(data)
        if not read:
            return None, None
        answer = b""
        try:
            while True:
                chunk = s.recv(65536)
                if not chunk:
                    break
                answer += chunk
                head, _, body = answer.partition(b"\r\n\r\n")
                length = re.search(rb"Content-Length: (\d+)", head, re.I)
                if length and len(body) >= int(length.group(1)):
                    break
        except socket.timeout:
            pass
    if not answer:
        return None, None
    head, _, body = answer.partition(b"\r\n\r\n")
    status = int(head.split(b" ")[1])
    return status, json.loads(body) if body else None


def make_small_library():
    run("sim", "-o", "teach_1.bvh", "--seconds", "20", "--seed", "1")
    run("learn", "--labels", "teach_1.labels.tsv", "--class", "squat", "-o", "squat.json", "--name", "squat")
    run("index", "-o", "lib.kdx", "teach_1.bvh")


def timed(what, limit, f):
    t0 = time.time()
    out = f()
    took = time.time() - t0
    check(took < limit, f"{what}: took {took:.1f} s (over {limit} s)")
    return out


def case_hostile():
    make_small_library()
    web = os.path.join(WORK, "web")
    shutil.copytree(os.path.join(os.path.dirname(KINEDEX), "..", "share", "kinedex", "web")
                    if os.path.isdir(os.path.join(os.path.dirname(KINEDEX), "..", "share", "kinedex", "web"))
                    else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "cli", "web"), web)
    with open(os.path.join(WORK, "secret.txt"), "w") as f:
        f.write("the operator's secret")
    os.symlink(os.path.join(WORK, "secret.txt"), os.path.join(web, "out.html"))
    server = Server("--replay", "teach_1.bvh", "--loop", "--index", "lib.kdx", "--patterns", "squat.json", "--web", web)
    port, token = server.port, server.token
    host = f"127.0.0.1:{port}"

    def req(method, path, headers=(), body=b""):
        lines = [f"{method} {path} HTTP/1.1", f"Host: {host}", *headers]
        return ("\r\n".join(lines) + "\r\n\r\n").encode() + body

    def api_post(path, body, extra=()):
        data = body if isinstance(body, bytes) else json.dumps(body).encode()
        return raw(port, req("POST", path, [f"X-Kinedex-Token: {token}", "Content-Type: application/json",
                                             f"Content-Length: {len(data)}", *extra], data))

    def alive(what):
        status, state = timed(f"/api/state after {what}", 3, lambda: server.get("api/state"))
        check(status == 200 and state["live"]["device"] == "teach_1.bvh", f"after {what}: /api/state {status} {state}")
    try:
        # Finding 1: record, stop with label=%FF, the events: refused, and the server serves on.
        time.sleep(0.5)
        status, body = api_post("/api/record/start", {})
        check(status == 200, f"record/start: {status} {body}")
        time.sleep(0.5)
        status, body = raw(port, req("POST", "/api/record/stop?label=%FF", [f"X-Kinedex-Token: {token}",
                                                                           "Content-Length: 0"]))
        check(status in (400, 415) and "error" in body, f"record/stop?label=%FF: {status} {body}")
        for label in (b'"\xff"', b'"\\u00ff"', b'"a b"', b'"' + b"a" * 65 + b'"', b'5'):
            status, body = api_post("/api/record/stop", b'{"label": ' + label + b'}')
            check(status == 400 and "error" in body, f"record/stop label {label!r}: {status} {body}")
        status, body = api_post("/api/learn", b'{"label": "\xff"}')
        check(status == 400 and "error" in body, f"learn label %FF: {status} {body}")
        events = Events(server.url + "api/events?token=" + token)
        events.wait(lambda: events.of("hello") and events.of("pose"), 10, "the event stream after a bad label")
        alive("a bad label")
        print("finding 1: labels %FF and others refused with JSON errors; events and state still served")

        # Finding 2: Host (DNS rebinding), Origin (another site's page), the token, POST JSON only.
        for path in ("/api/state", "/api/events?token=" + token, "/api/pattern?name=squat", "/live.html"):
            status, body = raw(port, req("GET", path, [f"X-Kinedex-Token: {token}"]).replace(
                f"Host: {host}".encode(), b"Host: evil.example"))
            check(status == 403 and "Host" in body["error"], f"Host evil.example {path}: {status} {body}")
        status, body = raw(port, req("GET", "/api/state"))
        check(status == 403 and "token" in body["error"], f"no token: {status} {body}")
        status, body = api_post("/api/learn", {"label": "squat"}, ["Origin: http://evil.example"])
        check(status == 403, f"Origin evil.example: {status} {body}")
        form = b"label=squat"
        status, body = raw(port, req("POST", "/api/learn", [f"X-Kinedex-Token: {token}",
                                                            "Content-Type: application/x-www-form-urlencoded",
                                                            f"Content-Length: {len(form)}"], form))
        check(status == 415, f"a form POST: {status} {body}")
        status, body = raw(port, req("GET", "/api/record/start", [f"X-Kinedex-Token: {token}"]))
        check(status == 404 and "error" in body, f"GET of a change: {status} {body}")
        print("finding 2: Host, Origin, token and JSON-only POST refused with 403/415")

        # Finding 6: a client's paths only inside the folders kinedex serve was given.
        answers = []
        os.symlink("/etc/passwd", os.path.join(WORK, "link.json"))
        for path in ("/etc/shadow", "/etc/passwd", "/etc/no-such-file", "/etc", "/dev/zero", "../secret.txt",
                     "link.json"):
            status, body = server.get("api/search?" + urllib.parse.urlencode({"pattern": path}))
            check(status == 400, f"search pattern={path}: {status} {body}")
            answers.append(body["error"].replace(path, "PATH"))
            status, body = server.get("api/query?" + urllib.parse.urlencode({"clip": path + "@0:10"}))
            check(status == 400, f"query clip={path}: {status} {body}")
            answers.append(body["error"].replace(path, "PATH"))
        check(len(set(answers[0::2])) == 1 and len(set(answers[1::2])) == 1,
              f"the refusals tell files apart: {set(answers)}")
        status, body = server.get("api/search?pattern=squat.json")
        check(status == 200, f"search of an offered pattern: {status} {body}")
        print("finding 6: /etc/shadow, missing files, folders, devices refused alike: " + answers[0])

        # Finding 7 (server): symlinks out of --web, %00, Content-Length -5, POST without length, a bind in use.
        status, body = raw(port, req("GET", "/out.html"))
        check(status == 404 and "secret" not in json.dumps(body), f"a link out of --web: {status} {body}")
        status, body = raw(port, req("GET", "/live.html%00.js"))
        check(status == 400 and "error" in body, f"/live.html%00.js: {status} {body}")
        status, body = timed("Content-Length: -5", 2, lambda: raw(port, req("POST", "/api/learn", [
            f"X-Kinedex-Token: {token}", "Content-Type: application/json", "Content-Length: -5"])))
        check(status == 400 and "Content-Length" in body["error"], f"Content-Length -5: {status} {body}")
        status, body = raw(port, req("POST", "/api/record/start", [f"X-Kinedex-Token: {token}",
                                                                  "Content-Type: application/json"]))
        check(status == 411 and "Content-Length" in body["error"], f"POST without Content-Length: {status} {body}")
        second = subprocess.run([KINEDEX, "serve", "--port", str(port), "--index", "lib.kdx"], cwd=WORK,
                                capture_output=True, text=True, timeout=30)
        check(second.returncode != 0 and "address in use" in second.stderr,
              f"a second server on port {port}: {second.returncode} {second.stderr}")
        print("finding 7: links out of --web, %00, Content-Length -5, a POST without length refused; "
              "a second server on the port: " + second.stderr.strip().splitlines()[-1])

        # Finding 5: bodies: a 100 MB one refused from its head, before it is sent; a chunked one refused.
        with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
            s.sendall(req("POST", "/api/learn", [f"X-Kinedex-Token: {token}", "Content-Type: application/json",
                                                 "Content-Length: 100000000"]))
            answer = s.recv(4096)
            check(b" 413 " in answer.split(b"\r\n")[0], f"a 100 MB body's head: {answer[:200]!r}")
        status, body = raw(port, req("POST", "/api/learn", [f"X-Kinedex-Token: {token}",
                                                            "Content-Type: application/json",
                                                            "Transfer-Encoding: chunked"], b"ffffff\r\n" + b"x" * 4096))
        check(status == 411, f"a chunked body: {status} {body}")
        status, body = raw(port, req("POST", "/api/learn", [f"X-Kinedex-Token: {token}",
                                                            "Content-Type: application/json",
                                                            f"Content-Length: {70 * 1024}"], b" " * (70 * 1024)))
        check(status == 413, f"a 70 KiB body: {status} {body}")
        # Heads: 30 header lines of 1,000 bytes (past kMaxHeadBytes, 16 KiB), and one line of 9,000 bytes.
        status, body = timed("a 30 KB head", 3, lambda: raw(port, req("GET", "/live.html",
                                                                      [f"X-Pad-{i}: " + "a" * 1000 for i in range(30)])))
        check(status == 431 and "error" in body, f"a 30 KB head: {status} {body}")
        status, body = raw(port, req("GET", "/live.html", ["X-Long: " + "a" * 9000]))
        check(status == 400 and "error" in body, f"a 9,000-byte header line: {status} {body}")
        alive("long heads")
        print("finding 5: a 100 MB body refused at its head (413), a chunked body 411, 70 KiB 413; "
              "a 30 KB head 431, a 9,000-byte header line 400")

        # Finding 4: held connections. 40 slowloris (a header line a second) and 300 idle connections: the page
        # and the API still answer at once, and the slow ones are closed within the request time.
        slow = []
        for _ in range(40):
            s = socket.create_connection(("127.0.0.1", port), timeout=10)
            s.sendall(f"GET /live.html HTTP/1.1\r\nHost: {host}\r\n".encode())
            slow.append(s)
        idle = [socket.create_connection(("127.0.0.1", port), timeout=10) for _ in range(300)]
        t0 = time.time()
        while time.time() - t0 < 8:
            for s in slow:
                try:
                    s.sendall(b"X-Drip: 1\r\n")
                except OSError:
                    pass
            status, _ = timed("/live.html beside 340 held connections", 2,
                              lambda: (urllib.request.urlopen(server.page("live.html"), timeout=5).status, None))
            check(status == 200, "live.html")
            alive("340 held connections")
            time.sleep(1)
        closed_by_server = 0
        for s in slow + idle:
            s.settimeout(0.2)
            try:
                closed_by_server += s.recv(1) == b""
            except (ConnectionResetError, BrokenPipeError):
                closed_by_server += 1
            except socket.timeout:
                pass
            s.close()
        check(closed_by_server >= 300, f"only {closed_by_server} of the 340 held connections were closed by the server")
        # Event streams: the token holder's at most 8; past them a JSON 503, and the API still answers.
        streams = []
        for i in range(12):
            s = socket.create_connection(("127.0.0.1", port), timeout=5)
            s.sendall(req("GET", "/api/events?token=" + token))
            head = s.recv(4096)
            streams.append((s, head))
        opened = sum(b" 200 " in h.split(b"\r\n")[0] for _, h in streams)
        refused = sum(b" 503 " in h.split(b"\r\n")[0] for _, h in streams)
        check(opened <= 8 and opened + refused == 12 and refused >= 4, f"event streams: {opened} opened, {refused} refused")
        alive("the event streams' limit")
        for s, _ in streams:
            s.close()
        print(f"finding 4: 40 slowloris and 300 idle connections: pages and API answered within 2 s each, "
              f"{closed_by_server} of 340 closed by the server; event streams {opened} (1 is the test's) + {refused} refused")
    finally:
        server.stop()


def small_asan_quarantine():
    """The environment with AddressSanitizer's quarantine cut to 16 MB (from 256). An ASan build keeps the
    blocks the program frees there before reusing them, so the server's resident memory would count up to
    256 MB the program gave back; with a small one the figure is the program's (plus ASan's shadow and red
    zones). Other builds ignore the variable, so the bound stays the Release build's."""
    env = dict(os.environ)
    env["ASAN_OPTIONS"] = ":".join(o for o in (env.get("ASAN_OPTIONS", ""), "quarantine_size_mb=16") if o)
    return env


def case_limits():
    """Recording length (--record-limit) under a replay as fast as it goes; pattern size on load; one pattern
    reader (search and replay refuse the same osc field); the --bind warning."""
    make_small_library()
    server = Server("--replay", "teach_1.bvh", "--speed", "max", "--loop", "--record-limit", "2",
                    env=small_asan_quarantine())
    try:
        time.sleep(0.5)
        status, _ = server.post("api/record/start")
        check(status == 200, "record/start")
        time.sleep(3)
        status, state = server.get("api/state")
        live = state["live"]
        check(live["recording_full"] and live["recording_s"] <= 2.0 and live["record_limit_s"] == 2,
              f"a recording past its limit: {live}")
        status, kept = server.post("api/record/stop", {"label": "a"})
        check(status == 200 and kept["frames"] <= 2 * live["fps"] and "limit" in kept["warning"], f"stop: {kept}")
        rss = int(re.search(r"VmRSS:\s+(\d+)", open(f"/proc/{server.proc.pid}/status").read()).group(1)) // 1024
        check(rss < 400, f"the server holds {rss} MB after a full-speed recording")
        print(f"recording at --speed max: stopped at {kept['frames']} frames ({live['recording_s']:.2f} s, "
              f"limit 2 s); server RSS {rss} MB")
    finally:
        server.stop()
    pattern = json.load(open(os.path.join(WORK, "squat.json")))
    big = dict(pattern, template=[pattern["template"][0]] * 3001)
    json.dump(big, open(os.path.join(WORK, "big.json"), "w"))
    for args in (["serve", "--port", "0", "--index", "lib.kdx", "--patterns", "big.json"],
                 ["search", "lib.kdx", "big.json"]):
        r = subprocess.run([KINEDEX, *args], cwd=WORK, capture_output=True, text=True, timeout=30)
        check(r.returncode != 0 and "3001 columns" in r.stderr, f"{args[0]} with 3001 columns: {r.returncode} {r.stderr}")
    json.dump(dict(pattern, osc={"address": "no-slash"}), open(os.path.join(WORK, "osc.json"), "w"))
    errors = []
    for args in (["search", "lib.kdx", "osc.json"], ["replay", "teach_1.bvh", "--speed", "max", "--patterns", "osc.json"]):
        r = subprocess.run([KINEDEX, *args], cwd=WORK, capture_output=True, text=True, timeout=60)
        check(r.returncode != 0 and "osc.address" in r.stderr, f"{args[0]} with a wrong osc field: {r.stderr}")
        errors.append(r.stderr.strip().splitlines()[-1])
    check(errors[0] == errors[1], f"search and replay refuse the osc field differently: {errors}")
    print("patterns: 3001 columns refused by serve and search; a wrong osc field by search and replay alike: "
          + errors[0])
    wide = Server("--index", "lib.kdx", "--bind", "0.0.0.0")
    wide.stop()
    warning = open(wide.err_path).read()
    check("warning" in warning and "anyone on the network" in warning, f"--bind 0.0.0.0: {warning!r}")
    print("--bind 0.0.0.0: " + warning.strip())


def case_crossorigin():
    """Another site's page in the operator's browser (a second loopback origin) tries everything a page can:
    fetch, no-cors POSTs, a text/plain form that spells JSON, an <img>, an EventSource, even with the token.
    None is obeyed: no recording starts, the operator's pattern stays as it was."""
    make_small_library()
    server = Server("--replay", "teach_1.bvh", "--loop", "--patterns", "squat.json")
    hostile_dir = os.path.join(WORK, "hostile")
    os.makedirs(hostile_dir)
    browser = cdp.Browser()
    other = None
    try:
        page = browser.open(server.page("live.html"))
        page.wait_for("window.kinedex && kinedex.poses > 5", 30, "the operator's page")
        check(page.eval("location.search.includes('token')") is False, "the token stays in the address bar")
        # An example labelled squat: a learn of squat from anyone would now replace the operator's pattern.
        check(server.post("api/record/start")[0] == 200, "record/start")
        time.sleep(1)
        check(server.post("api/record/stop", {"label": "squat"})[0] == 200, "record/stop")
        before = server.get("api/pattern?name=squat")[1]
        a = server.url
        with open(os.path.join(hostile_dir, "index.html"), "w") as f:
            f.write(f"""<!doctype html><html><body><iframe name="sink"></iframe>
<form id="f" action="{a}api/learn?label=squat&token={server.token}" method="POST" enctype="text/plain" target="sink">
<input name='{{"label":"squat","x":"' value='"}}'></form>
<script>
const A = '{a}', T = '{server.token}';
window.results = {{}};
async function attempt(name, f) {{
  try {{ const r = await f(); results[name] = r.type === 'opaque' ? 'opaque' : r.status; }}
  catch (e) {{ results[name] = 'blocked'; }}
}}
(async () => {{
  await attempt('state', () => fetch(A + 'api/state?token=' + T));
  await attempt('state_header', () => fetch(A + 'api/state', {{ headers: {{ 'X-Kinedex-Token': T }} }}));
  await attempt('record', () => fetch(A + 'api/record/start', {{ method: 'POST', mode: 'no-cors', body: '{{}}' }}));
  await attempt('learn', () => fetch(A + 'api/learn?label=squat&token=' + T,
                                     {{ method: 'POST', mode: 'no-cors', body: '{{"label":"squat"}}' }}));
  await attempt('learn_json', () => fetch(A + 'api/learn', {{ method: 'POST', body: '{{"label":"squat"}}',
      headers: {{ 'Content-Type': 'application/json', 'X-Kinedex-Token': T }} }}));
  new Image().src = A + 'api/record/start?token=' + T;
  document.getElementById('f').submit();
  const es = new EventSource(A + 'api/events?token=' + T);
  es.addEventListener('hello', () => {{ results.events = 'open'; }});
  es.onerror = () => {{ results.events = results.events || 'refused'; es.close(); }};
  setTimeout(() => {{ window.done = true; }}, 2000);
}})();
</script></body></html>""")
        other = subprocess.Popen([sys.executable, "-m", "http.server", "0", "--bind", "127.0.0.1"], cwd=hostile_dir,
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        line = other.stdout.readline()
        other_port = int(re.search(r"port (\d+)", line).group(1))
        check(other_port != server.port, "a second origin")
        hostile = browser.open(f"http://127.0.0.1:{other_port}/index.html")
        hostile.wait_for("window.done === true", 30, "the hostile page's attempts")
        results = hostile.eval("window.results")
        check(all(v in ("blocked", "opaque", "refused") for v in results.values()) and results.get("events") != "open",
              f"the hostile page read an answer: {results}")
        time.sleep(0.5)
        status, state = server.get("api/state")
        live = state["live"]
        check(not live["recording"], "a hostile page started a recording")
        check(live["examples"] == {"squat": 1}, f"examples changed: {live['examples']}")
        after = server.get("api/pattern?name=squat")[1]
        check(after == before, "a hostile page replaced the operator's squat pattern")
        check(page.eval("kinedex.poses") > 5, "the operator's page")
        print(f"cross-origin: the hostile page on port {other_port} got {results}; no recording, "
              f"the squat pattern unchanged")
    finally:
        browser.close()
        if other:
            other.terminate()
            other.wait()
        server.stop()


try:
    {"hostile": case_hostile, "limits": case_limits, "crossorigin": case_crossorigin, "endpoints": case_endpoints, "library": case_library, "live": case_live, "flood": case_flood,
     "learn": case_learn, "performers": case_performers, "first_performer": case_first_performer}[CASE]()
finally:
    shutil.rmtree(WORK, ignore_errors=True)
