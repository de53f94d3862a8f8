"""kinedex show's page in Debian's headless chromium (issue 35):

    test_show_page.py KINEDEX [SCREENSHOT_DIR]

A fresh show folder with a squat pattern put in patterns/ by hand, a looping sim performer,
two tabs of show.html. Takes recorded from one tab show in both; the arm switch set in one
is what both say, plainly; cues reach an OSC receiver (a UDP socket) only while armed."""
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402
import harness  # noqa: E402
from harness import check, fail, run  # noqa: E402

KINEDEX = os.path.abspath(sys.argv[1])
SHOTS = sys.argv[2] if len(sys.argv) > 2 else None
WORK = tempfile.mkdtemp(prefix="kinedex-show-page-")


harness.use(KINEDEX, WORK)


class OscReceiver:
    """A UDP socket on a free loopback port; addresses of the OSC messages it got."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.port = self.sock.getsockname()[1]
        self.got = []

    def drain(self):
        while True:
            try:
                data = self.sock.recv(65536)
            except BlockingIOError:
                return self.got
            self.got.append(data.split(b"\0", 1)[0].decode())


def main():
    run("sim", "-o", "teach.bvh", "--seconds", "30", "--seed", "1")
    run("sim", "-o", "loop.bvh", "--actions", "squat,wave,clap", "--seconds", "12", "--seed", "5")
    show_dir = os.path.join(WORK, "myshow")
    os.makedirs(os.path.join(show_dir, "patterns"))
    run("learn", "--labels", "teach.labels.tsv", "--class", "squat", "--name", "squat",
        "-o", os.path.join(show_dir, "patterns", "squat.json"))
    osc = OscReceiver()
    err = open(os.path.join(WORK, "show.err"), "w")
    proc = subprocess.Popen([KINEDEX, "show", show_dir, "--replay", "loop.bvh", "--loop", "--speed", "2", "--port", "0",
                             "--control-port", "0", "--osc", f"127.0.0.1:{osc.port}"], cwd=WORK,
                            stdout=subprocess.PIPE, stderr=err, text=True)
    browser = None
    try:
        line = proc.stdout.readline()
        found = re.search(r"(http://127\.0\.0\.1:\d+/)show\.html\?token=([0-9a-f]{32})", line)
        check(found, f"show did not print its address: {line!r}")
        base, token = found.group(1), found.group(2)
        browser = cdp.Browser()
        one = browser.open(base + "show.html?token=" + token)
        one.wait_for("window.kinedex && kinedex.show && kinedex.poses > 10", 60, "the show and poses")
        other = browser.open(base + "show.html")  # the token is in this origin's storage already
        other.wait_for("window.kinedex && kinedex.show", 60, "the second tab's show")
        banner = "document.getElementById('arm-banner').textContent"
        check(one.eval(banner).startswith("ARMED"), f"a new show is armed: {one.eval(banner)!r}")
        check(one.eval("kinedex.show.patterns.map(p => p.name).join()") == "squat", "the squat put in patterns/")
        # A take from the first tab, unlabelled, then one labelled: both tabs list them.
        for label in ("", "wave"):
            one.eval(f"document.getElementById('label').value = '{label}'")
            one.eval("document.getElementById('record').click()")
            other.wait_for("kinedex.recording", 10, "the other tab to see the recording")
            time.sleep(0.8)
            one.eval("document.getElementById('record').click()")
            other.wait_for("!kinedex.recording", 10, "the other tab to see it stop")
        other.wait_for("kinedex.takes.length == 2", 10, "two takes in the other tab")
        labels = other.eval("kinedex.takes.map(t => t.label)")
        check(labels == ["", "wave"], f"the takes' labels: {labels}")
        check(os.path.exists(os.path.join(show_dir, "takes", "take-0002.bvh")), "the take's file")
        # Cues while armed.
        deadline = time.time() + 20
        while time.time() < deadline and "/kinedex/trigger" not in osc.drain():
            time.sleep(0.05)
        check("/kinedex/trigger" in osc.got, "a squat cue reached the receiver while armed")
        inked = one.eval("kinedexInkedPixels(document.getElementById('skeleton'))")
        check(inked > 300, f"the skeleton is drawn ({inked} pixels)")
        if SHOTS:
            one.screenshot(os.path.join(SHOTS, "show.png"))
        # Disarmed from the second tab: both say so, nothing is sent.
        other.eval("document.getElementById('arm').click()")
        one.wait_for(banner + ".startsWith('DISARMED')", 10, "the first tab to say it is disarmed")
        time.sleep(0.2)
        osc.drain()
        sent = len(osc.got)
        time.sleep(6.5)  # more than a pass of the loop, whose squats fired above
        check(len(osc.drain()) == sent, f"{len(osc.got) - sent} messages sent while disarmed")
        if SHOTS:
            one.screenshot(os.path.join(SHOTS, "show-disarmed.png"))
        with open(os.path.join(show_dir, "show.json")) as f:
            check(json.load(f)["armed"] is False, "show.json keeps the switch")
        print(f"show page: two tabs agree on 2 takes and the switch; {sent} messages while armed, none disarmed; "
              f"skeleton {inked} pixels")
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
