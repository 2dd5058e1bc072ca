#!/usr/bin/python3
"""The page of `talkhead serve` in a real headless Chromium: load, animate an upload, live
audio from a corpus sentence through the microphone, and an error shown.

Environment (every one required; a missing one or a missing browser fails the test):
  TALKHEAD_BIN           the talkhead binary
  TALKHEAD_SERVE_MODEL   a trained model file (with dnn-stream, for the live test)
  TALKHEAD_MINI          the embedded corpus (video/NAME.mpg, align/NAME.align, splits/all.txt)
  TALKHEAD_TEST_OUT      a directory for screenshots, logs and the microphone's WAV
The fake microphone plays the first sentence's real speech (`talkhead audio` makes the WAV).
"""
import functools
import json
import os
import queue
import re
import signal
import subprocess
import threading
import time
import unittest
import urllib.error
import urllib.parse
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
CHROME_ARGS = ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
               "--autoplay-policy=no-user-gesture-required", "--use-fake-ui-for-media-stream",
               "--use-fake-device-for-media-stream", "--window-size=1280,1100"]
LISTEN_TIMEOUT = 60      # s for the server's "listening on" line
ANIMATE_TIMEOUT = 120    # s for an animation (frames, then mp4)
LIVE_TIMEOUT = 60        # s for 30 live frames
STOP_TIMEOUT = 20        # s for the server to exit after SIGTERM


def required_env(name):
    value = os.environ.get(name)
    if not value:
        raise RuntimeError(f"{name} is not set (this test fails rather than skips without it)")
    return value


def required_file(path, what):
    if not os.path.exists(path):
        raise RuntimeError(f"{what} not found: {path}")
    return path


def first_sentence(mini):
    """The corpus's first sentence: the first of splits/all.txt, else the first video by name."""
    split = os.path.join(mini, "splits", "all.txt")
    if os.path.exists(split):
        with open(split) as f:
            names = f.read().split()
        if names:
            return names[0]
    return sorted(n[:-4] for n in os.listdir(os.path.join(mini, "video")) if n.endswith(".mpg"))[0]


def transcript_of(mini, name):
    """The words of a GRID alignment (lines START END WORD), without its silences."""
    with open(os.path.join(mini, "align", name + ".align")) as f:
        words = [line.split()[2] for line in f if len(line.split()) == 3]
    return " ".join(w for w in words if w not in ("sil", "sp"))


def wait_until(predicate, timeout, what, interval=0.2):
    """predicate()'s first truthy value within timeout seconds, else AssertionError."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(interval)


def tail(path, lines=40):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-lines:])
    except OSError as e:
        return f"({path}: {e})"


class Server:
    """`talkhead serve` on a free port; its URL read from the line it prints on stdout."""

    def __init__(self, binary, model, mini, out):
        self.stderr_path = os.path.join(out, "serve-stderr.log")
        self.stdout_path = os.path.join(out, "serve-stdout.log")
        self.lines = queue.Queue()
        with open(self.stderr_path, "w") as stderr:
            self.process = subprocess.Popen(
                [binary, "serve", "--model", model, "--port", "0", "--samples", mini],
                stdout=subprocess.PIPE, stderr=stderr, text=True, bufsize=1)
        threading.Thread(target=self._read_stdout, daemon=True).start()
        self.url = self._wait_for_url()

    def _read_stdout(self):
        # Drained to the end, so a chatty server never blocks on a full pipe.
        with open(self.stdout_path, "w") as log:
            for line in self.process.stdout:
                log.write(line)
                log.flush()
                self.lines.put(line)
        self.process.stdout.close()
        self.lines.put(None)

    def _wait_for_url(self):
        deadline = time.monotonic() + LISTEN_TIMEOUT
        while True:
            try:
                line = self.lines.get(timeout=max(0.1, deadline - time.monotonic()))
            except queue.Empty:
                raise AssertionError(f"no 'listening on' line from the server in {LISTEN_TIMEOUT} s")
            if line is None:
                raise AssertionError(f"the server exited ({self.process.wait()}) before listening")
            match = re.search(r"listening on (http://\S+?/?)\s*$", line)
            if match:
                return match.group(1).rstrip("/") + "/"

    def log_tail(self):
        return (f"--- server stderr ({self.stderr_path}):\n{tail(self.stderr_path)}"
                f"--- server stdout:\n{tail(self.stdout_path, 10)}")

    def stop(self):
        """SIGTERM; the server must exit 0 within STOP_TIMEOUT seconds."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            code = self.process.wait(timeout=STOP_TIMEOUT)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            raise AssertionError(f"the server did not exit within {STOP_TIMEOUT} s of SIGTERM")
        if code != 0:
            raise AssertionError(f"the server exited {code} after SIGTERM")


