"""bench/tts-voices' warp of a synthesis onto another recording's time line, on synthetic
tracks with known answers (the tool's whole run needs a trained model: docs/methods.md)."""
import importlib.machinery
import importlib.util
import os
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
loader = importlib.machinery.SourceFileLoader("tts_voices", os.path.join(HERE, "..", "..", "bench", "tts-voices"))
spec = importlib.util.spec_from_loader("tts_voices", loader)
tts = importlib.util.module_from_spec(spec)
loader.exec_module(tts)


def segs(*items):
    """(start, end, phone, word) segments from (phone, word, seconds) items laid end to end."""
    out, t = [], 0.0
    for phone, word, d in items:
        out.append((t, t + d, phone, word))
        t += d
    return out


def write_synthesis(d, opening):
    """A synthesis directory whose frame k has point 62 at y = 0 and 66 at y = opening[k]."""
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "params.csv"), "w") as p, open(os.path.join(d, "landmarks.csv"), "w") as l:
        p.write("c0,pose_a,pose_b,pose_tx,pose_ty\n")
        l.write("frame,point,x,y\n")
        for k, o in enumerate(opening):
            p.write(f"{o},1,0,0,0\n")
            l.write(f"{k},62,0,0\n{k},66,0,{o}\n")


def read_opening(d):
    ys = {}
    with open(os.path.join(d, "landmarks.csv")) as f:
        lines = f.readlines()[1:]
    for line in lines:
        k, p, _, y = line.split(",")
        if int(p) == 66:
            ys[int(k)] = float(y)
    return [ys[k] for k in sorted(ys)]


class Anchors(unittest.TestCase):
    def test_same_phones_anchor_every_boundary(self):
        a = segs(("SIL", "sil", 0.5), ("B", "bin", 0.1), ("IH", "bin", 0.1), ("N", "bin", 0.1), ("SIL", "sil", 0.2))
        b = segs(("SIL", "sil", 0.2), ("B", "bin", 0.2), ("IH", "bin", 0.3), ("N", "bin", 0.1), ("SIL", "sil", 0.4))
        pairs, kind = tts.anchors(a, b)
        self.assertEqual(kind, "phones")
        want = [(0.0, 0.0), (0.5, 0.2), (0.6, 0.4), (0.7, 0.7), (0.8, 0.8), (1.0, 1.2)]
        self.assertEqual(len(pairs), len(want))
        for (x, y), (wx, wy) in zip(pairs, want):
            self.assertAlmostEqual(x, wx)
            self.assertAlmostEqual(y, wy)

    def test_other_pronunciations_anchor_the_words(self):
        a = segs(("SIL", "sil", 0.5), ("DH", "the", 0.1), ("AH", "the", 0.1), ("K", "cat", 0.3), ("SIL", "sil", 0.1))
        b = segs(("SIL", "sil", 0.1), ("DH", "the", 0.1), ("IY", "the", 0.2), ("K", "cat", 0.2), ("SIL", "sil", 0.1))
        pairs, kind = tts.anchors(a, b)
        self.assertEqual(kind, "words")
        xs = [round(x, 6) for x, _ in pairs]
        self.assertEqual(xs, [0.0, 0.5, 0.7, 1.0, 1.1])  # 0.7: one boundary between the two words

    def test_other_words_cannot_be_warped(self):
        a = segs(("B", "bin", 0.1), ("IH", "bin", 0.1))
        b = segs(("P", "pin", 0.1), ("IH", "pin", 0.1))
        self.assertEqual(tts.anchors(a, b), (None, "none"))


class Warp(unittest.TestCase):
    def test_a_recording_twice_as_slow_is_warped_back_frame_by_frame(self):
        # The synthesis (50 frames) is a ramp over a recording twice the length of s1's (25
        # frames): warped, s1's frame k sits at the synthesis' time 2 t_k.
        slow = [float(k) for k in range(50)]
        with tempfile.TemporaryDirectory() as d:
            write_synthesis(os.path.join(d, "in"), slow)
            tts.warp_synthesis(os.path.join(d, "in"), os.path.join(d, "out"), [(0.0, 0.0), (1.0, 2.0)], 25)
            got = read_opening(os.path.join(d, "out"))
        self.assertEqual(len(got), 25)
        for k, y in enumerate(got):
            want = min(max(2 * (k + 0.5) - 0.5, 0.0), 49.0)  # frame position 2 t_k * 25 - 0.5
            self.assertAlmostEqual(y, want, places=9)

    def test_identity_anchors_keep_the_synthesis(self):
        track = [0.0, 3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0]
        with tempfile.TemporaryDirectory() as d:
            write_synthesis(os.path.join(d, "in"), track)
            tts.warp_synthesis(os.path.join(d, "in"), os.path.join(d, "out"), [(0.0, 0.0), (0.4, 0.4)], 10)
            got = read_opening(os.path.join(d, "out"))
            with open(os.path.join(d, "out", "params.csv")) as f:
                params = f.read().splitlines()
        for y, want in zip(got, track):
            self.assertAlmostEqual(y, want, places=9)
        self.assertEqual(params[0], "c0,pose_a,pose_b,pose_tx,pose_ty")
        self.assertEqual(len(params), 11)


if __name__ == "__main__":
    unittest.main()
