"""The C library behind the package: libvbi.so.0 opened with cffi (ABI mode).

Where the library is looked for, in order:
  1. $VBI_LIBRARY, the path of a libvbi.so.0 (or another build of it);
  2. the build tree: <repository>/build/libvbi.so.0 when this package is
     python/vbi/ of a repository (PYTHONPATH=python after make);
  3. the installed library beside an installed package:
     PREFIX/lib/libvbi.so.0 for PREFIX/lib/python3/dist-packages/vbi/;
  4. libvbi.so.0 on the dynamic linker's search path.

Only the declarations below are used: what include/vbi/config.h, error.h and
report.h declare for them (tests/python checks VBI_ERROR_MSG_SIZE against
the header).
"""
import os

import cffi

CDEF = """
typedef int vbi_status;
typedef struct vbi_error { vbi_status code; char msg[512]; } vbi_error;
typedef struct vbi_doc vbi_doc;
typedef struct vbi_history vbi_history;

const char *vbi_version(void);
const char *vbi_status_name(vbi_status code);
int vbi_status_is_input_error(vbi_status code);

vbi_status vbi_doc_load(const char *path, vbi_doc **out, vbi_error *err);
vbi_status vbi_doc_parse(const char *text, const char *name, const char *base_dir,
                         vbi_doc **out, vbi_error *err);
void vbi_doc_destroy(vbi_doc *doc);
vbi_status vbi_doc_set(vbi_doc *doc, const char *assignment, vbi_error *err);

void vbi_document_free(char *json);
vbi_status vbi_run_document(const vbi_doc *doc, int histories, char **json,
                            vbi_history **history, vbi_error *err);
int vbi_history_columns(const vbi_history *h);
long vbi_history_rows(const vbi_history *h);
const char *vbi_history_name(const vbi_history *h, int column);
const double *vbi_history_data(const vbi_history *h);
void vbi_history_destroy(vbi_history *h);
vbi_status vbi_modes_document(const vbi_doc *doc, int count, char **json, vbi_error *err);
vbi_status vbi_scan_document(const vbi_doc *doc, double from_, double to, double step,
                             int kmh, int realizations, int threads, char **json,
                             vbi_error *err);
vbi_status vbi_codes_document(const vbi_doc *doc, char **json, vbi_error *err);
vbi_status vbi_codes_document_n(const vbi_doc *doc, int realizations, int threads, char **json,
                                vbi_error *err);
vbi_status vbi_road_document(const vbi_doc *doc, char **json, vbi_error *err);
vbi_status vbi_study_document(const vbi_doc *doc, int threads, char **json, vbi_error *err);
vbi_status vbi_sobol_document(const vbi_doc *doc, int threads, char **json, vbi_error *err);
"""

ERROR_MSG_SIZE = 512  # VBI_ERROR_MSG_SIZE of include/vbi/error.h

ffi = cffi.FFI()
ffi.cdef(CDEF)
# OpenBLAS on one thread with its idle workers stopped (include/vbi/solve.h).
ffi.cdef("void vbi_blas_single_thread(void);")


def _candidates():
    env = os.environ.get("VBI_LIBRARY")
    if env:
        yield env
        return
    here = os.path.dirname(os.path.abspath(__file__))
    yield os.path.join(here, "..", "..", "build", "libvbi.so.0")
    yield os.path.join(here, "..", "..", "..", "libvbi.so.0")
    yield "libvbi.so.0"


def _open():
    tried = []
    for path in _candidates():
        if os.sep in path and not os.path.exists(path):
            tried.append(path)
            continue
        try:
            # Never unloaded (also linked -z nodelete): the OpenMP threads of
            # a scan stay alive in libgomp after it, and unmapping it under
            # them at exit crashes the interpreter.
            flags = ffi.RTLD_NOW | getattr(ffi, "RTLD_NODELETE", 0)
            return ffi.dlopen(path, flags), os.path.realpath(path) if os.sep in path else path
        except OSError as e:
            tried.append("%s (%s)" % (path, e))
    raise ImportError("vbi: cannot find libvbi.so.0 (run make, or set VBI_LIBRARY); tried: "
                      + "; ".join(tried))


lib, path = _open()

# As the command line does: vbi parallelises over cases, never inside BLAS,
# so that the numbers are the command's and two threads do not oversubscribe.
lib.vbi_blas_single_thread()
