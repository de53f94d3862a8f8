"""Tests of the installed `kinedex` Python module against the `kinedex` command.

    python3 test_module.py KINEDEX_BINARY WORK_DIR

(PYTHONPATH points at the install). Each check compares the module with the command
that the contract fixes: features with `kinedex features --json`, index queries and
searches with `kinedex query/search --json`, replay triggers with `kinedex replay --json`.
"""
import json
import os
import subprocess
import sys
import unittest

import numpy as np

import kinedex

KINEDEX = sys.argv[1]
WORK = sys.argv[2]


def run_json(*args):
    out = subprocess.run([KINEDEX, *args], check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip()]


class Module(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(WORK, exist_ok=True)
        os.chdir(WORK)
        subprocess.run([KINEDEX, "sim", "-o", "session.bvh", "--seed", "3", "--seconds", "40"], check=True,
                       capture_output=True)
        subprocess.run([KINEDEX, "sim", "-o", "other.bvh", "--seed", "9", "--seconds", "30"], check=True,
                       capture_output=True)
        # sim's labels: action, start, end (frames), start_s, end_s.
        with open("session.labels.tsv") as f:
            cls.labels = [line.split("\t") for line in f.read().splitlines()[1:]]

    def clips(self, label):
        return [f"session.bvh@{row[1]}:{row[2]}" for row in self.labels if row[0] == label]

    def test_features_match_the_command(self):
        m = kinedex.read("session.bvh")
        want = run_json("features", "session.bvh", "--json")[0]
        self.assertEqual(m.frames, want["frames"])
        self.assertAlmostEqual(m.fps, want["fps"])
        self.assertEqual(m.features.shape, (m.frames, 31))
        self.assertEqual(m.features.dtype, np.uint8)
        for k, f in enumerate(want["features"]):
            self.assertEqual(kinedex.feature_names[k], f["name"])
            got = "".join("1" if v else "0" for v in m.features[:, k])
            self.assertEqual(got, f["values"], f["name"])
        self.assertEqual(m.template_features.shape, (m.frames, 39))
        for s in ("lower", "upper", "mixed"):
            self.assertEqual(len(m.segments(s)), want["segments"][s], s)

    def test_positions_are_a_body(self):
        m = kinedex.read("session.bvh")
        p = m.positions
        self.assertEqual(p.shape, (m.frames, len(kinedex.joint_names), 3))
        head, lfoot = kinedex.joint_names.index("head"), kinedex.joint_names.index("lankle")
        # Standing: the head is above the ankle on every frame (y up).
        self.assertTrue(np.all(p[:, head, 1] > p[:, lfoot, 1]))

    def test_index_query_and_search_match_the_command(self):
        idx = kinedex.Index.build(["session.bvh", "other.bvh"])
        idx.save("lib.kdx")
        self.assertEqual([m.path for m in kinedex.Index.open("lib.kdx").motions], ["session.bvh", "other.bvh"])
        example = self.clips("kick_left")[0]
        got = idx.query(example, set="lower", mode="adaptive")
        want = run_json("query", "lib.kdx", "--example", example, "--set", "lower", "--json")[0]["hits"]
        self.assertGreater(len(want), 0)
        self.assertEqual([(h["file"], h["start"], h["end"]) for h in got],
                         [(h["file"], h["start"], h["end"]) for h in want])

        kick = kinedex.learn("kick", self.clips("kick_left"), negatives=self.clips("squat") + self.clips("wave"))
        kick.save("kick.json")
        self.assertEqual(kinedex.load_pattern("kick.json").name, "kick")
        got = idx.search([kick])
        want = run_json("search", "lib.kdx", "kick.json", "--json")[0]["hits"]
        self.assertGreater(len(want), 0)
        self.assertEqual(sorted((h["file"], h["fire"]) for h in got), sorted((h["file"], h["fire"]) for h in want))

    def other_clips(self, label):
        with open("other.labels.tsv") as f:
            rows = [line.split("\t") for line in f.read().splitlines()[1:]]
        return [f"other.bvh@{row[1]}:{row[2]}" for row in rows if row[0] == label]

    def test_learn_with_performers_is_the_command_with_labels(self):
        # Two sessions, two performers: the same pattern as kinedex learn from a labels
        # file with an actor column.
        examples = self.clips("squat") + self.other_clips("squat")
        negatives = self.clips("wave") + self.other_clips("wave")
        performers = ["a"] * len(self.clips("squat")) + ["b"] * len(self.other_clips("squat"))
        negative_performers = ["a"] * len(self.clips("wave")) + ["b"] * len(self.other_clips("wave"))
        p = kinedex.learn("squat", examples, negatives=negatives, performers=performers,
                          negative_performers=negative_performers)
        p.save("squat_performers.json")
        with open("performers.tsv", "w") as f:
            f.write("file\tstart\tend\tlabel\tactor\n")
            for clips, label, who in ((examples, "squat", performers), (negatives, "wave", negative_performers)):
                for clip, actor in zip(clips, who):
                    file, span = clip.split("@")
                    start, end = span.split(":")
                    f.write(f"{file}\t{start}\t{end}\t{label}\t{actor}\n")
        out = subprocess.run([KINEDEX, "learn", "--name", "squat", "-o", "squat_cli.json", "--labels", "performers.tsv",
                              "--class", "squat"], check=True, capture_output=True, text=True).stdout
        self.assertIn("each of 2 performers left out in turn", out)
        with open("squat_performers.json") as a, open("squat_cli.json") as b:
            mine, theirs = json.load(a), json.load(b)
        for field in ("feature_set", "template", "threshold", "example_distances"):
            self.assertEqual(mine[field], theirs[field], field)
        with self.assertRaises(ValueError):
            kinedex.learn("squat", examples, performers=["a"])

    def test_replay_calls_back_what_the_command_fires(self):
        patterns = [kinedex.learn(c, self.clips(c)) for c in ("wave", "clap", "squat")]
        for p in patterns:
            p.save(p.name + ".json")
        fired = []
        summary = kinedex.replay("other.bvh", patterns, lambda name, frame, t, latency: fired.append((name, frame)))
        lines = run_json("replay", "other.bvh", "--patterns", "wave.json", "clap.json", "squat.json",
                         "--speed", "max", "--json")
        want = [(line["trigger"], line["frame"]) for line in lines if "trigger" in line]
        self.assertGreater(len(want), 0)
        self.assertEqual(fired, want)
        self.assertEqual(summary["triggers"], len(want))
        # The command's summary line and the dict name each figure alike (the latencies flat
        # in the dict: latency_p99_us for latency_us.p99); the counts are equal.
        line = next(line["summary"] for line in lines if "summary" in line)
        for count in ("frames", "triggers", "dropped", "segments", "swaps", "continuous_dropped"):
            self.assertEqual(summary[count], line[count], count)
        for measure in ("latency", "trigger_latency"):
            for q in ("p50", "p99", "max"):
                self.assertIn(f"{measure}_{q}_us", summary)
        self.assertEqual(summary["source"], line.get("source", {}))

    def test_a_callback_error_comes_back(self):
        def fail(*_):
            raise RuntimeError("from the callback")
        with self.assertRaisesRegex(RuntimeError, "from the callback"):
            kinedex.replay("other.bvh", [kinedex.learn("wave", self.clips("wave"))], fail)

    def test_a_clip_is_read_as_the_command_reads_it(self):
        example = self.clips("squat")[0]
        start, end = (int(x) for x in example.split("@")[1].split(":"))
        clip, whole = kinedex.read(example), kinedex.read("session.bvh")
        self.assertEqual((clip.start, clip.frames), (start, end - start))
        self.assertTrue(np.array_equal(clip.features, whole.features[start:end]))
        self.assertTrue(np.array_equal(clip.template_features, whole.template_features[start:end]))
        self.assertTrue(np.allclose(clip.positions, whole.positions[start:end]))

    def test_positions_are_metres(self):
        # sim writes metres: a body of adult size, the unit guessed as such.
        m = kinedex.read("session.bvh")
        self.assertEqual((m.length_unit, m.length_unit_guessed), ("m", True))
        head, lankle = kinedex.joint_names.index("head"), kinedex.joint_names.index("lankle")
        height = float(np.median(m.positions[:, head, 1] - m.positions[:, lankle, 1]))
        self.assertGreater(height, 1.2)
        self.assertLess(height, 2.0)
        named = kinedex.read("session.bvh", units="cm")
        self.assertEqual((named.length_unit, named.length_unit_guessed), ("cm", False))
        self.assertTrue(np.allclose(named.positions, m.positions * 0.01, rtol=1e-5, atol=1e-6))
        with self.assertRaisesRegex(ValueError, "units must be"):
            kinedex.read("session.bvh", units="furlong")
        # Real files in other units (../shared/data; skipped without it): Bandai Namco's in
        # centimetres, CMU's BVH conversions in theirs, HDM05's AMC in metres.
        data = os.environ.get("KINEDEX_DATA") or os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                               "../../../shared/data")
        real = [("bandai2/data/dataset-2_walk_normal_001.bvh", "cm"), ("cmu/131_01.bvh", "cmu"),
                ("cmu/02_01.amc", "m")]
        if not os.path.isdir(data):
            print(f"no shared data at {data}: the real files' units are not checked")
            return
        for path, unit in real:
            m = kinedex.read(os.path.join(data, path))
            self.assertEqual(m.length_unit, unit, path)
            # The head above the ankle while walking: an adult's, which a unit guessed wrong
            # (2.2 times or more off) would put far outside (docs/design.md, "Length units").
            height = float(np.median(m.positions[:, head, 1] - m.positions[:, lankle, 1]))
            self.assertGreater(height, 1.0, path)
            self.assertLess(height, 2.0, path)

    def test_query_features_limit_and_search_rank_as_the_command(self):
        idx = kinedex.Index.build(["session.bvh", "other.bvh"], threads=1)
        idx.save("lib2.kdx")
        self.assertEqual(idx.motions[0].path, "session.bvh")
        self.assertEqual(idx.motions[0].frames, kinedex.read("session.bvh").frames)
        example = self.clips("squat")[0]
        got = idx.query(example, features="lknee_bent,rknee_bent", limit=3)
        want = run_json("query", "lib2.kdx", "--example", example, "--features", "lknee_bent,rknee_bent",
                        "--json")[0]["hits"]
        self.assertEqual([(h["file"], h["start"]) for h in got], [(h["file"], h["start"]) for h in want[:3]])
        with self.assertRaisesRegex(ValueError, "unknown feature 'elbow'"):
            idx.query(example, features="elbow")
        squat = kinedex.learn("squat", self.clips("squat"))
        squat.save("squat_rank.json")
        got = idx.search([squat])
        want = run_json("search", "lib2.kdx", "squat_rank.json", "--json")[0]["hits"]
        self.assertEqual([round(h["rank"], 5) for h in got], [round(h["rank"], 5) for h in want])
        self.assertIn("threshold", repr(squat))
        self.assertEqual((squat.kind, squat.columns > 0, squat.threshold > 0), ("template", True, True))

    def test_replay_refuses_a_speed_it_cannot_play(self):
        with self.assertRaisesRegex(ValueError, "speed must be"):
            kinedex.replay("other.bvh", [], lambda *_: None, speed=-1)

    def test_every_function_says_what_it_does(self):
        for f in (kinedex.read, kinedex.learn, kinedex.load_pattern, kinedex.replay, kinedex.Index.build,
                  kinedex.Index.open, kinedex.Index.save, kinedex.Index.query, kinedex.Index.search,
                  kinedex.Pattern.save, kinedex.Motion.segments):
            doc = f.__doc__ or ""
            self.assertGreater(len(doc.split("\n", 2)[-1].strip()), 20, f.__name__)
            self.assertNotIn("arg0", doc, f.__name__)

    def test_bad_input_is_a_value_error_naming_the_file(self):
        with self.assertRaisesRegex(ValueError, "missing.bvh"):
            kinedex.read("missing.bvh")
        with self.assertRaisesRegex(ValueError, "no feature set 'legs'"):
            kinedex.read("session.bvh").segments("legs")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
