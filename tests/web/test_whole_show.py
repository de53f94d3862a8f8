"""A whole show, run from its page in Debian's headless chromium (issue 35, "Done when"):

    test_whole_show.py KINEDEX CUE_RECEIVERS [SCREENSHOT_DIR]

`kinedex show` on a fresh folder, its stream a VMC performer (`kinedex send`). From the page:
three takes each of squat and kick_left, recorded as a performer makes them (Record as the move
starts, Stop as it ends), both learned; squat mapped to an OSC cue (/cue/squat), kick_left to a
MIDI note (channel 2, note 64, velocity 90); the show armed. A new performer is sent: the
cues reach a liblo server and a JACK MIDI receiver (CUE_RECEIVERS: tests/cue_receivers.cpp,
a jackd -d dummy of its own) on the frames `kinedex replay` gives for the same clip with the
show's pattern files. Then the show is killed (SIGKILL), started again on the same folder
with nothing on its command line but the folder, and the same performer gives the same cues.

Tolerances. OSC cues carry the stream's frame. The show numbers VMC frames from the
sender's clock, but a new send is a new run that takes the next number: the show's numbers
are the clip's plus an offset (the frames before), the median of the cues' differences.
The patterns match every 4th frame of a 120 frames/s stream (30 a second); replay's 4th
frames are the clip's 0, 4, 8..., the first pass's are counted from the show's start, so
the two see different frames of the same motion: there each cue is within one such step
(4 frames) of replay's. The show started again numbers the performer's frames from 0, as
replay does: each cue within 1 frame, as for the other network sources
(tests/live_fixtures.hpp). MIDI notes carry no frame: each note on is checked against the
OSC message of the same trigger (kick_left also goes to the plain OSC target, with its frame),
both received on one steady clock: at most one JACK period apart (the note waits for the
next cycle) plus 40 ms (three processes' scheduling on a loaded two-core machine)."""
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402
import harness  # noqa: E402
from harness import check, fail, run  # noqa: E402

KINEDEX = os.path.abspath(sys.argv[1])
RECEIVERS = os.path.abspath(sys.argv[2])
SHOTS = sys.argv[3] if len(sys.argv) > 3 else None
WORK = tempfile.mkdtemp(prefix="kinedex-whole-show-")
LABELS = ("squat", "kick_left")
MIDI_CUE = {"channel": 2, "note": 64, "velocity": 90}
FRAME_SLACK = 1
DECIMATION_SLACK = 4  # 120 frames/s matched at 30 (the sim performer's rate over learn's)
TIME_SLACK_S = 0.040


def print_show_err():
    """What the show said of its stream (frames lost, late, other senders), on a failure."""
    with open(os.path.join(WORK, "show.err")) as f:
        print("show's stderr (last lines):\n" + "".join(f.readlines()[-15:]))


harness.use(KINEDEX, WORK)
harness.on_fail(print_show_err)


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def action_span(clip, action):
    """(start, end) frames of the first `action` in the clip's labels."""
    with open(os.path.join(WORK, clip.replace(".bvh", ".labels.tsv"))) as f:
        for line in f.read().splitlines()[1:]:
            name, start, end, _, _ = line.split("\t")
            if name == action:
                return int(start), int(end)
    fail(f"{clip} has no {action}")