def start_chromium(out, extra_args=()):
    required_file(CHROMIUM, "chromium")
    required_file(CHROMEDRIVER, "chromedriver")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for arg in CHROME_ARGS + list(extra_args):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = Service(CHROMEDRIVER, log_path=os.path.join(out, "chromedriver.log"))
    driver = webdriver.Chrome(service=service, options=options)
    driver.set_script_timeout(60)
    return driver


def speech_wav(binary, media, out):
    """The sentence's sound as a 16 kHz 16-bit PCM WAV, real speech for the fake microphone."""
    path = os.path.join(out, os.path.splitext(os.path.basename(media))[0] + ".wav")
    made = subprocess.run([binary, "audio", media, "-o", path], capture_output=True, text=True, timeout=120)
    if made.returncode != 0:
        raise AssertionError(f"talkhead audio failed ({made.returncode}): {made.stderr}")
    return required_file(path, "the WAV talkhead audio was to write")


def with_diagnostics(test):
    """On failure: the server's log tail and the browser's console, then the failure."""
    @functools.wraps(test)
    def run(self):
        try:
            test(self)
        except BaseException:
            type(self).print_diagnostics()
            raise
    return run


class BrowserTest(unittest.TestCase):
    server = None
    driver = None
    console_seen = []

    @classmethod
    def setUpClass(cls):
        cls.binary = required_file(required_env("TALKHEAD_BIN"), "TALKHEAD_BIN")
        cls.model = required_file(required_env("TALKHEAD_SERVE_MODEL"), "TALKHEAD_SERVE_MODEL")
        cls.mini = required_file(required_env("TALKHEAD_MINI"), "TALKHEAD_MINI")
        cls.out = required_env("TALKHEAD_TEST_OUT")
        os.makedirs(cls.out, exist_ok=True)
        cls.sentence = first_sentence(cls.mini)
        cls.media = os.path.abspath(os.path.join(cls.mini, "video", cls.sentence + ".mpg"))
        required_file(cls.media, "the first sentence's media")
        cls.transcript = transcript_of(cls.mini, cls.sentence)
        try:
            cls.server = Server(cls.binary, cls.model, cls.mini, cls.out)
            wav = speech_wav(cls.binary, cls.media, cls.out)
            cls.driver = start_chromium(cls.out, [f"--use-file-for-fake-audio-capture={wav}"])
        except BaseException:
            cls.print_diagnostics()
            try:
                cls.tearDownClass()
            except Exception as e:  # the first failure is the one to report
                print(f"(while cleaning up: {e})")
            raise

    @classmethod
    def tearDownClass(cls):
        driver, cls.driver = cls.driver, None
        server, cls.server = cls.server, None
        try:
            if driver:
                driver.quit()
        finally:
            if server:
                server.stop()

    @classmethod
    def console(cls):
        """The browser's console entries since the last call (also kept for diagnostics)."""
        if not cls.driver:
            return []
        entries = cls.driver.get_log("browser")
        cls.console_seen.extend(entries)
        return entries

    @classmethod
    def print_diagnostics(cls):
        if cls.server:
            print(cls.server.log_tail())
        try:
            cls.console()
        except Exception as e:  # a dead browser has no log to give
            print(f"(no browser log: {e})")
        print("--- browser console:")
        for entry in cls.console_seen[-60:]:
            print(f"{entry.get('level')}: {entry.get('message')}")
        try:
            status = cls.driver.execute_script(
                "return [document.getElementById('status')?.textContent, JSON.stringify(window.talkheadPage)]")
            print(f"--- page: status {status[0]!r}, talkheadPage {status[1]}")
        except Exception as e:
            print(f"(no page state: {e})")

    # ------------------------------------------------------------------ helpers

    def js(self, script, *args):
        return self.driver.execute_script(script, *args)

    def page_state(self):
        return self.js("return window.talkheadPage || null")

    def wait_for_page(self, predicate, timeout, what, interval=0.2):
        """wait_until, but an error the page shows fails at once, with its text."""
        def check():
            error = (self.page_state() or {}).get("lastError")
            if error:
                raise AssertionError(f"the page showed an error while waiting for {what}: {error}")
            return predicate()
        return wait_until(check, timeout, what, interval)

    def text(self, element_id):
        return self.driver.find_element(By.ID, element_id).get_attribute("textContent").strip()

    def open_page(self):
        """A fresh page, ready (the server's methods and samples loaded)."""
        self.driver.get(self.server.url)
        wait_until(lambda: self.text("status") and "…" not in self.text("status"), 30, "the page to start")
        self.assertEqual(self.text("status"), "Ready", "the page did not start cleanly")
        self.console()  # this test's entries start here

    def assert_no_severe_console_entries(self):
        severe = [e for e in self.console() if e.get("level") == "SEVERE"]
        self.assertEqual(severe, [], "SEVERE console entries")

    def post_animate(self, body, **query):
        url = self.server.url + "v1/animate?" + urllib.parse.urlencode(query)
        req = urllib.request.Request(url, data=body, method="POST",
                                     headers={"Content-Type": "application/octet-stream"})
        with urllib.request.urlopen(req, timeout=ANIMATE_TIMEOUT) as res:
            return json.load(res)

    def canvas_hash(self, canvas_id):
        return self.js("""
            const c = document.getElementById(arguments[0]);
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            let h = 2166136261;
            for (let i = 0; i < d.length; i++) h = Math.imul(h ^ d[i], 16777619) >>> 0;
            return h;""", canvas_id)

    # ------------------------------------------------------------------ tests

    @with_diagnostics
    def test_1_page_loads(self):
        for path, kind in (("", "text/html"), ("app.js", "javascript"), ("pcm-worklet.js", "javascript"),
                           ("style.css", "text/css")):
            with urllib.request.urlopen(self.server.url + path, timeout=10) as res:
                self.assertIn(kind, res.headers.get("Content-Type", ""), f"content type of /{path}")
        self.open_page()
        self.assertIn("talkhead", self.driver.title)
        for element_id in ("media-file", "sample-select", "transcript", "method-select", "animate-button",
                           "frame-count", "result-video", "face-canvas", "cue-timeline", "live-button",
                           "live-canvas", "live-frames", "status", "attribution"):
            self.driver.find_element(By.ID, element_id)
        options = self.js("return [...document.getElementById('method-select').options].map(o => o.text)")
        self.assertTrue(options[0].startswith("default"), options)
        self.assertGreater(len(options), 1, "no methods from /v1/methods")
        offered = self.js("return [...document.getElementById('sample-select').options].slice(1).map(o => o.value)")
        self.assertIn(self.sentence, offered)
        self.assertEqual(len(offered), len(os.listdir(os.path.join(self.mini, "align"))), "samples offered")
        self.assertIn("GRID", self.text("attribution"))
        state = self.page_state()
        self.assertEqual([state.get(k) for k in ("framesShown", "liveFrames", "lastError")], [0, 0, None])
        self.assertEqual(len(self.driver.find_elements(By.CSS_SELECTOR, "button.export")), 8)
        self.assert_no_severe_console_entries()

    @with_diagnostics
    def test_2_animate_an_upload(self):
        self.open_page()
        self.driver.find_element(By.ID, "media-file").send_keys(self.media)
        transcript = self.driver.find_element(By.ID, "transcript")
        transcript.clear()
        transcript.send_keys(self.transcript)
        button = self.driver.find_element(By.ID, "animate-button")
        wait_until(button.is_enabled, 10, "the Animate button to be enabled")
        button.click()
        shown = self.wait_for_page(lambda: re.fullmatch(r"\d+", self.text("frame-count")), ANIMATE_TIMEOUT,
                                   "the frame count", interval=0.5)
        with open(self.media, "rb") as f:
            expected = self.post_animate(f.read(), format="frames", transcript=self.transcript,
                                         name=os.path.basename(self.media))
        self.assertEqual(int(shown.group(0)), expected["frames"])
        self.assertEqual(self.page_state()["framesShown"], expected["frames"])
        self.wait_for_page(lambda: self.js("return document.getElementById('result-video').src"), ANIMATE_TIMEOUT,
                           "the video", interval=0.5)
        video = self.driver.execute_async_script("""
            const done = arguments[arguments.length - 1], v = document.getElementById('result-video');
            const report = () => done({src: v.currentSrc, duration: v.duration, error: v.error && v.error.message});
            if (v.readyState >= 1 || v.error) report();
            else { v.addEventListener('loadedmetadata', report, {once: true});
                   v.addEventListener('error', report, {once: true}); }""")
        self.assertIsNone(video["error"])
        self.assertTrue(video["src"].startswith("blob:"), video)
        self.assertGreater(video["duration"], 0)
        self.assertIsNone(self.page_state()["lastError"], self.text("status"))
        self.driver.save_screenshot(os.path.join(self.out, "animate.png"))
        self.assert_no_severe_console_entries()

    @with_diagnostics
    def test_3_live(self):
        self.open_page()
        button = self.driver.find_element(By.ID, "live-button")
        wait_until(button.is_enabled, 10, "the live button to be enabled (does the model stream?)")
        button.click()
        self.wait_for_page(lambda: int(self.text("live-frames") or 0) >= 30, LIVE_TIMEOUT, "30 live frames")
        hashes = []
        for _ in range(10):
            hashes.append(self.canvas_hash("live-canvas"))
            time.sleep(0.1)
        self.assertGreaterEqual(len(set(hashes)), 2, "the live face did not move")
        self.assertRegex(self.text("live-latency"), r"latency \d+ ms")
        self.driver.save_screenshot(os.path.join(self.out, "live.png"))
        frames = int(self.text("live-frames"))
        button.click()
        self.wait_for_page(lambda: button.text == "Start live", 30, "the live stream to end")
        self.assertIsNone(self.page_state()["lastError"], self.text("status"))
        self.assertGreaterEqual(self.page_state()["liveFrames"], frames)
        self.assert_no_severe_console_entries()

    @with_diagnostics
    def test_4_an_error_is_shown(self):
        self.open_page()
        junk = os.path.join(self.out, "not-media.txt")
        with open(junk, "w") as f:
            f.write("This is a text file, not audio or video.\n" * 20)
        self.driver.find_element(By.ID, "media-file").send_keys(junk)
        self.driver.find_element(By.ID, "transcript").clear()
        self.driver.find_element(By.ID, "animate-button").click()
        error = wait_until(lambda: self.page_state()["lastError"], ANIMATE_TIMEOUT, "an error")
        self.assertIn(error, self.text("status"))
        self.assertIn("error", self.driver.find_element(By.ID, "status").get_attribute("class"))
        self.assertEqual(self.text("frame-count"), "–")


if __name__ == "__main__":
    unittest.main(verbosity=2)
