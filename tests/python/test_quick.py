"""The Python module without a model: import, MFCC, labels, errors (seconds)."""
import json
import os
import subprocess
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
        # Takes as files: each must be media, one transcript each; a corpus or files, not both.
        with self.assertRaises(talkhead.Error) as e:
            talkhead.train(files=[VIDEO], transcripts=["a.txt", "b.txt"])
        self.assertIn("2 transcripts for 1 takes", str(e.exception))
        with self.assertRaises(talkhead.Error) as e:
            talkhead.train(files=["/nonexistent/take.mp4"])
        self.assertIn("/nonexistent/take.mp4: no such media file or corpus directory", str(e.exception))
        with self.assertRaises(ValueError):
            talkhead.train()

    def test_the_cli_and_python_give_training_the_same_options(self):
        python = talkhead.train_options({"dnn_hidden": 48, "dnn_depth": 3, "dnn_epochs": 7, "seed": 5,
                                         "max_frames": 30, "stream_hidden": 64, "dnn_voices": ["7:3", "-3:-2"],
                                         "dnn_coefficients": 10, "phones_network": False})
        cli = json.loads(subprocess.run(
            [os.environ["TALKHEAD_BIN"], "train", MINI, "--print-options", "--dnn-hidden", "48", "--dnn-depth", "3",
             "--dnn-epochs", "7", "--seed", "5", "--max-frames", "30", "--stream-hidden", "64",
             "--dnn-voices=7:3,-3:-2", "--dnn-coefficients", "10", "--no-phones-network"],
            check=True, capture_output=True, text=True).stdout)
        self.assertEqual(python, cli)
        self.assertEqual(cli["voice_shifts"], ["7:3", "-3:-2"])
        self.assertEqual(cli["network_coefficients"], 10)
        with self.assertRaises(ValueError):
            talkhead.train_options({"dnn_voices": ["7"]})
        # The documented rule: the window networks share --dnn-*, the stream network keeps its size
        # and takes the schedule and the seed.
        self.assertEqual(cli["dnn_window_audio"]["hidden"], 48)
        self.assertEqual(cli["dnn_stream"]["hidden"], 64)
        self.assertEqual(cli["dnn_stream"]["depth"], 2)
        self.assertEqual(cli["dnn_stream"]["max_epochs"], 7)
        self.assertEqual(cli["dnn_stream"]["seed"], 5)
        # --dnn-hidden alone leaves the stream network at its own size.
        alone = talkhead.train_options({"dnn_hidden": 48})
        self.assertEqual(alone["dnn_window_audio"]["hidden"], 48)
        self.assertEqual(alone["dnn_stream"]["hidden"], 256)
        # methods= is train --methods: names or aliases, as the registry's names.
        only = talkhead.train_options({"methods": ["dnn-window", "optimise"]})
        cli_only = json.loads(subprocess.run(
            [os.environ["TALKHEAD_BIN"], "train", MINI, "--print-options", "--methods", "dnn-window,optimise"],
            check=True, capture_output=True, text=True).stdout)
        self.assertEqual(only["methods"], ["dnn-window", "ssgpdm-vlmm-optimise"])
        self.assertEqual(only, cli_only)
        with self.assertRaises(Exception):
            talkhead.train_options({"methods": ["no-such-method"]})

    def test_media_as_bytes_reads_as_the_file_does(self):
        with open(VIDEO, "rb") as f:
            data = f.read()
        np.testing.assert_array_equal(talkhead.mfcc(data), talkhead.mfcc(VIDEO))
        np.testing.assert_array_equal(talkhead.mfcc(bytearray(data)), talkhead.mfcc(VIDEO))
        align = os.path.join(MINI, "align", "bbaf3s.align")
        self.assertEqual(talkhead.label(data, align=align), talkhead.label(VIDEO, align=align))
        # Bad bytes: an error naming what name= calls them.
        with self.assertRaises(talkhead.Error) as e:
            talkhead.mfcc(data[:4000], name="upload.mpg")
        self.assertTrue(str(e.exception).startswith("upload.mpg: "), str(e.exception))
        with self.assertRaises(talkhead.Error) as e:
            talkhead.label(b"", name="empty.wav", align=align)
        self.assertEqual(str(e.exception), "empty.wav: empty file")

    def test_method_types_are_the_registry(self):
        names = [t["name"] for t in talkhead.method_types()]
        self.assertIn("sgpdm-sparse", names)
        self.assertEqual(names[0], "ssgpdm-vlmm-optimise")


if __name__ == "__main__":
    unittest.main()