class Receivers:
    """tests/cue_receivers.cpp: a JACK server and MIDI receiver, a liblo server."""

    def __init__(self):
        self.proc = subprocess.Popen([RECEIVERS], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.ready = json.loads(self.proc.stdout.readline())

    def ask(self, line):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()

    def connect(self, port):
        self.ask("connect " + port)
        return json.loads(self.proc.stdout.readline())["connected"]

    def dump(self):
        self.ask("dump")
        midi, osc = [], []
        while True:
            m = json.loads(self.proc.stdout.readline())
            if "end" in m:
                return midi, osc
            (midi if "midi" in m else osc).append(m)

    def close(self):
        try:
            self.ask("quit")
            self.proc.wait(timeout=10)
        except (BrokenPipeError, subprocess.TimeoutExpired):
            self.proc.kill()


class Show:
    def __init__(self, args, env):
        self.err = open(os.path.join(WORK, "show.err"), "a")
        self.proc = subprocess.Popen([KINEDEX, "show", *args], cwd=WORK, env=env, stdout=subprocess.PIPE,
                                     stderr=self.err, text=True)
        line = self.proc.stdout.readline()
        found = re.search(r"(http://127\.0\.0\.1:\d+/)show\.html\?token=([0-9a-f]{32})", line)
        if not found:
            self.err.flush()
            with open(os.path.join(WORK, "show.err")) as f:
                fail(f"show did not print its address: {line!r}; stderr: {f.read()[-2000:]}")
        self.url = found.group(1) + "show.html?token=" + found.group(2)

    def kill(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()


# The VMC source keeps to one sender until it is silent for 2 s (docs/devices.md), and each
# `kinedex send` is a sender of its own (another UDP port): the next one waits that long.
SENDER_SILENCE_S = 2.2


def send(vmc_port, clip):
    time.sleep(SENDER_SILENCE_S)
    return subprocess.Popen([KINEDEX, "send", "--to", f"vmc:127.0.0.1:{vmc_port}", clip], cwd=WORK,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def set_cell(page, pattern, column, value):
    """Types `value` into a pattern's row's input in `column` of the cue table, as a user would."""
    page.eval(f"""(() => {{
      const row = document.querySelector('#patterns tr[data-pattern="{pattern}"]');
      const i = row.cells[{column}].querySelector('input');
      i.value = {json.dumps(value)};
      i.dispatchEvent(new Event('change'));
    }})()""")


def expect_cues(midi, osc, want, what, rate, frame_slack):
    """The cues of one pass of the new performer against replay's triggers `want`, each
    within `frame_slack` frames."""
    squats = [t for t in want if t["trigger"] == "squat"]
    kick_lefts = [t for t in want if t["trigger"] == "kick_left"]
    check(len(squats) >= 2 and len(kick_lefts) >= 2, f"replay fires squat {len(squats)} and kick_left {len(kick_lefts)} times")
    # OSC: squat at its own address, NAME FRAME TIME; the frames replay's plus one offset.
    got = [m["args"][1] for m in osc if m["osc"] == "/cue/squat"]
    check(len(got) == len(squats), f"{what}: {len(got)} /cue/squat cues for replay's {len(squats)} squats "
                                   f"(got frames {got}, replay {[t['frame'] for t in squats]})")
    offset = sorted(g - t["frame"] for g, t in zip(got, squats))[len(got) // 2]
    for g, t in zip(got, squats):
        check(abs(g - offset - t["frame"]) <= frame_slack,
              f"{what}: squat cue at frame {g - offset}, replay's at {t['frame']} (offset {offset})")
    # kick_left's trigger at the plain target (no cue of its own there): the frames its notes are for.
    twins = [m for m in osc if m["osc"] == "/kinedex/trigger" and m["args"][0] == "kick_left"]
    frames = [m["args"][1] - offset for m in twins]
    check(len(frames) == len(kick_lefts) and all(abs(f - t["frame"]) <= frame_slack for f, t in zip(frames, kick_lefts)),
          f"{what}: kick_left triggers at frames {frames}, replay's at {[t['frame'] for t in kick_lefts]}")
    check(not any(m["osc"] == "/kinedex/trigger" and m["args"][0] == "squat" for m in osc),
          f"{what}: squat's own cue replaces the plain one")
    # MIDI: one note on per kick_left trigger, its cue's, each with its trigger's OSC twin (the same
    # trigger handed to both sinks): a JACK cycle's wait and the machine's scheduling apart.
    status_on = 0x90 | (MIDI_CUE["channel"] - 1)
    ons = [m for m in midi if m["midi"][0] & 0xF0 == 0x90]
    offs = [m for m in midi if m["midi"][0] & 0xF0 == 0x80]
    check(len(ons) == len(kick_lefts), f"{what}: {len(ons)} note ons for replay's {len(kick_lefts)} kick_lefts: {ons}")
    check(len(offs) == len(ons), f"{what}: {len(offs)} note offs for {len(ons)} note ons")
    slack_ms = 1000 * (TIME_SLACK_S + RECEIVERS_PERIOD / rate)
    worst = 0.0
    for on, twin in zip(ons, twins):
        check(on["midi"] == [status_on, MIDI_CUE["note"], MIDI_CUE["velocity"]], f"{what}: note on {on['midi']}")
        apart_ms = (on["ns"] - twin["ns"]) / 1e6
        worst = max(worst, abs(apart_ms))
        check(abs(apart_ms) <= slack_ms, f"{what}: a kick_left note {apart_ms:.1f} ms from its trigger's OSC message")
    return len(got), len(ons), offset, worst


RECEIVERS_PERIOD = 256


def main():
    global RECEIVERS_PERIOD
    receivers = Receivers()
    if "unavailable" in receivers.ready:
        print("SKIPPED: " + receivers.ready["unavailable"])
        return
    if not (shutil.which("chromium") or shutil.which("chromium-browser")):
        print("SKIPPED: chromium is not installed")
        receivers.close()
        return
    RECEIVERS_PERIOD = receivers.ready["period"]
    rate = receivers.ready["rate"]
    env = dict(os.environ, JACK_DEFAULT_SERVER=receivers.ready["jack_server"])
    # Takes by three performers (seeds), each a clip of one move; the new performer another.
    clips = {(label, seed): f"{label}_{seed}.bvh" for label in LABELS for seed in (1, 2, 3)}
    for (label, seed), clip in clips.items():
        run("sim", "-o", clip, "--actions", label, "--seed", str(seed))
    # Idle first: the show's stream has the takes before it, replay's nothing; both see idle.
    run("sim", "-o", "new.bvh", "--actions", "idle,squat,kick_left,squat,kick_left,idle", "--seed", "21")
    show_dir = os.path.join(WORK, "myshow")
    vmc = free_udp_port()
    show = Show([show_dir, "--device", f"vmc:{vmc}", "--port", "0", "--control-port", "0", "--osc",
                 f"127.0.0.1:{receivers.ready['osc_port']}", "--midi", "--disarmed"], env)
    browser = None
    started = time.time()
    try:
        check(receivers.connect("kinedex") == "kinedex:kinedex", "the show's virtual MIDI port")
        browser = cdp.Browser()
        page = browser.open(show.url)
        page.wait_for("window.kinedex && kinedex.show", 30, "the show page")
        banner = "document.getElementById('arm-banner').textContent"
        check(page.eval(banner).startswith("DISARMED"), f"--disarmed: {page.eval(banner)!r}")
        # Three takes of each label, as a performer makes them.
        for n, ((label, seed), clip) in enumerate(sorted(clips.items(), key=lambda c: (c[0][1], LABELS.index(c[0][0])))):
            start, end = action_span(clip, label)
            page.eval(f"document.getElementById('label').value = '{label}'")
            seen = page.eval("latestPose ? latestPose.frame : -1")
            sender = send(vmc, clip)
            # The clip's frames as the page sees them (the sender's start-up is no part of it).
            page.wait_for(f"latestPose && latestPose.frame > {seen}", 10, f"take {n + 1}'s performer on the page")
            first = page.eval("latestPose.frame")
            page.wait_for(f"latestPose.frame >= {first + start}", 10, f"take {n + 1}'s move")
            page.eval("document.getElementById('record').click()")
            page.wait_for("kinedex.recording", 5, f"take {n + 1} recording")
            try:
                page.wait_for(f"latestPose.frame >= {first + end}", 10, f"take {n + 1}'s move to end")
            except AssertionError as e:
                fail(f"{e}: seen {seen} first {first} span {start}-{end} now {page.eval('latestPose.frame')}")
            page.eval("document.getElementById('record').click()")
            try:
                page.wait_for(f"!kinedex.recording && kinedex.takes.length == {n + 1}", 5, f"take {n + 1} kept")
            except AssertionError as e:
                said = page.eval("document.getElementById('messages').innerText")
                fail(f"{e}; the page says: {said!r}")
            sender.wait()
        labels = page.eval("kinedex.takes.map(t => t.label).join()")
        check(labels == "squat,kick_left,squat,kick_left,squat,kick_left", f"the takes' labels: {labels}")
        for label in LABELS:
            page.eval(f"document.getElementById('learn-label').value = '{label}';"
                      "document.getElementById('learn').click()")
            page.wait_for(f"kinedex.show.patterns.some(p => p.name == '{label}' && p.loaded)", 60, f"{label} learned")
        # MIDI out gave each learned pattern a note; squat's cue is OSC only, kick_left's a note of its own.
        set_cell(page, "squat", 3, "/cue/squat")
        page.wait_for("kinedex.show.patterns.find(p => p.name == 'squat').osc", 5, "squat's OSC cue")
        set_cell(page, "squat", 4, "")
        page.wait_for("!kinedex.show.patterns.find(p => p.name == 'squat').midi", 5, "squat's MIDI cue removed")
        set_cell(page, "kick_left", 4, f"{MIDI_CUE['channel']}:{MIDI_CUE['note']}@{MIDI_CUE['velocity']}")
        page.wait_for(f"(kinedex.show.patterns.find(p => p.name == 'kick_left').midi || {{}}).note == {MIDI_CUE['note']}",
                      5, "kick_left's MIDI cue")
        page.eval("document.getElementById('arm').click()")
        page.wait_for(banner + ".startsWith('ARMED')", 5, "armed")
        with open(os.path.join(show_dir, "show.json")) as f:
            saved = json.load(f)
        check(saved["armed"] and saved["patterns"]["squat"]["osc"]["address"] == "/cue/squat"
              and "midi" not in saved["patterns"]["squat"] and saved["patterns"]["kick_left"]["midi"]["note"] == 64,
              f"show.json keeps the cues and the switch: {saved}")
        set_up_s = time.time() - started
        # What replay fires for the new performer with the show's pattern files.
        patterns = sorted(os.path.join(show_dir, "patterns", f) for f in os.listdir(os.path.join(show_dir, "patterns")))
        want = [json.loads(line) for line in run("replay", "new.bvh", "--speed", "max", "--json", "--patterns",
                                                  *patterns).splitlines()]
        want = [t for t in want if "trigger" in t]
        before_midi, before_osc = receivers.dump()
        send(vmc, "new.bvh").wait()
        time.sleep(0.5)  # the last note off (0.2 s) on its way
        midi, osc = receivers.dump()
        first = expect_cues(midi[len(before_midi):], osc[len(before_osc):], want, "first run", rate, DECIMATION_SLACK)
        if SHOTS:
            page.screenshot(os.path.join(SHOTS, "show-cues.png"))
        # Killed at once, started again on the folder alone: the same performer, the same cues.
        show.kill()
        browser.close()
        browser = None
        show = Show([show_dir, "--port", "0"], env)
        check(receivers.connect("kinedex") == "kinedex:kinedex", "the show's virtual MIDI port after the restart")
        browser = cdp.Browser()
        page = browser.open(show.url)
        page.wait_for("window.kinedex && kinedex.show && kinedex.takes.length == 6", 30, "the restarted show page")
        check(page.eval(banner).startswith("ARMED"), f"the switch after the restart: {page.eval(banner)!r}")
        before_midi, before_osc = receivers.dump()
        send(vmc, "new.bvh").wait()
        time.sleep(0.5)
        midi, osc = receivers.dump()
        again = expect_cues(midi[len(before_midi):], osc[len(before_osc):], want, "after SIGKILL and restart", rate, FRAME_SLACK)
        if SHOTS:
            page.screenshot(os.path.join(SHOTS, "show-restarted.png"))
        print(f"whole show: 6 takes recorded and 2 patterns learned and mapped from the page in {set_up_s:.0f} s; "
              f"{first[0]} OSC squat cues and {first[1]} MIDI kick_left notes on replay's frames (offset {first[2]}, "
              f"notes within {first[3]:.1f} ms of their triggers' OSC), the same after SIGKILL and restart ({again[0]} and {again[1]}, "
              f"within {again[3]:.1f} ms); {time.time() - started:.0f} s in all")
    finally:
        if browser:
            browser.close()
        if show.proc.poll() is None:
            show.proc.terminate()
            try:
                show.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                show.proc.kill()
                fail("show did not stop on SIGTERM within 30 s")
        receivers.close()


try:
    main()
finally:
    shutil.rmtree(WORK, ignore_errors=True)
