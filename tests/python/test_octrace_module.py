"""CTest `python_module`: the Python module octrace against the `octrace` tool on the same rays
and view, its errors, and that the GIL is released while a backend traces. Run with Debian's
/usr/bin/python3, PYTHONPATH at the built module and OCTRACE_EXE at the tool."""
import json
import os
import struct
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np

import octrace

EXE = os.environ["OCTRACE_EXE"]
SCENE = "builtin:sphere:2"


def make_rays(n, seed=7):
    """Rays from a shell of radius 3 towards points near the origin, some with a finite tmax or a
    positive tmin, some aimed away (misses)."""
    rng = np.random.default_rng(seed)
    org = rng.normal(size=(n, 3))
    org *= 3.0 / np.linalg.norm(org, axis=1, keepdims=True)
    aim = rng.uniform(-0.8, 0.8, size=(n, 3))
    d = aim - org
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    d[::11] *= -1.0
    rays = np.empty((n, 8), dtype=np.float32)
    rays[:, 0:3] = org
    rays[:, 3:6] = d
    rays[:, 6] = 0.0
    rays[:, 7] = np.inf
    rays[::5, 7] = 2.2
    rays[::7, 6] = 2.5
    return rays


def cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def cli_trace(rays, *options):
    with tempfile.TemporaryDirectory() as tmp:
        rays_path, hits_path = os.path.join(tmp, "rays.bin"), os.path.join(tmp, "hits.bin")
        with open(rays_path, "wb") as f:
            f.write(b"OCTRAYS1" + struct.pack("<II", len(rays), 0))
            f.write(rays.astype("<f4").tobytes())
        r = cli("trace", SCENE, "--rays", rays_path, "--hits", hits_path, *options)
        if r.returncode != 0:
            raise AssertionError("octrace trace failed: " + r.stderr)
        with open(hits_path, "rb") as f:
            data = f.read()
    assert data[:8] == b"OCTHITS1"
    w, h = struct.unpack("<II", data[8:16])
    rec = np.frombuffer(data[16:], dtype=[("prim", "<i4"), ("t", "<f4")])
    assert w * h == len(rec) == len(rays)
    return rec["prim"], rec["t"]


class TraceMatchesCli(unittest.TestCase):
    def check(self, **settings):
        rays = make_rays(3000)
        r = octrace.Renderer(octrace.load_scene(SCENE), **settings)
        prim, t = r.trace(rays)
        self.assertEqual(prim.dtype, np.int32)
        self.assertEqual(t.dtype, np.float32)
        options = []
        for k, v in settings.items():
            options += ["--" + k, v]
        cli_prim, cli_t = cli_trace(rays, *options)
        hits = int((prim >= 0).sum())
        self.assertGreater(hits, 1000)
        self.assertLess(hits, 3000)  # the rays aimed away miss
        # The same backend and build on the same rays: identical hits, bit for bit.
        np.testing.assert_array_equal(prim, cli_prim)
        np.testing.assert_array_equal(t.view(np.uint32), cli_t.view(np.uint32))

    def test_default(self):
        self.check()

    def test_hash_bfs(self):
        self.check(layout="hash", traversal="bfs")

    def test_strided_rays(self):
        rays = make_rays(200)
        wide = np.zeros((200, 16), dtype=np.float32)
        wide[:, ::2] = rays
        r = octrace.Renderer(octrace.load_scene(SCENE))
        p1, t1 = r.trace(wide[:, ::2])
        p2, t2 = r.trace(rays)
        np.testing.assert_array_equal(p1, p2)
        np.testing.assert_array_equal(t1, t2)


