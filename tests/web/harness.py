"""What every page test shares beside the browser (cdp.py): a failure said the way ctest looks
for it (a line "FAILED: ...", exit status 1), a check, and kinedex run in the test's scratch
folder. A script calls use(KINEDEX, WORK) first; on_fail(hook) adds what a failure prints
besides its message (a server's stderr)."""
import subprocess
import sys

_kinedex, _work, _hooks = None, None, []


def use(kinedex, work):
    """The kinedex binary run() runs, and the folder it runs in."""
    global _kinedex, _work
    _kinedex, _work = kinedex, work


def on_fail(hook):
    _hooks.append(hook)


def fail(message):
    print("FAILED: " + message)
    for hook in _hooks:
        try:
            hook()
        except Exception:  # what a hook would add is not worth hiding the failure
            pass
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def run(*args):
    """kinedex with `args` in the scratch folder; its standard output (an error raises)."""
    return subprocess.run([_kinedex, *args], cwd=_work, check=True, capture_output=True, text=True).stdout
