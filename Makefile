# vbi — vehicle–bridge interaction. Plain GNU make; see README.md.
#
#   make            build/libvbi.a, build/libvbi.so (SONAME libvbi.so.0) and build/vbi
#                   (and build/vbi-mpi where mpicc is found)
#   make test       build and run every test (summary "N passed, N failed")
#   make validate   end-to-end validation cases (validation/), writes results
#   make bench      timing programs (bench/), print and write figures
#   make sanitize   the tests under ASan+UBSan, in build-sanitize/
#   make fuzz       FUZZ_SECONDS=N: each libFuzzer target of tests/fuzz/ N s
#                   under ASan+UBSan (clang, in build-fuzz/); fails on a finding
#   make complexity clang-tidy cognitive complexity of src/ against its limits
#   make install    PREFIX=/usr/local DESTDIR=  command, headers, libraries, vbi.pc,
#                   templates and examples (share/vbi), docs (share/doc/vbi), man page
#   make clean

VERSION   := 0.1.0
PREFIX    ?= /usr/local
DESTDIR   ?=
BUILD     ?= build
CC        ?= cc
PKGS      := lapacke openblas fftw3 libcjson gsl arpack

PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs $(PKGS) 2>/dev/null)

OPT       ?= -O2
WARN      := -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes -Wvla \
             -Wmissing-prototypes -Wpointer-arith -Wcast-qual -Wwrite-strings \
             -Wformat=2 -Wundef
# -Werror is for CI only (.ci/run sets VBI_WERROR=1).
ifeq ($(VBI_WERROR),1)
WARN += -Werror
endif
DATADIR   := $(PREFIX)/share/vbi
# -ffp-contract=off: no fused multiply-adds the source does not write. The
# solver's fast paths are bitwise their plain forms and the results those of
# earlier builds only while every product is rounded before its sum (GCC's
# default under -std=c11; Clang's default contracts).
CFLAGS_ALL := -std=c11 $(OPT) -g $(WARN) -ffp-contract=off -fopenmp -D_POSIX_C_SOURCE=200809L \
              -DVBI_VERSION_STRING='"$(VERSION)"' \
              -Iinclude -Isrc $(PKG_CFLAGS) \
              $(EXTRA_CFLAGS)
LDLIBS_ALL := $(PKG_LIBS) -fopenmp -lm $(EXTRA_LDFLAGS)

