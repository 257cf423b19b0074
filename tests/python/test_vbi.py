"""python/vbi against the command line: the same documents (parsed JSON
compared for equality, no tolerance: the library writes both), the numpy
histories against histories.csv, the exceptions, and two threads at once."""
import csv
import json
import os
import re
import sys
import shutil
import subprocess
import tempfile
import threading
import time
import unittest

import numpy

import vbi
from vbi import _lib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.abspath(os.environ.get("VBI_CLI", os.path.join(ROOT, "build", "vbi")))
SEED = os.path.join(ROOT, "configs", "seed.json")
VIADUCT = os.path.join(ROOT, "configs", "viaduct_3span.json")

# Wall-clock measurements of the run itself, the only numbers that differ
# between two runs of the same case.
TIMINGS = {"time_s", "setup_s", "integration_s"}


def without_timings(d):
    if isinstance(d, dict):
        return {k: without_timings(v) for k, v in d.items() if k not in TIMINGS}
    if isinstance(d, list):
        return [without_timings(v) for v in d]
    return d


def cli(*args):
    p = subprocess.run([CLI, *args, "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError("vbi %s: exit %d: %s" % (" ".join(args), p.returncode, p.stderr))
    return json.loads(p.stdout)


class SameAsCommandLine(unittest.TestCase):
    def same(self, from_python, from_cli):
        a, b = without_timings(from_python), without_timings(from_cli)
        self.assertEqual(a, b)
        # the comparison saw numbers (a document of nulls would be equal too)
        self.assertGreater(len(re.findall(r"\d\.\d", json.dumps(a))), 10)

    def test_run_seed(self):
        self.same(vbi.run(), cli("run"))
        self.same(vbi.run(None), cli("run", SEED))

    def test_run_with_overrides(self):
        s = {"analysis.speed_kmh": 63.7, "analysis.solver": "fem", "road.class": "C"}
        args = [a for k, v in s.items() for a in ("--set", "%s=%s" % (k, v))]
        got = vbi.run(SEED, set=s)
        self.same(got, cli("run", SEED, *args))
        self.assertNotEqual(without_timings(got), without_timings(vbi.run(SEED)))

    def test_run_dict(self):
        with open(VIADUCT) as f:
            config = json.load(f)
        os.chdir(os.path.dirname(VIADUCT))  # relative includes of a dict: from the cwd
        try:
            self.same(vbi.run(config), cli("run", VIADUCT))
        finally:
            os.chdir(ROOT)

    def test_scan(self):
        self.same(vbi.scan(SEED, speeds_kmh=(40, 120, 10)),
                  cli("scan", SEED, "--speeds-kmh", "40:120:10"))
        self.same(vbi.scan(SEED, speeds_kmh=(60, 100, 20), realizations=3),
                  cli("scan", SEED, "--speeds-kmh", "60:100:20", "--realizations", "3"))
        self.same(vbi.scan(SEED, speeds=(12.5, 20.5, 4), set={"analysis.solver": "fem"}),
                  cli("scan", SEED, "--speeds", "12.5:20.5:4", "--set", "analysis.solver=fem"))

    def test_modes_codes_road(self):
        self.same(vbi.modes(SEED), cli("modes", SEED))
        self.same(vbi.modes(VIADUCT, count=7), cli("modes", VIADUCT, "--count", "7"))
        # a bridge of 4 DOFs: every mode it has by default, as the command
        coarse = {"bridge.elements_per_span": 2}
        self.assertEqual(len(vbi.modes(SEED, set=coarse)["frequencies_hz"]), 4)
        self.same(vbi.modes(SEED, set=coarse),
                  cli("modes", SEED, "--set", "bridge.elements_per_span=2"))
        self.same(vbi.codes(SEED), cli("codes", SEED))
        self.same(vbi.codes(SEED, realizations=4), cli("codes", SEED, "--realizations", "4"))
        self.same(vbi.road(SEED), cli("road", SEED))
        self.same(vbi.road(VIADUCT, set={"road.seed": 7}),
                  cli("road", VIADUCT, "--set", "road.seed=7"))


    STUDY = {"grid": {"analysis.speed_kmh": [60, 100], "road.class": ["A", "B"]},
             "realizations": 2, "outputs": ["deflection.daf", "moment.daf"]}
    SOBOL = {"parameters": [{"path": "analysis.speed_kmh", "min": 40, "max": 120},
                            {"path": "bridge.damping.ratio", "min": 0.01, "max": 0.04}],
             "base_samples": 8, "seed": 7, "bootstrap": 20, "outputs": ["deflection.daf"]}

    def test_study_sobol(self):
        for name, block in (("study", self.STUDY), ("sobol", self.SOBOL)):
            arg = "%s=%s" % (name, json.dumps(block))
            self.same(getattr(vbi, name)(SEED, set={name: block}),
                      cli(name, SEED, "--set", arg))
            self.same(getattr(vbi, name)(SEED, set={name: block}, threads=1),
                      cli(name, SEED, "--set", arg, "--threads", "2"))
        with open(SEED) as f:
            config = json.load(f)
        config["study"] = self.STUDY
        self.assertEqual(len(vbi.study(config)["cells"]), 4)


class Histories(unittest.TestCase):
    def test_against_csv(self):
        out = tempfile.mkdtemp(prefix="vbi_test_python.")
        try:
            subprocess.run([CLI, "run", SEED, "--out", out], check=True, capture_output=True)
            with open(os.path.join(out, "histories.csv")) as f:
                rows = list(csv.reader(line for line in f if not line.startswith("#")))
        finally:
            shutil.rmtree(out)
        names, values = rows[0], numpy.array(rows[1:], dtype=float)
        # a case whose configuration does not keep histories: histories=True does
        r = vbi.run(SEED, set={"output.histories": False}, histories=True)
        h = r.pop("histories")
        self.assertEqual(list(h), names)
        self.assertGreater(values.shape[0], 1000)
        for j, name in enumerate(names):
            self.assertEqual(h[name].dtype, numpy.float64)
            # %.17g in the CSV reads back to the same double
            numpy.testing.assert_array_equal(h[name], values[:, j], err_msg=name)
        self.assertEqual(without_timings(r),
                         without_timings(cli("run", SEED, "--set", "output.histories=false")))
        self.assertNotIn("histories", vbi.run(SEED))

    def test_long_body_names(self):
        # names alike in their first 23 characters: two columns, whole names
        # (cut at 48 characters they were one key and a column was lost)
        bodies = ["tractor_unit_front_body_A", "tractor_unit_front_body_B"]
        vehicle = {"name": "two bodies",
                   "bodies": [{"name": b, "mass": 11000, "x": 5.5 * i}
                              for i, b in enumerate(bodies)],
                   "axles": [{"x": 5.5 * i, "mass": 1500, "tyre_k": 3.5e6, "tyre_c": 0,
                              "suspension": {"body": b, "k": 2e6, "c": 3e4}}
                             for i, b in enumerate(bodies)]}
        s = {"vehicle": vehicle, "road.class": "smooth"}
        h = vbi.run(SEED, set=s, histories=True)["histories"]
        got = [n for n in h if n.startswith("body_acceleration")]
        self.assertEqual(got, ["body_acceleration_m_s2_v0_" + b for b in bodies])
        self.assertFalse(numpy.array_equal(h[got[0]], h[got[1]]))
        # two points that %.6g cannot tell apart: refused, naming the key
        s["output.points"] = [12.5, 12.5000001]
        with self.assertRaises(vbi.InputError) as cm:
            vbi.run(SEED, set=s, histories=True)
        self.assertIn("output.points: two history columns named", str(cm.exception))
        # without histories=True none are recorded, so no clash arises
        self.assertNotIn("histories", vbi.run(SEED, set=s))


class Exceptions(unittest.TestCase):
    def raises(self, cls, text, call, *args, **kw):
        with self.assertRaises(cls) as cm:
            call(*args, **kw)
        for t in text:
            self.assertIn(t, str(cm.exception))
        self.assertNotIn("\n", str(cm.exception))
        return cm.exception

    def test_input_errors_name_the_key(self):
        self.raises(vbi.InputError, ["--set", "bridge.EI", "-5"], vbi.run, None,
                    set={"bridge.EI": -5})
        self.raises(vbi.InputError, ["--set", "bridge.nope", "unknown key"], vbi.run, SEED,
                    set={"bridge.nope": 1})
        with open(SEED) as f:
            config = json.load(f)
        config["bridge"]["mass_per_length"] = "heavy"
        self.raises(vbi.InputError, ["<dict>", "bridge.mass_per_length"], vbi.run, config)
        config["bridge"]["mass_per_length"] = float("nan")
        self.raises(vbi.InputError, ["<dict>"], vbi.run, config)
        self.raises(vbi.InputError, ["no_such_case.json"], vbi.run, "no_such_case.json")
        self.raises(vbi.InputError, ["count"], vbi.modes, SEED, count=0)
        self.raises(vbi.InputError, ["speeds_kmh", "FROM:TO:STEP"], vbi.scan, SEED,
                    speeds_kmh=(80, 40, 5))
        self.raises(vbi.InputError, ["speeds_kmh"], vbi.scan, SEED, speeds_kmh="fast")
        self.raises(vbi.InputError, ["realizations"], vbi.scan, SEED, speeds_kmh=(40, 60, 10),
                    realizations=0)
        self.raises(vbi.InputError, ["road.class"], vbi.road, SEED, set={"road.class": "Q"})
        self.raises(vbi.InputError, ["study"], vbi.study, SEED)  # no "study" block
        self.raises(vbi.InputError, ["sobol.base_samples"], vbi.sobol, SEED,
                    set={"sobol": dict(SameAsCommandLine.SOBOL, base_samples=-3)})
        self.raises(vbi.InputError, ["threads"], vbi.study, SEED, threads=-1)
        self.raises(vbi.InputError, ["analysis.solver"], vbi.codes, SEED,
                    set={"analysis.solver": "exact"})
        self.assertTrue(issubclass(vbi.InputError, vbi.Error))
        self.assertRaises(TypeError, vbi.run, 42)

    def test_other_failures_are_error(self):
        # The statuses that are not the input's fault (ENOMEM = 3 ... EIO = 8
        # in include/vbi/error.h) become vbi.Error, not InputError; none can
        # be provoked from Python without exhausting memory, so the mapping is
        # checked with the library's own classification.
        err = _lib.ffi.new("vbi_error *")
        for status in range(1, 9):
            with self.assertRaises(vbi.Error) as cm:
                vbi._raise(status, err)
            self.assertEqual(isinstance(cm.exception, vbi.InputError), status in (1, 2, 4))
            self.assertTrue(str(cm.exception).startswith("E"))  # the status name

    def test_cdef_matches_the_header(self):
        with open(os.path.join(ROOT, "include", "vbi", "error.h")) as f:
            header = f.read()
        size = int(re.search(r"#define VBI_ERROR_MSG_SIZE (\d+)", header).group(1))
        self.assertEqual(size, _lib.ERROR_MSG_SIZE)
        self.assertEqual(_lib.ffi.sizeof("vbi_error"), 4 + size)
        names = re.search(r"typedef enum vbi_status \{(.*?)\}", header, re.S).group(1)
        order = re.findall(r"\b(VBI_[A-Z]+)\b", names)
        self.assertEqual(order[:9], ["VBI_OK", "VBI_EINVAL", "VBI_ECONFIG", "VBI_ENOMEM",
                                     "VBI_ENOTPOSDEF", "VBI_EDIVERGED", "VBI_ECONTACT",
                                     "VBI_ELAPACK", "VBI_EIO"])


class Threads(unittest.TestCase):
    # Long enough (~0.3 s each on one core) for the CPU clocks to be sampled.
    # Long enough for a few hundred 5 ms windows: at load 7-8 only a few per
    # cent of them find both threads on a core, and the faster fem step
    # (issue 17) had cut 200 elements to about 50 windows (2 with both).
    CASES = [{"analysis.solver": "fem", "bridge.elements_per_span": 400,
              "analysis.dt": 0.0002},
             {"analysis.solver": "fem", "bridge.elements_per_span": 400,
              "analysis.dt": 0.0002, "analysis.speed_kmh": 61.3, "road.seed": 5}]

    def test_two_threads_at_once(self):
        t0 = time.perf_counter()
        serial = [without_timings(vbi.run(SEED, set=s)) for s in self.CASES]
        serial_wall = time.perf_counter() - t0
        self.assertNotEqual(serial[0], serial[1])
        results = [None, None]
        clocks = [None, None]
        # Each worker publishes its own CPU clock while it is alive and waits
        # until this thread has read both clocks once: asking for the clock of
        # a thread by its ident after start() races with a thread that has
        # already finished (ESRCH, seen once in CI on a quiet machine).
        ready, go = threading.Barrier(3), threading.Barrier(3)

        def work(i):
            clocks[i] = time.pthread_getcpuclockid(threading.get_ident())
            ready.wait()
            go.wait()
            results[i] = without_timings(vbi.run(SEED, set=self.CASES[i]))

        threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
        for t in threads:
            t.start()
        ready.wait()
        # Sample both threads' CPU clocks from this thread: a window in which
        # both advanced had both computing. Holding the GIL in the C call
        # would stop this loop (and the other thread) until the call returns.
        last = [time.clock_gettime(c) for c in clocks]
        t0 = time.perf_counter()
        go.wait()
        windows = both = 0
        while all(t.is_alive() for t in threads):
            time.sleep(0.005)
            try:
                now = [time.clock_gettime(c) for c in clocks]
            except OSError:  # a thread ended between the test and the read
                break
            windows += 1
            # 0.5 ms of CPU in a 5 ms window: computing, not waiting
            if all(n - l > 5e-4 for n, l in zip(now, last)):
                both += 1
            last = now
        for t in threads:
            t.join()
        wall = time.perf_counter() - t0
        self.assertEqual(results, serial)
        print("\n  two threads: %d of %d sampling windows had both computing; "
              "%.3f s wall for both (one after the other: %.3f s)"
              % (both, windows, wall, serial_wall))
        self.assertGreaterEqual(windows, 10)
        # One after the other (a lock around the call, or the GIL held),
        # only the window of the hand-over can show both advancing: 0 or 1
        # (measured: 0 of about 60 with a lock). On a loaded machine the share of
        # windows with both on a core falls (12 of 129 at load 11 on 2 cores),
        # so the test asks for several such windows, not for a share.
        self.assertGreaterEqual(both, 3)


class Example(unittest.TestCase):
    def test_seed_scan(self):
        out = tempfile.mkdtemp(prefix="vbi_test_python_example.")
        try:
            png = os.path.join(out, "scan.png")
            p = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python",
                                                             "seed_scan.py"), png],
                               capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            scan = vbi.scan(None, speeds_kmh=(40, 160, 5))
            self.assertEqual(len(p.stdout.splitlines()), 2 + len(scan["speeds_kmh"])
                             + len(scan["peaks"]))
            try:
                import matplotlib  # noqa: F401
                self.assertTrue(os.path.getsize(png) > 1000)
            except ImportError:
                self.assertIn("matplotlib is not installed", p.stdout)
                self.assertFalse(os.path.exists(png))
        finally:
            shutil.rmtree(out)


