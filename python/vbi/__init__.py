"""vbi: vehicle-bridge interaction from Python.

A thin layer over the C library (libvbi.so.0): each function takes a
configuration -- a path, a dict, or None for the built-in seed case -- and
optional --set overrides ({"analysis.speed_kmh": 60}), and returns the
document the corresponding `vbi CMD --json` prints, parsed (the library
writes it, for the command line and for this package alike).

    import vbi
    r = vbi.run("case.json", set={"analysis.speed_kmh": 60}, histories=True)
    r["deflection"]["daf"], r["histories"]["t_s"]
    s = vbi.scan(None, speeds_kmh=(40, 140, 5))
    vbi.study("case.json")   # its "study" block; vbi.sobol: its "sobol" block

Errors: InputError (a subclass of Error) for bad input, its message naming
the file (or "--set", or "<dict>") and the key path; Error for other
failures. The computation runs without the GIL: threads run cases at once.
"""
import json
import os

from . import _lib

__all__ = ["run", "modes", "scan", "codes", "road", "study", "sobol", "Error", "InputError",
           "version"]

_ffi, _c = _lib.ffi, _lib.lib

#: The path of the C library in use.
library = _lib.path


class Error(Exception):
    """A failure of vbi that is not the input's fault (e.g. out of memory)."""


class InputError(Error, ValueError):
    """Bad input: the message names the file, the key path and the value."""


def version():
    """The version of the C library, "MAJOR.MINOR.PATCH"."""
    return _ffi.string(_c.vbi_version()).decode()


def _raise(status, err):
    msg = _ffi.string(err.msg).decode("utf-8", "replace")
    if not msg:
        msg = _ffi.string(_c.vbi_status_name(status)).decode()
    raise (InputError if _c.vbi_status_is_input_error(status) else Error)(msg)


def _check(status, err):
    if status != 0:
        _raise(status, err)