LIB_SRC   := $(sort $(wildcard src/common/*.c src/beam/*.c src/modal/*.c \
              src/vehicle/*.c src/road/*.c src/case/*.c src/solve/*.c src/post/*.c \
              src/study/*.c src/io/*.c src/report/*.c))
CLI_SRC   := $(sort $(wildcard src/cli/*.c))
TEST_SRC  := $(sort $(wildcard tests/test_*.c))
BENCH_SRC := $(sort $(wildcard bench/*.c))
VAL_SRC   := $(sort $(wildcard validation/*.c))
EXAMPLE_SRC := $(sort $(wildcard examples/*.c))

# The git commit the build comes from (vbi_version), in a generated file
# rewritten only when it changes: empty outside a git checkout.
VERSION_C := $(BUILD)/gen/version.c
LIB_OBJ   := $(LIB_SRC:%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/version.o $(BUILD)/obj/road_wisdom.o
# The road synthesis' table of FFTW plans (src/road/road_wisdom.h): every
# transform length up to ROAD_WISDOM_MAX planned once here, against the FFTW
# being linked, by scripts/road-wisdom.c (about 3 s of CPU).
ROAD_WISDOM_MAX := 262144
ROAD_WISDOM_GEN := $(BUILD)/gen/road-wisdom
ROAD_WISDOM_C   := $(BUILD)/gen/road_wisdom.c
# docs/config.md and docs/results.md are built into the command (vbi help).
HELP_C    := $(BUILD)/gen/help_text.c
CLI_OBJ   := $(CLI_SRC:%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/help_text.o
TEST_BIN  := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_BIN := $(BENCH_SRC:bench/%.c=$(BUILD)/bench/%)
VAL_BIN   := $(VAL_SRC:validation/%.c=$(BUILD)/validation/%)
EXAMPLE_BIN := $(EXAMPLE_SRC:examples/%.c=$(BUILD)/examples/%)

# The interpreter of Debian's python3-cffi and python3-numpy (setup-debian)
# for the Python package's tests and benchmark.
PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)
PYDIR   = $(PREFIX)/lib/python3/dist-packages

LIB := $(BUILD)/libvbi.a
CLI := $(BUILD)/vbi

# build/vbi-mpi (src/mpi/), where mpicc is found: the command line objects of
# vbi without its main() (src/cli/main.c again, with VBI_CLI_NO_MAIN), the MPI
# scheduler and libvbi.a; libvbi itself never sees MPI.
MPICC      ?= mpicc
# mpicc wraps the compiler of CC too (Open MPI's OMPI_CC, MPICH's MPICH_CC),
# so that vbi-mpi links the library's OpenMP code with its own runtime
# (`make CC=clang` built it with gcc's, which lacks libomp's __kmpc_*)
MPI_ENV    := OMPI_CC="$(CC)" MPICH_CC="$(CC)"
HAVE_MPICC := $(shell command -v $(MPICC) 2>/dev/null)
MPI_SRC    := $(sort $(wildcard src/mpi/*.c))
MPI_OBJ    := $(MPI_SRC:%.c=$(BUILD)/obj/%.o)
MPI_CLI    := $(BUILD)/vbi-mpi
MPI_CLI_OBJ := $(filter-out $(BUILD)/obj/src/cli/main.o,$(CLI_OBJ)) $(BUILD)/obj/cli-nomain/main.o
MPI_TARGET := $(if $(HAVE_MPICC),$(MPI_CLI),mpi-skipped)
# The shared library: libvbi.so.VERSION with SONAME libvbi.so.0 and the
# links libvbi.so.0 and libvbi.so beside it; it exports only the public API
# (the version script scripts/export-map makes from include/vbi/*.h).
SOMAJOR := 0
SONAME  := libvbi.so.$(SOMAJOR)
SO      := $(BUILD)/libvbi.so.$(VERSION)
SOMAP   := $(BUILD)/libvbi.map

.PHONY: all test test-noclones validate bench sanitize fuzz fuzz-build install clean check-deps complexity mpi-skipped FORCE
.SUFFIXES:

all: check-deps $(LIB) $(SO) $(CLI) $(MPI_TARGET)

check-deps:
	@pkg-config --exists $(PKGS) || { \
	  echo "vbi: missing development packages ($(PKGS)); run scripts/setup-debian first" >&2; \
	  exit 1; }

# Everything compiled is rebuilt when the compiler, the flags or this Makefile
# change, not only when a source or header does (make sees only file times):
# $(FLAGS) holds the command line, rewritten only when it changes. Without it
# a build directory kept across such a change links stale objects (objects
# made before -fPIC, or with another struct layout). The line is fixed here,
# at parse time: in the recipe, CFLAGS_ALL would carry the target-specific
# -fPIC of whichever object first asked for $(FLAGS), so its content (and a
# full rebuild) would depend on the order of the goals.
FLAGS := $(BUILD)/flags
FLAGS_LINE := $(CC) $(CFLAGS_ALL) $(LDLIBS_ALL)
$(FLAGS): FORCE
	$(shell mkdir -p $(dir $@))$(file >$@.tmp,$(FLAGS_LINE))
	@if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@; fi

# Where the templates are looked up (src/io/templates.c): compiled into that
# one object, from a stamp of its own, so `make install PREFIX=...` rebuilds
# that object, not every one.
TEMPLATE_PATHS := -DVBI_DATADIR='"$(DATADIR)"' -DVBI_SRCDIR='"$(CURDIR)"' \
                  -DVBI_BUILDDIR='"$(abspath $(BUILD))"'
PATHS := $(BUILD)/gen/paths
$(PATHS): FORCE
	$(shell mkdir -p $(dir $@))$(file >$@.tmp,$(TEMPLATE_PATHS))
	@if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@; fi
$(BUILD)/obj/src/io/templates.o: CFLAGS_ALL += $(TEMPLATE_PATHS)
$(BUILD)/obj/src/io/templates.o: $(PATHS)

$(BUILD)/obj/%.o: %.c $(FLAGS) Makefile
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -MMD -MP -c $< -o $@

$(VERSION_C): FORCE
	@mkdir -p $(dir $@)
	@c=$$(git describe --always --dirty 2>/dev/null || true); \
	 printf '/* Generated by the Makefile: do not edit. */\nconst char *vbi_build_commit(void);\nconst char *vbi_build_commit(void) { return "%s"; }\n' "$$c" > $@.tmp; \
	 if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv $@.tmp $@; fi

$(BUILD)/obj/version.o: $(VERSION_C) $(FLAGS) Makefile
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(ROAD_WISDOM_GEN): scripts/road-wisdom.c src/road/road_wisdom.h $(FLAGS) Makefile
	@mkdir -p $(dir $@)
	$(CC) -std=c11 -O2 -Isrc $(shell pkg-config --cflags fftw3) -o $@ $< \
	  $(shell pkg-config --libs fftw3)

$(ROAD_WISDOM_C): $(ROAD_WISDOM_GEN)
	$(ROAD_WISDOM_GEN) $@ $(ROAD_WISDOM_MAX)

$(BUILD)/obj/road_wisdom.o: $(ROAD_WISDOM_C) src/road/road_wisdom.h $(FLAGS) Makefile
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(HELP_C): docs/config.md docs/results.md scripts/embed-text
	@mkdir -p $(dir $@)
	sh scripts/embed-text $@ vbi_help_config=docs/config.md vbi_help_results=docs/results.md

$(BUILD)/obj/help_text.o: $(HELP_C) $(FLAGS) Makefile
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

# One set of objects for both libraries, position-independent for the
# shared one (the static library and the command use the very same code).
$(LIB_OBJ): CFLAGS_ALL += -fPIC -fno-semantic-interposition

$(LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@
	ar rcs $@ $^

$(SOMAP): $(LIB_OBJ) $(wildcard include/vbi/*.h) scripts/export-map
	sh scripts/export-map $@ "$(CC) -E -P -std=c11 -Iinclude" $(LIB_OBJ)

# -z nodelete: a dlopen'ed libvbi (Python) is never unloaded, nor libgomp with
# it, whose idle OpenMP threads outlive a scan (unmapped under them, at exit).
$(SO): $(LIB_OBJ) $(SOMAP)
	$(CC) -shared -Wl,-soname,$(SONAME) -Wl,--version-script=$(SOMAP) -Wl,--no-undefined \
	  -Wl,-z,nodelete \
	  -o $@ $(LIB_OBJ) $(LDLIBS_ALL)
	ln -sf libvbi.so.$(VERSION) $(BUILD)/$(SONAME)
	ln -sf $(SONAME) $(BUILD)/libvbi.so

$(CLI): $(CLI_OBJ) $(LIB)
	$(CC) $(CFLAGS_ALL) -o $@ $(CLI_OBJ) $(LIB) $(LDLIBS_ALL)

# (a rule of its own, not a target-specific CC, which $(FLAGS) would inherit)
$(BUILD)/obj/src/mpi/%.o: src/mpi/%.c $(FLAGS) Makefile
	@mkdir -p $(dir $@)
	$(MPI_ENV) $(MPICC) $(CFLAGS_ALL) -MMD -MP -c $< -o $@

$(BUILD)/obj/cli-nomain/main.o: src/cli/main.c $(FLAGS) Makefile
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -DVBI_CLI_NO_MAIN -MMD -MP -c $< -o $@

$(MPI_CLI): $(MPI_OBJ) $(MPI_CLI_OBJ) $(LIB)
	$(MPI_ENV) $(MPICC) $(CFLAGS_ALL) -o $@ $(MPI_OBJ) $(MPI_CLI_OBJ) $(LIB) $(LDLIBS_ALL)

mpi-skipped:
	@echo "vbi: mpicc not found: build/vbi-mpi skipped (scripts/setup-debian installs Open MPI)"

$(BUILD)/tests/%: tests/%.c tests/harness.h tests/shell.h $(LIB) $(FLAGS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Itests -o $@ $< $(LIB) $(LDLIBS_ALL)

$(BUILD)/bench/%: bench/%.c bench/bench.h $(LIB) $(FLAGS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -o $@ $< $(LIB) $(LDLIBS_ALL)

$(BUILD)/examples/%: examples/%.c $(LIB) $(FLAGS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -o $@ $< $(LIB) $(LDLIBS_ALL)

$(BUILD)/validation/%: validation/%.c $(LIB) $(FLAGS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Ivalidation -o $@ $< $(LIB) $(LDLIBS_ALL)

# Tests run from the repository root; tests that exercise the command find it
# through VBI_CLI, the examples (built here, run by test_examples) through
# VBI_BUILD, the compiler that links against the installed library (a clang
# build's OpenMP code needs clang's runtime) through VBI_CC.
test: all $(TEST_BIN) $(EXAMPLE_BIN)
	VBI_CLI=$(CLI) VBI_BUILD=$(BUILD) VBI_EXTRA_LDFLAGS="$(EXTRA_LDFLAGS)" VBI_PYTHON=$(PYTHON) \
	  VBI_CC="$(CC)" \
	  VBI_MPI="$(if $(HAVE_MPICC),$(MPI_CLI))" sh tests/run.sh $(TEST_BIN) tests/test_python.sh

# The default (non-AVX2) clones of the target_clones functions, which this
# machine's dispatcher never picks: the library built without clones
# (-DVBI_NO_CLONES) in build-noclones/ (checked to hold no AVX2 clone), the
# tests whose expected values do not depend on the build run against it, and
# `vbi run --out` of every configs/*.json, both solvers, compared byte for
# byte with this build's (scripts/same-outputs).
NOCLONES_TESTS := test_golden test_sites test_solver test_road
test-noclones: $(CLI)
	$(MAKE) BUILD=build-noclones EXTRA_CFLAGS="$(EXTRA_CFLAGS) -DVBI_NO_CLONES" \
	  build-noclones/vbi $(NOCLONES_TESTS:%=build-noclones/tests/%)
	@if nm build-noclones/libvbi.a | grep -q '\.avx2$$'; then \
	  echo "test-noclones: build-noclones/libvbi.a has AVX2 clones"; exit 1; fi
	VBI_CLI=build-noclones/vbi VBI_BUILD=build-noclones sh tests/run.sh \
	  $(NOCLONES_TESTS:%=build-noclones/tests/%)
	sh scripts/same-outputs $(CLI) build-noclones/vbi configs/*.json

validate: all $(VAL_BIN)
	VBI_CLI=$(CLI) sh validation/run.sh $(VAL_BIN)

bench: all $(BENCH_BIN)
	VBI_CLI=$(CLI) VBI_MPI="$(if $(HAVE_MPICC),$(MPI_CLI))" sh bench/run.sh $(BENCH_BIN)
	VBI_CLI=$(CLI) VBI_LIBRARY=$(BUILD)/libvbi.so.0 PYTHONPATH=python \
	  $(PYTHON) bench/bench_python.py

# Cognitive complexity of every function in src/ against the limits of
# issue 10 (clang-tidy; scripts/complexity).
complexity:
	sh scripts/complexity

# tests/lsan.supp: Open MPI's own allocations at exit, not vbi's. Its
# components are dlopen'ed and closed before LeakSanitizer reports, so only
# the slow unwinder gives their leaks a stack the suppressions can match:
# mpirun's ranks alone get it (Open MPI's mca_base_env_list), the other tests
# keep the fast one.
sanitize:
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	OMPI_MCA_mca_base_env_list="ASAN_OPTIONS=fast_unwind_on_malloc=0" \
	$(MAKE) test BUILD=build-sanitize OPT=-O1 \
	  EXTRA_CFLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
	  EXTRA_LDFLAGS="-fsanitize=address,undefined"

# Fuzzing (tests/fuzz/README): the library built by clang with coverage for
# libFuzzer and ASan+UBSan in build-fuzz/, then each target run FUZZ_SECONDS.
# Warnings are not errors there: clang's set differs from the compiler's the
# CI builds with -Werror.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := config set profile rainflow
FUZZ_SAN  := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
FUZZ_BIN  := $(FUZZ_TARGETS:%=$(BUILD)/fuzz/fuzz_%)

fuzz:
	$(MAKE) fuzz-build BUILD=build-fuzz CC=clang OPT=-O1 VBI_WERROR=0 \
	  EXTRA_CFLAGS="$(FUZZ_SAN) -fsanitize=fuzzer-no-link" EXTRA_LDFLAGS="$(FUZZ_SAN)"
	sh tests/fuzz/run.sh build-fuzz $(FUZZ_SECONDS) $(FUZZ_TARGETS)

fuzz-build: $(FUZZ_BIN)

$(BUILD)/fuzz/%: tests/fuzz/%.c tests/fuzz/fuzz.h $(LIB) $(FLAGS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -fsanitize=fuzzer -o $@ $< $(LIB) $(LDLIBS_ALL)

# `pkg-config --libs vbi` links the shared library (which records its own
# dependencies); `pkg-config --static --libs vbi` adds what libvbi.a needs.
$(BUILD)/vbi.pc: FORCE
	@mkdir -p $(dir $@)
	printf '%s\n' "prefix=$(PREFIX)" 'exec_prefix=$${prefix}' \
	  'libdir=$${exec_prefix}/lib' 'includedir=$${prefix}/include' '' \
	  'Name: vbi' 'Description: vehicle-bridge interaction solver' \
	  'Version: $(VERSION)' 'Requires.private: $(PKGS)' \
	  'Libs: -L$${libdir} -lvbi' 'Libs.private: -fopenmp -lm' \
	  'Cflags: -I$${includedir}' > $@

install: all $(BUILD)/vbi.pc
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib \
	  $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/vbi
	install -m 755 $(CLI) $(DESTDIR)$(PREFIX)/bin/vbi
	$(if $(HAVE_MPICC),install -m 755 $(MPI_CLI) $(DESTDIR)$(PREFIX)/bin/vbi-mpi)
	install -m 644 $(LIB) $(DESTDIR)$(PREFIX)/lib/libvbi.a
	install -m 755 $(SO) $(DESTDIR)$(PREFIX)/lib/libvbi.so.$(VERSION)
	ln -sf libvbi.so.$(VERSION) $(DESTDIR)$(PREFIX)/lib/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(PREFIX)/lib/libvbi.so
	install -m 644 include/vbi/*.h $(DESTDIR)$(PREFIX)/include/vbi/
	install -m 644 $(BUILD)/vbi.pc $(DESTDIR)$(PREFIX)/lib/pkgconfig/vbi.pc
	install -d $(DESTDIR)$(PYDIR)/vbi
	install -m 644 python/vbi/*.py $(DESTDIR)$(PYDIR)/vbi/
	install -d $(DESTDIR)$(DATADIR)/vehicles $(DESTDIR)$(PREFIX)/share/doc/vbi \
	  $(DESTDIR)$(PREFIX)/share/man/man1
	install -m 644 configs/*.json $(DESTDIR)$(DATADIR)/
	install -m 644 configs/vehicles/*.json $(DESTDIR)$(DATADIR)/vehicles/
	install -m 644 README.md docs/config.md docs/results.md $(DESTDIR)$(PREFIX)/share/doc/vbi/
	install -m 644 docs/vbi.1 $(DESTDIR)$(PREFIX)/share/man/man1/vbi.1

clean:
	rm -rf build build-sanitize build-fuzz

FORCE:

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
