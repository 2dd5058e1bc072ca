"""The Python module without a model: import, MFCC, labels, errors (seconds)."""
import os
import unittest

import numpy as np
import talkhead

MINI = os.environ["TALKHEAD_MINI"]
VIDEO = os.path.join(MINI, "video", "bbaf3s.mpg")


class Quick(unittest.TestCase):
    def test_mfcc_one_row_per_video_frame(self):
        f = talkhead.mfcc(VIDEO)
        self.assertIsInstance(f, np.ndarray)
        self.assertEqual(f.shape, (75, 20))
        self.assertTrue(np.isfinite(f).all())

    def test_label_by_transcript_and_alignment(self):
        segs = talkhead.label(VIDEO, transcript="bin blue at f three soon")
        words = [w for (_, _, _, w) in segs if w != "sil"]
        self.assertEqual(words[0], "bin")
        for start, end, phone, word in segs:
            self.assertLess(start, end)
        aligned = talkhead.label(VIDEO, align=os.path.join(MINI, "align", "bbaf3s.align"))
        self.assertEqual([p for (_, _, p, _) in aligned][:2], [p for (_, _, p, _) in segs][:2])

    def test_errors_carry_the_file_and_the_message(self):
        with self.assertRaises(talkhead.Error) as e:
            talkhead.Model.load("/nonexistent/model.thm")
        self.assertIn("/nonexistent/model.thm", str(e.exception))
        with self.assertRaises(talkhead.Error) as e:
            talkhead.mfcc("/nonexistent/line.wav")
        self.assertIn("/nonexistent/line.wav", str(e.exception))
        with self.assertRaises(ValueError):
            talkhead.label(VIDEO, transcript="x", recognize=True)


if __name__ == "__main__":
    unittest.main()
