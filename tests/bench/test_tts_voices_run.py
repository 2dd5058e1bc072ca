"""bench/tts-voices end to end on two embedded sentences with the slow tests' trained model:
espeak-ng speaks them, synth animates them, the warped mouths are measured against s1's
tracked lips beside s1's own voice."""
import json
import os
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
TOOL = os.path.join(HERE, "..", "..", "bench", "tts-voices")


class WholeRun(unittest.TestCase):
    def test_two_sentences_in_one_synthetic_voice(self):
        model = os.path.join(os.environ["TALKHEAD_TRAINED_MODEL"], "m.thm")
        mini, bindir = os.environ["TALKHEAD_MINI"], os.path.dirname(os.environ["TALKHEAD_BIN"])
        with tempfile.TemporaryDirectory() as d:
            split = os.path.join(d, "two.txt")
            with open(os.path.join(mini, "splits", "test.txt")) as f, open(split, "w") as out:
                out.write("".join(f.readlines()[:2]))
            r = subprocess.run([TOOL, model, mini, split, os.path.join(d, "out"), "--methods", "dnn-window",
                                "--voices", "en-us", "--bin", bindir],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stderr)
            res = json.loads(r.stdout)["results"]["dnn-window"]
            self.assertEqual(res["own"]["sentences"], 2)
            tts = res["en-us"]
            self.assertEqual(tts["sentences"], 2, tts["failed"])
            self.assertEqual(tts["warped_by"]["phones"] + tts["warped_by"]["words"], 2)
            for k in ("opening_cc", "opening_cc_speech", "width_cc"):
                self.assertTrue(-1 <= tts[k] <= 1, (k, tts[k]))
                self.assertAlmostEqual(tts["loss_vs_own"][k], res["own"][k] - tts[k])
            self.assertGreater(tts["lmd_px"], 0)
            # The synthetic speech has its own length; the warped mouth has the video's frames.
            name = open(split).readline().strip()
            own_rows = open(os.path.join(d, "out", "synth", "dnn-window", "own", name, "params.csv")).read().count("\n")
            warped = open(os.path.join(d, "out", "warped", "dnn-window", "en-us", name, "params.csv")).read().count("\n")
            self.assertEqual(own_rows, warped)


if __name__ == "__main__":
    unittest.main()