class Location(unittest.TestCase):
    def test_build_tree_library(self):
        want = os.environ.get("VBI_LIBRARY", os.path.join(ROOT, "build", "libvbi.so.0"))
        self.assertEqual(vbi.library, os.path.realpath(want))
        out = subprocess.run([CLI, "--version"], capture_output=True, text=True).stdout
        self.assertEqual("vbi " + vbi.version(), out.strip())

    def test_installed_package(self):
        prefix = tempfile.mkdtemp(prefix="vbi_test_python_install.")
        try:
            env = {k: v for k, v in os.environ.items()
                   if k not in ("MAKEFLAGS", "MAKELEVEL", "MFLAGS", "VBI_LIBRARY", "PYTHONPATH")}
            build = os.path.dirname(os.environ.get("VBI_LIBRARY", "build/libvbi.so.0"))
            subprocess.run(["make", "-s", "install", "PREFIX=" + prefix, "BUILD=" + build],
                           cwd=ROOT, env=env, check=True, capture_output=True)
            site = os.path.join(prefix, "lib", "python3", "dist-packages")
            env["PYTHONPATH"] = site
            code = ("import vbi, json; print(vbi.library); "
                    "print(json.dumps(vbi.run()))")
            p = subprocess.run([sys.executable, "-c", code], cwd=tempfile.gettempdir(),
                               env=env, capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            lib_path, doc = p.stdout.split("\n", 1)
            self.assertEqual(lib_path, os.path.realpath(os.path.join(prefix, "lib",
                                                                     "libvbi.so.0")))
            self.assertEqual(without_timings(json.loads(doc)), without_timings(cli("run")))
        finally:
            shutil.rmtree(prefix)


if __name__ == "__main__":
    unittest.main()
