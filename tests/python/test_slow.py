"""The Python module end to end: train a small model, animate, evaluate (about a minute)."""
import os
import tempfile
import unittest

import numpy as np
import talkhead

MINI = os.environ["TALKHEAD_MINI"]
VIDEO = os.path.join(MINI, "video", "bbaf3s.mpg")
SMALL = {"max_frames": 20, "texture_scale": 0.25, "train_iterations": 10, "dnn_hidden": 32, "dnn_depth": 1,
         "dnn_epochs": 3, "stream_hidden": 32, "stream_depth": 1}


class EndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="talkhead-python-")
        names = open(os.path.join(MINI, "splits", "train.txt")).read().split()
        cls.train = os.path.join(cls.dir, "train.txt")
        cls.val = os.path.join(cls.dir, "validation.txt")
        open(cls.train, "w").write("\n".join(names[:8]) + "\n")
        open(cls.val, "w").write("\n".join(names[8:11]) + "\n")
        cls.cache = os.path.join(cls.dir, "cache")
        cls.model = talkhead.train(MINI, split=cls.train, validation=cls.val, cache=cls.cache, options=SMALL)

    def test_methods_and_scores(self):
        self.assertIn("ssgpdm-vlmm-optimise", self.model.methods)
        self.assertIn("dnn-window-audio", self.model.methods)
        self.assertEqual(len(self.model.validation_scores), 2 * len(self.model.methods))

    def test_animate_returns_arrays_and_states(self):
        r = self.model.animate(VIDEO, transcript="bin blue at f three soon", method="ssgpdm-vlmm-optimise")
        self.assertEqual(r.method, "ssgpdm-vlmm-optimise")
        self.assertEqual(r.params.shape, (75, self.model.params))
        self.assertEqual(r.landmarks.shape, (75, 68, 2))
        lips = r.landmarks[:, 48:68, :]
        self.assertTrue(np.isfinite(lips).all())
        # All 68 points: the model's background frame has a face, so none is missing.
        self.assertTrue(np.isfinite(r.landmarks).all())
        self.assertEqual(len(r.states), 75)
        self.assertIsNotNone(r.score)
        default = self.model.animate(VIDEO, align=os.path.join(MINI, "align", "bbaf3s.align"))
        self.assertIn(default.method, self.model.methods)
        self.assertIn("aligned", default.chosen_by)
        # The speaker's own voice (a training sentence), judged and not taken for another.
        self.assertIsNotNone(default.voice_ratio)
        self.assertLess(default.voice_ratio, 1.12)
        self.assertIsNone(r.voice_ratio)  # a method asked for: not judged
        self.assertEqual(default.frequency_warp, 1.0)  # aligned as it is
        self.assertEqual(default.warnings, [])
        # The same line from the file's bytes (an upload): the same animation.
        with open(VIDEO, "rb") as f:
            uploaded = self.model.animate(f.read(), name="upload.mpg", align=os.path.join(MINI, "align", "bbaf3s.align"))
        np.testing.assert_array_equal(uploaded.params, default.params)

    def test_round_trip_output_files_and_errors(self):
        path = os.path.join(self.dir, "m.thm")
        self.model.save(path)
        back = talkhead.Model.load(path)
        self.assertEqual(back.methods, self.model.methods)
        out = os.path.join(self.dir, "out")
        r = back.animate(VIDEO, transcript="bin blue at f three soon", method="dnn-window", output=out)
        self.assertTrue(os.path.getsize(os.path.join(out, "video.mp4")) > 1000)
        self.assertEqual(r.params.shape[0], 75)
        with self.assertRaises(talkhead.Error) as e:
            back.animate(VIDEO, transcript="bin", method="dnn-windw")
        self.assertIn("dnn-windw", str(e.exception))
        with self.assertRaises(talkhead.Error) as e:
            back.animate(os.path.join(self.dir, "missing.wav"), transcript="bin")
        self.assertIn("missing.wav", str(e.exception))

    def test_evaluate_is_a_dict_of_methods(self):
        test = os.path.join(self.dir, "test.txt")
        open(test, "w").write("bbaf3s\n")
        e = talkhead.evaluate(self.model, MINI, split=test, methods=["dnn-window", "mean-face"], cache=self.cache)
        self.assertEqual(e["sentences"], 1)
        self.assertEqual([m["name"] for m in e["methods"]], ["dnn-window", "mean-face"])
        self.assertEqual(e["methods"][1]["acc"], 0)


if __name__ == "__main__":
    unittest.main()
