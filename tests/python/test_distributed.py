"""talkhead.distributed on loopback: a LocalCluster of two single-threaded worker processes, and
dask-scheduler with two dask-worker processes started as a user starts them on a cluster. Each
result is compared with what the command-line program makes of the same inputs on one machine."""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

from distributed import Client, LocalCluster

import talkhead
import talkhead.distributed as thd

MINI = os.environ["TALKHEAD_MINI"]
BIN = os.environ["TALKHEAD_BIN"]
CACHE = os.environ["TALKHEAD_CACHE"]
OPTIONS = {"dnn_epochs": 3, "dnn_hidden": 64, "train_iterations": 30, "max_frames": 40}
FLAGS = ["--dnn-epochs", "3", "--dnn-hidden", "64", "--train-iterations", "30", "--max-frames", "40"]


def names(split, count):
    with open(os.path.join(MINI, "splits", split)) as f:
        return [line.strip() for line in f if line.strip()][:count]


def transcript(name):
    with open(os.path.join(MINI, "align", name + ".align")) as f:
        return " ".join(w for _, _, w in (line.split() for line in f) if w not in ("sil", "sp"))


def bytes_of(path):
    with open(path, "rb") as f:
        return f.read()


class Fixture:
    """Splits of the embedded corpus and the model `talkhead train` makes of them."""

    def __init__(self):
        self.dir = tempfile.mkdtemp(prefix="talkhead-distributed-")
        self.train = self.split("train", names("train.txt", 12))
        self.validation = self.split("validation", names("test.txt", 4))
        self.test = self.split("test", names("test.txt", 10)[4:8])
        self.model = os.path.join(self.dir, "cli.thm")
        subprocess.run([BIN, "--quiet", "train", MINI, "--split", self.train, "--validation", self.validation,
                        "-o", self.model, "--cache", CACHE] + FLAGS, check=True, stdout=subprocess.DEVNULL,
                       timeout=300)

    def split(self, name, sentences):
        path = os.path.join(self.dir, name + ".txt")
        with open(path, "w") as f:
            f.write("\n".join(sentences) + "\n")
        return path

    def train_with(self, client, out):
        return thd.train(client, MINI, split=self.train, validation=self.validation, out=out, cache=CACHE,
                         options=OPTIONS)


FIXTURE = None


def setUpModule():
    global FIXTURE
    FIXTURE = Fixture()


def tearDownModule():
    shutil.rmtree(FIXTURE.dir, ignore_errors=True)


class LocalClusterTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address=None)
        cls.client = Client(cls.cluster)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.cluster.close()

    def test_training_writes_the_bytes_talkhead_train_writes(self):
        out = os.path.join(FIXTURE.dir, "local-cluster.thm")
        model = FIXTURE.train_with(self.client, out)
        self.assertEqual(bytes_of(out), bytes_of(FIXTURE.model))
        self.assertIn("dnn-window", model.methods)

    def test_a_worker_killed_mid_training_changes_nothing(self):
        out_dir = os.path.join(FIXTURE.dir, "killed")
        os.makedirs(out_dir)
        out = os.path.join(out_dir, "m.thm")
        done = {}
        trainer = threading.Thread(target=lambda: done.update(model=FIXTURE.train_with(self.client, out)),
                                   daemon=True)
        trainer.start()
        killed = None
        deadline = time.time() + 120
        while killed is None and trainer.is_alive() and time.time() < deadline:
            for worker, keys in self.client.processing().items():
                if any("-states/" in k or "-method/" in k for k in keys):
                    pid = self.client.run(os.getpid, workers=[worker])[worker]
                    os.kill(pid, signal.SIGKILL)
                    killed = worker
                    break
            time.sleep(0.05)
        trainer.join(300)
        self.assertIsNotNone(killed, "no worker was caught training a state model or a method")
        self.assertIn("model", done)
        self.assertEqual(bytes_of(out), bytes_of(FIXTURE.model))
        self.assertEqual(os.listdir(out_dir), ["m.thm"], "a half-written file was left")
        self.client.wait_for_workers(2, timeout=120)  # the nanny restarted it

    def test_a_worker_with_other_versions_is_refused(self):
        versions = dict(talkhead.versions(), eigen="0.0.0")
        spec = {"corpus": MINI, "split": FIXTURE.train, "validation": "", "cache": CACHE, "options": OPTIONS,
                "skip_bad": False}
        future = self.client.submit(thd._run_training_task, versions, spec, "frontend/train/0", [], pure=False)
        with self.assertRaisesRegex(talkhead.Error, "eigen: 0.0.0 on the client"):
            future.result(timeout=120)


