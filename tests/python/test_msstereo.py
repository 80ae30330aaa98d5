"""Tests of the Python module `msstereo` (python/), run by ctest as PythonBindings.

Environment (set by python/CMakeLists.txt): PYTHONPATH = the module's folder, MSSTEREO_CLI = the
`msstereo` program, MSSTEREO_DATA_DIR = the shared real data.
"""

import json
import os
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np

import msstereo

DATA_DIR = os.environ.get("MSSTEREO_DATA_DIR", "")
CLI = os.environ.get("MSSTEREO_CLI", "")
TEDDY = os.path.join(DATA_DIR, "xspectral-middlebury", "teddy")


def same_floats(a, b):
    """Same shape, NaN at the same pixels and every other value bit for bit the same."""
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    if not np.array_equal(nan_a, nan_b):
        return False
    return np.array_equal(a[~nan_a].view(np.uint32), b[~nan_b].view(np.uint32))


def write_yaml(folder, text):
    path = os.path.join(folder, "c.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


@unittest.skipUnless(os.path.isdir(TEDDY) and CLI,
                     "needs MSSTEREO_DATA_DIR with xspectral-middlebury/teddy and MSSTEREO_CLI")
class SameAsCli(unittest.TestCase):
    """The module and `msstereo process` give the same outputs on the same real pair."""

    @classmethod
    def setUpClass(cls):
        # A CLI that was named but not built is an error, not a reason to skip.
        assert os.path.isfile(CLI), "MSSTEREO_CLI '%s' does not exist (build msstereo_cli)" % CLI
        cls.tmp = tempfile.TemporaryDirectory()
        rgb = msstereo.read_image(os.path.join(TEDDY, "rgb.png"))
        nir = msstereo.read_image(os.path.join(TEDDY, "nir.png"))
        # A crop keeps the test short; a column slice is a strided view, used in place.
        cls.rgb, cls.nir = rgb[40:260, 20:380], nir[40:260, 20:380]
        assert not cls.rgb.flags.c_contiguous
        rgb_path = os.path.join(cls.tmp.name, "rgb.png")
        nir_path = os.path.join(cls.tmp.name, "nir.png")
        msstereo.write_image(rgb_path, cls.rgb)
        msstereo.write_image(nir_path, cls.nir)
        cls.out = os.path.join(cls.tmp.name, "out")
        subprocess.run([CLI, "process", "--rgb", rgb_path, "--nir", nir_path, "--rectified",
                        "--focal", "400", "--baseline", "0.1", "--max-disparity", "64",
                        "--out", cls.out, "--quiet"], check=True)
        cfg = msstereo.Config()
        cfg.max_disparity = 64
        cls.cfg = cfg
        cls.result = msstereo.Pipeline(cfg).run(cls.rgb, cls.nir, rgb_is_left=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_disparity_equals_cli_pfm(self):
        d = self.result.disparity
        self.assertEqual(d.shape, self.rgb.shape[:2])
        self.assertEqual(d.dtype, np.float32)
        self.assertGreater(np.count_nonzero(np.isfinite(d)), d.size // 2)
        self.assertTrue(same_floats(d, msstereo.read_pfm(os.path.join(self.out, "disparity.pfm"))))

    def test_confidence_equals_cli_pfm(self):
        c = self.result.confidence
        self.assertTrue(same_floats(c, msstereo.read_pfm(os.path.join(self.out, "confidence.pfm"))))

    def test_ndvi_equals_cli_tiff(self):
        ndvi = msstereo.read_image(os.path.join(self.out, "ndvi.tiff"))
        self.assertGreater(np.count_nonzero(np.isfinite(self.result.ndvi)), 0)
        self.assertTrue(same_floats(self.result.ndvi, ndvi))

    def test_classes_render_as_cli_png(self):
        classes = self.result.classes
        self.assertEqual(classes.dtype, np.uint8)
        self.assertTrue(set(np.unique(classes)) <= {0, 1, 2, 3})
        cli_png = msstereo.read_image(os.path.join(self.out, "classes.png"))
        self.assertTrue(np.array_equal(msstereo.render_classes(classes), cli_png))

    def test_timings_name_the_cli_stages(self):
        with open(os.path.join(self.out, "report.json")) as f:
            report = json.load(f)
        stages = [s for s in report["timings_ms_median"] if s != "traversability"]
        self.assertEqual(sorted(self.result.timings), sorted(stages))
        self.assertTrue(all(ms >= 0 for ms in self.result.timings.values()))

    def test_config_attributes_are_the_cli_parameters(self):
        with open(os.path.join(self.out, "report.json")) as f:
            params = json.load(f)["parameters"]
        ours = self.cfg.to_dict()
        # The report turns the string "0" of `device` into a number; every other key must agree.
        self.assertEqual(str(params.pop("device")), ours.pop("device"))
        self.assertEqual(ours, params)

    def test_results_are_views_that_keep_their_buffer(self):
        d = self.result.disparity
        self.assertIsNotNone(d.base)
        self.assertFalse(d.flags.owndata)
        # Two accesses see the same memory (views of the result's buffer, not copies).
        self.assertEqual(d.__array_interface__["data"][0],
                         self.result.disparity.__array_interface__["data"][0])
        sky = self.result.sky
        self.assertEqual((sky.dtype, sky.shape), (np.uint8, d.shape))

    def test_a_second_run_leaves_the_first_result_alone(self):
        p = msstereo.Pipeline(msstereo.Config.load(self.yaml_with_64()))
        first = p.run(self.rgb, self.nir)
        kept = first.disparity.copy()
        view = first.disparity
        del first
        p.run(np.ascontiguousarray(self.rgb[:, ::-1]), np.ascontiguousarray(self.nir[:, ::-1]))
        self.assertTrue(same_floats(view, kept))
        self.assertTrue(same_floats(view, self.result.disparity))

    def test_prepared_pipeline_gives_the_same_result(self):
        p = msstereo.Pipeline(msstereo.Config.load(self.yaml_with_64()))
        h, w = self.nir.shape[:2]
        p.prepare(w, h)
        self.assertTrue(same_floats(p.run(self.rgb, self.nir).disparity, self.result.disparity))

    def test_run_releases_the_gil(self):
        # While run() computes, this thread must keep running Python: its time stamps reach into
        # the middle of the run (with the GIL held there would be none between start and end).
        p = msstereo.Pipeline(msstereo.Config.load(self.yaml_with_64()))
        span = []

        def work():
            t0 = time.monotonic()
            p.run(self.rgb, self.nir)
            span.extend([t0, time.monotonic()])

        worker = threading.Thread(target=work)
        stamps = []
        worker.start()
        while worker.is_alive():
            stamps.append(time.monotonic())
        worker.join()
        t0, t1 = span
        middle = [t for t in stamps if t0 + 0.25 * (t1 - t0) <= t <= t0 + 0.75 * (t1 - t0)]
        self.assertGreater(len(middle), 0)

    def test_unpacked_input_is_copied_and_gives_the_same_result(self):
        # Every second column: pixels are not packed, so the module copies; the result must be
        # the one of the same pixels in a contiguous array.
        p = msstereo.Pipeline(msstereo.Config.load(self.yaml_with_64()))
        rgb, nir = self.rgb[:, ::2], np.asfortranarray(self.nir[:, ::2])
        strided = p.run(rgb, nir)
        packed = p.run(np.ascontiguousarray(rgb), np.ascontiguousarray(nir))
        self.assertGreater(np.count_nonzero(np.isfinite(packed.disparity)), 0)
        self.assertTrue(same_floats(strided.disparity, packed.disparity))

    def test_bgra_rgb_and_three_channel_nir_are_reduced_as_the_cli_does(self):
        # Alpha is dropped and a gray NIR stored with three equal channels reduces to itself.
        alpha = np.full(self.rgb.shape[:2] + (1,), 255, np.uint8)
        r = msstereo.Pipeline(msstereo.Config.load(self.yaml_with_64())).run(
            np.concatenate([self.rgb, alpha], axis=2), np.repeat(self.nir[:, :, None], 3, axis=2))
        self.assertTrue(same_floats(r.disparity, self.result.disparity))
        self.assertTrue(same_floats(r.ndvi, self.result.ndvi))

    def test_16_bit_input_matches_like_its_8_bit_values(self):
        # The pipeline matches on 8-bit images: 16-bit input v * 257 scales back to v exactly,
        # so the disparity must be the 8-bit run's bit for bit.
        r16 = msstereo.Pipeline(msstereo.Config.load(self.yaml_with_64())).run(
            self.rgb.astype(np.uint16) * 257, self.nir.astype(np.uint16) * 257)
        self.assertTrue(np.array_equal(r16.rgb8, self.rgb))
        self.assertTrue(same_floats(r16.disparity, self.result.disparity))
        ok = np.isfinite(self.result.ndvi)
        self.assertTrue(np.array_equal(np.isfinite(r16.ndvi), ok))
        np.testing.assert_allclose(r16.ndvi[ok], self.result.ndvi[ok], atol=1e-5)

    def yaml_with_64(self):
        return write_yaml(self.tmp.name, "max_disparity: 64\n")


class BadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        rng = np.random.default_rng(3)
        self.rgb = rng.integers(0, 255, (40, 90, 3), dtype=np.uint8)
        self.nir = rng.integers(0, 255, (40, 90), dtype=np.uint8)
        cfg = msstereo.Config()
        cfg.max_disparity = 16
        self.pipeline = msstereo.Pipeline(cfg)

    def assertValueError(self, words, f, *args, **kwargs):
        with self.assertRaises(ValueError) as cm:
            f(*args, **kwargs)
        for w in words:
            self.assertIn(w, str(cm.exception))
        return cm.exception

    def test_wrong_dtype(self):
        self.assertValueError(["rgb", "float64"], self.pipeline.run, self.rgb.astype(float),
                              self.nir)
        self.assertValueError(["nir", "int32"], self.pipeline.run, self.rgb,
                              self.nir.astype(np.int32))

    def test_two_dimensional_rgb(self):
        self.assertValueError(["rgb", "shape (40, 90)"], self.pipeline.run, self.nir, self.nir)

    def test_prepare_refuses_an_empty_size(self):
        self.assertValueError(["prepare", "0x40"], self.pipeline.prepare, 0, 40)

    def test_sizes_differ(self):
        self.assertValueError(["rgb is 90x40", "nir is 89x40"], self.pipeline.run, self.rgb,
                              self.nir[:, :89])

    def test_max_disparity_not_below_width(self):
        self.assertValueError(["max_disparity 16", "width 12"], self.pipeline.run,
                              self.rgb[:, :12], self.nir[:, :12])

    def test_input_error_is_its_own_value_error(self):
        e = self.assertValueError(["nir"], self.pipeline.run, self.rgb, self.nir[None])
        self.assertIsInstance(e, msstereo.InputError)

    def test_config_file_with_unknown_key(self):
        path = write_yaml(self.tmp.name, "sky:\n  enabld: true\n")
        self.assertValueError(["sky.enabld", path], msstereo.Config.load, path)

    def test_config_file_with_value_out_of_range(self):
        path = write_yaml(self.tmp.name, "descriptor:\n  local_weight: 1.5\n")
        self.assertValueError(["descriptor.local_weight"], msstereo.Config.load, path)

    def test_config_file_with_wrong_type(self):
        path = write_yaml(self.tmp.name, "max_disparity: many\n")
        self.assertValueError(["max_disparity"], msstereo.Config.load, path)

    def test_nan_attribute_refused_by_validate_and_pipeline(self):
        cfg = msstereo.Config()
        cfg.pixel.uniqueness = float("nan")
        self.assertValueError(["pixel.uniqueness"], cfg.validate)
        self.assertValueError(["pixel.uniqueness"], msstereo.Pipeline, cfg)

    def test_unknown_attribute_and_wrong_type(self):
        cfg = msstereo.Config()
        with self.assertRaises(AttributeError):
            cfg.sky.enabld = True
        with self.assertRaises(AttributeError):
            cfg.max_disparty = 3
        with self.assertRaises(TypeError):
            cfg.max_disparity = 3.5
        with self.assertRaises(TypeError):
            cfg.sky.enabled = 1

    def test_choices_are_strings_checked_on_assignment(self):
        # backend and aggregation.method are enums in C++; Python sees their YAML strings.
        cfg = msstereo.Config()
        self.assertEqual(cfg.backend, "cpu")
        cfg.aggregation.method = "box"
        self.assertEqual(cfg.aggregation.method, "box")
        self.assertIn("  method: box", cfg.to_yaml())
        self.assertEqual(cfg.to_dict()["aggregation"]["method"], "box")
        self.assertValueError(["aggregation.method", "none, box, sgm"], setattr, cfg.aggregation,
                              "method", "median")
        self.assertEqual(cfg.aggregation.method, "box")  # unchanged by the refused value
        self.assertValueError(["backend", "cpu, opencl, vulkan, auto"], setattr, cfg, "backend",
                              "cuda")
        with self.assertRaises(TypeError):
            cfg.backend = 0


class ConfigAccess(unittest.TestCase):
    def test_defaults_and_sections_match_print_config(self):
        cfg = msstereo.Config()
        self.assertEqual(cfg.max_disparity, 100)
        self.assertEqual(cfg.aggregation.method, "sgm")
        self.assertIs(cfg.sky.enabled, True)
        self.assertIn("max_disparity: 100", cfg.to_yaml())

    def test_attributes_round_trip_through_yaml(self):
        cfg = msstereo.Config()
        cfg.max_disparity = 48
        cfg.sky.blur_sigma = 2.25
        cfg.pixel.fill = "none"
        cfg.refine_cluster.enabled = False
        with tempfile.TemporaryDirectory() as tmp:
            back = msstereo.Config.load(write_yaml(tmp, cfg.to_yaml()))
        self.assertEqual(back.to_dict(), cfg.to_dict())
        self.assertEqual((back.max_disparity, back.sky.blur_sigma, back.pixel.fill,
                          back.refine_cluster.enabled), (48, 2.25, "none", False))

    def test_pipeline_copies_the_config(self):
        cfg = msstereo.Config()
        cfg.max_disparity = 20
        p = msstereo.Pipeline(cfg)
        cfg.max_disparity = 30
        self.assertEqual(p.config.max_disparity, 20)


class Evaluate(unittest.TestCase):
    def test_bad2_by_hand(self):
        gt = np.array([[10, 10, 10, np.nan], [5, 5, 5, 5]], dtype=np.float32)
        est = np.array([[10.5, 13, np.nan, 4], [5, 7.5, 2, 5]], dtype=np.float32)
        # known: 7; bad-2 (missing or |e| > 2): 13 (3), NaN, 7.5 (2.5), 2 (3) -> 4 of 7.
        s = msstereo.evaluate(est, gt)
        self.assertEqual((s["known"], s["estimated"]), (7, 6))
        self.assertAlmostEqual(s["bad2"], 100 * 4 / 7)
        self.assertAlmostEqual(s["density"], 100 * 6 / 7)
        mask = np.array([[1, 1, 0, 0], [0, 0, 0, 1]], dtype=bool)
        m = msstereo.evaluate(est, gt, mask=mask)
        self.assertEqual(m["known"], 3)
        self.assertAlmostEqual(m["bad2"], 100 / 3)

    def test_unknown_ground_truth_refused(self):
        est = np.zeros((3, 4), np.float32)
        with self.assertRaises(ValueError) as cm:
            msstereo.evaluate(est, np.full((3, 4), np.nan, np.float32))
        self.assertIn("no known ground truth", str(cm.exception))

    def test_size_and_dtype_refused(self):
        with self.assertRaises(ValueError):
            msstereo.evaluate(np.zeros((3, 4), np.float32), np.zeros((3, 5), np.float32))
        with self.assertRaises(ValueError):
            msstereo.evaluate(np.zeros((3, 4)), np.zeros((3, 4), np.float32))


class Files(unittest.TestCase):
    def test_pfm_round_trip_keeps_nan(self):
        d = np.array([[1.5, np.nan, 0], [2, 3.25, 64]], dtype=np.float32)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "d.pfm")
            msstereo.write_pfm(path, d)
            self.assertTrue(same_floats(msstereo.read_pfm(path), d))

    def test_missing_file_names_it(self):
        with self.assertRaises(ValueError) as cm:
            msstereo.read_image("/nonexistent/x.png")
        self.assertIn("/nonexistent/x.png", str(cm.exception))

    def test_devices_are_dicts(self):
        devices = msstereo.devices()
        self.assertIsInstance(devices, list)
        for d in devices:
            self.assertIn(d["api"], ("opencl", "vulkan"))
            self.assertIsInstance(d["name"], str)
        self.assertIn("cpu", msstereo.backends())


if __name__ == "__main__":
    unittest.main()