class RenderMatchesCli(unittest.TestCase):
    def test_stats_and_image(self):
        scene = octrace.load_scene("builtin:room")
        r = octrace.Renderer(scene, layout="linear")
        img = r.render(40, 30, eye=(0.0, 1.0, 3.5), fov=50.0)
        self.assertEqual(img.shape, (30, 40, 3))
        self.assertEqual(img.dtype, np.float32)
        self.assertTrue(np.isfinite(img).all())
        self.assertGreater(float(img.max()), 0.0)
        stats = r.stats
        with tempfile.TemporaryDirectory() as tmp:
            js = os.path.join(tmp, "s.json")
            res = cli("render", "builtin:room", "--layout", "linear", "--width", "40",
                      "--height", "30", "--eye", "0,1,3.5", "--fov", "50",
                      "-o", os.path.join(tmp, "o.png"), "--stats-json", js)
            self.assertEqual(res.returncode, 0, res.stderr)
            with open(js) as f:
                expected = json.load(f)
        timed = {"build_ms", "build", "upload_ms", "frame_ms", "kernel_ms", "mrays"}
        self.assertEqual(set(stats), set(expected))
        for key in set(expected) - timed:
            self.assertEqual(stats[key], expected[key], key)


class Errors(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.r = octrace.Renderer(octrace.load_scene(SCENE))

    def cli_message(self, *args):
        """The tool's error for `args` with -o in a scratch folder (it must fail; never /dev/null,
        which a render that unexpectedly succeeded would replace by renaming its output onto)."""
        with tempfile.TemporaryDirectory() as tmp:
            res = cli(*args, "-o", os.path.join(tmp, "never.png"))
        self.assertNotEqual(res.returncode, 0)
        return res.stderr.strip()

    def test_wrong_shape(self):
        with self.assertRaisesRegex(ValueError, r"rays: expected an \(N, 8\) array .* shape \(4, 7\)"):
            self.r.trace(np.zeros((4, 7), dtype=np.float32))
        with self.assertRaisesRegex(ValueError, r"shape \(8,\)"):
            self.r.trace(np.zeros(8, dtype=np.float32))

    def test_wrong_dtype(self):
        with self.assertRaisesRegex(TypeError, "rays: expected dtype float32, got float64"):
            self.r.trace(np.zeros((4, 8)))

    def test_nan_ray(self):
        rays = make_rays(4)
        rays[2, 4] = np.nan
        with self.assertRaisesRegex(octrace.Error, "^rays: ray 2 has a NaN or infinite value$"):
            self.r.trace(rays)

    def test_unknown_backend_has_cli_message(self):
        message = self.cli_message("render", SCENE, "--backend", "nope")
        with self.assertRaises(octrace.Error) as e:
            octrace.Renderer(octrace.load_scene(SCENE), backend="nope")
        self.assertEqual("octrace: error: " + str(e.exception), message)

    def test_unknown_layout_has_cli_message(self):
        message = self.cli_message("render", SCENE, "--layout", "sideways")
        with self.assertRaises(octrace.Error) as e:
            octrace.Renderer(octrace.load_scene(SCENE), layout="sideways")
        self.assertEqual("octrace: error: " + str(e.exception), message)

    def test_bad_scene_has_cli_message(self):
        message = self.cli_message("render", "builtin:nothing")
        with self.assertRaises(octrace.Error) as e:
            octrace.load_scene("builtin:nothing")
        self.assertEqual("octrace: error: " + str(e.exception), message)

    def test_bad_view_has_cli_message(self):
        message = self.cli_message("render", SCENE, "--spp", "0")
        with self.assertRaises(octrace.Error) as e:
            self.r.render(8, 8, spp=0)
        self.assertEqual("octrace: error: " + str(e.exception), message)


class GilReleased(unittest.TestCase):
    def test_python_runs_while_tracing(self):
        """With the GIL held through the trace, no Python statement of the main thread could run
        between the worker's start and end stamps."""
        r = octrace.Renderer(octrace.load_scene(SCENE))
        rays = np.tile(make_rays(1000), (600, 1))
        stamps, span = [], {}

        def work():
            span["start"] = time.perf_counter()
            r.trace(rays)
            span["end"] = time.perf_counter()

        worker = threading.Thread(target=work)
        worker.start()
        while worker.is_alive():
            stamps.append(time.perf_counter())
            time.sleep(0.001)
        worker.join()
        inside = [s for s in stamps if span["start"] + 0.01 < s < span["end"] - 0.01]
        self.assertGreater(span["end"] - span["start"], 0.05, "trace too short to judge")
        self.assertTrue(inside, "the main thread never ran during the trace")


if __name__ == "__main__":
    unittest.main(verbosity=2)