def _json_value(value):
    """numpy scalars and arrays as JSON does them."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError("not JSON serialisable: %r" % (value,))


class _Doc:
    """A loaded configuration with the overrides applied (vbi_doc)."""

    def __init__(self, config, set):
        err = _ffi.new("vbi_error *")
        out = _ffi.new("vbi_doc **")
        if config is None:
            st = _c.vbi_doc_load(_ffi.NULL, out, err)
        elif isinstance(config, dict):
            try:
                text = json.dumps(config, allow_nan=False, default=_json_value)
            except (TypeError, ValueError) as e:
                raise InputError("<dict>: not a JSON document: %s" % e) from None
            st = _c.vbi_doc_parse(text.encode(), b"<dict>", os.getcwd().encode(), out, err)
        elif isinstance(config, (str, bytes, os.PathLike)):
            st = _c.vbi_doc_load(os.fsencode(config), out, err)
        else:
            raise TypeError("config: a path, a dict or None (got %s)" % type(config).__name__)
        _check(st, err)
        self.doc = _ffi.gc(out[0], _c.vbi_doc_destroy)
        for path, value in (set or {}).items():
            if isinstance(value, str):
                text = value  # as on the command line: JSON if it parses, else a string
            else:
                try:
                    text = json.dumps(value, allow_nan=False, default=_json_value)
                except (TypeError, ValueError) as e:
                    raise InputError("--set: %s: %s" % (path, e)) from None
            _check(_c.vbi_doc_set(self.doc, ("%s=%s" % (path, text)).encode(), err), err)


def _document(call, *args):
    """Call a vbi_*_document function; the parsed document."""
    err = _ffi.new("vbi_error *")
    out = _ffi.new("char **")
    st = call(*args, out, err)
    _check(st, err)
    try:
        return json.loads(_ffi.string(out[0]).decode())
    finally:
        _c.vbi_document_free(out[0])


def _histories(h):
    import numpy

    rows, cols = _c.vbi_history_rows(h), _c.vbi_history_columns(h)
    data = numpy.frombuffer(_ffi.buffer(_c.vbi_history_data(h), rows * cols * 8),
                            dtype=numpy.float64).reshape(rows, cols)
    out = {}
    for j in range(cols):
        name = _ffi.string(_c.vbi_history_name(h, j)).decode()
        if name in out:  # a dict keeps one of two equal keys: refuse, do not lose a column
            raise Error("histories: two columns named %r" % name)
        out[name] = data[:, j].copy()
    return out


def run(config=None, set=None, histories=False):
    """One simulation: the document of `vbi run --json`; with histories=True
    also "histories", {column: numpy array} with the columns of
    histories.csv (as analysis.histories = true keeps them)."""
    d = _Doc(config, set)
    err = _ffi.new("vbi_error *")
    out = _ffi.new("char **")
    hist = _ffi.new("vbi_history **")
    _check(_c.vbi_run_document(d.doc, 1 if histories else 0, out, hist, err), err)
    try:
        result = json.loads(_ffi.string(out[0]).decode())
        if histories:
            result["histories"] = _histories(hist[0])
    finally:
        _c.vbi_document_free(out[0])
        _c.vbi_history_destroy(hist[0])
    return result


def modes(config, count=None, set=None):
    """The bridge's first `count` modes (default: the first 10, or every mode
    of a coarser model): the document of `vbi modes --json`."""
    if count is None:
        count = 0  # the library's default count
    elif not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise InputError("count: must be a whole number of at least 1 (got %r)" % (count,))
    return _document(_c.vbi_modes_document, _Doc(config, set).doc, count)


def _whole(name, value):
    if not isinstance(value, int) or isinstance(value, bool):
        raise InputError("%s: must be a whole number (got %r)" % (name, value))


def _range(name, value):
    try:
        lo, hi, step = (float(v) for v in value)
    except (TypeError, ValueError):
        raise InputError("%s: expected (from, to, step) (got %r)" % (name, value)) from None
    return lo, hi, step


def scan(config, speeds_kmh=None, realizations=1, set=None, speeds=None, threads=0):
    """One run per speed: the document of `vbi scan --json`. The speeds as
    speeds_kmh=(from, to, step) in km/h or speeds=(from, to, step) in m/s;
    `realizations` road profiles per speed; `threads` (0: OpenMP's default)."""
    if (speeds_kmh is None) == (speeds is None):
        raise InputError("scan: give one of speeds_kmh=(from, to, step) and speeds=(...) (m/s)")
    kmh = speeds_kmh is not None
    lo, hi, step = _range("speeds_kmh" if kmh else "speeds", speeds_kmh if kmh else speeds)
    _whole("realizations", realizations)
    _whole("threads", threads)
    return _document(_c.vbi_scan_document, _Doc(config, set).doc, lo, hi, step, 1 if kmh else 0,
                     realizations, threads)


def codes(config, set=None, realizations=1, threads=0):
    """Design-code dynamic factors beside the computed DAF: `vbi codes --json`;
    with `realizations` > 1 the codes are compared with the P95 of that many
    road profiles (`vbi codes --realizations N`); `threads` (0: OpenMP's
    default)."""
    _whole("realizations", realizations)
    _whole("threads", threads)
    return _document(_c.vbi_codes_document_n, _Doc(config, set).doc, realizations, threads)


def road(config, set=None):
    """The road profile, its PSD against ISO 8608 and its class: `vbi road --json`."""
    return _document(_c.vbi_road_document, _Doc(config, set).doc)


def study(config, set=None, threads=0):
    """The grid x road profiles of the configuration's "study" block: the
    document of `vbi study --json` (no log: every run is made)."""
    _whole("threads", threads)
    return _document(_c.vbi_study_document, _Doc(config, set).doc, threads)


def sobol(config, set=None, threads=0):
    """The Sobol indices of the configuration's "sobol" block: the document
    of `vbi sobol --json` (no log: every run is made)."""
    _whole("threads", threads)
    return _document(_c.vbi_sobol_document, _Doc(config, set).doc, threads)