class SchedulerAndWorkersTest(unittest.TestCase):
    """dask-scheduler and dask-worker as separate programs, found through a scheduler file."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="talkhead-dask-")
        scheduler_file = os.path.join(cls.dir, "scheduler.json")
        bindir = os.path.dirname(sys.executable)
        env = dict(os.environ)
        cls.processes = []
        cls.addClassCleanup(cls.stop_processes)  # also when setUpClass fails half-way
        cls.processes += [subprocess.Popen([os.path.join(bindir, "dask-scheduler"), "--host", "127.0.0.1", "--port",
                                           "0", "--no-dashboard", "--scheduler-file", scheduler_file],
                                          env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        deadline = time.time() + 60
        while not os.path.exists(scheduler_file) and time.time() < deadline:
            time.sleep(0.1)
        for _ in range(2):
            cls.processes.append(subprocess.Popen(
                [os.path.join(bindir, "dask-worker"), "--scheduler-file", scheduler_file, "--nthreads", "1",
                 "--host", "127.0.0.1", "--no-dashboard", "--local-directory", cls.dir],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        cls.client = Client(scheduler_file=scheduler_file, timeout=60)
        cls.client.wait_for_workers(2, timeout=120)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()

    @classmethod
    def stop_processes(cls):
        for p in reversed(cls.processes):
            p.terminate()
        for p in cls.processes:
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_synth_batch_writes_the_files_of_synth_batch(self):
        lines = os.path.join(self.dir, "lines.txt")
        with open(lines, "w") as f:
            for name in names("test.txt", 3):
                f.write(f"{MINI}/video/{name}.mpg\t{transcript(name)}\n")
            f.write(f"{self.dir}/missing.wav\tbin blue\n")  # a line that fails, as in synth --batch
        serial = os.path.join(self.dir, "serial")
        run = subprocess.run([BIN, "--quiet", "synth", "--model", FIXTURE.model, "--batch", lines, "-o", serial],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, timeout=300)
        self.assertEqual(run.returncode, 1)  # the missing line
        expected = json.loads(run.stdout)
        out = os.path.join(self.dir, "distributed")
        summary = thd.synth_batch(self.client, FIXTURE.model, lines, out)
        self.assertEqual(summary["failed"], 1)
        self.assertEqual([(x["name"], x["ok"]) for x in summary["lines"]],
                         [(x["name"], x["ok"]) for x in expected["lines"]])
        for line in expected["lines"]:
            if not line["ok"]:
                continue
            files = sorted(os.listdir(os.path.join(serial, line["name"])))
            self.assertEqual(sorted(os.listdir(os.path.join(out, line["name"]))), files)
            # The animation and the stills, byte for byte. Not the MP4s: `synth --batch` itself
            # writes another video.mp4 for the same frames now and then (docs/known-gaps.md).
            for f in files:
                if not f.endswith(".mp4"):
                    self.assertEqual(bytes_of(os.path.join(out, line["name"], f)),
                                     bytes_of(os.path.join(serial, line["name"], f)), f"{line['name']}/{f}")

    def test_evaluate_gives_the_table_of_one_run(self):
        run = subprocess.run([BIN, "--quiet", "eval", "--model", FIXTURE.model, MINI, "--split", FIXTURE.test,
                              "--json", "--cache", CACHE], stdout=subprocess.PIPE, check=True, timeout=300)
        expected = json.loads(run.stdout)
        merged = thd.evaluate(self.client, FIXTURE.model, MINI, split=FIXTURE.test, shards=3, cache=CACHE)
        self.assertEqual(merged["sentences"], 4)

        def scores(evaluation):  # every figure but the synthesis times, which no two runs share
            methods = json.loads(json.dumps(evaluation["methods"]))
            for m in methods:
                del m["synthesis_s_per_sentence"]
                for s in m["per_sentence"]:
                    del s["seconds"]
            return methods
        self.assertEqual(len(expected["methods"]), len(merged["methods"]))
        self.assertEqual(scores(merged), scores(expected))


if __name__ == "__main__":
    unittest.main()
