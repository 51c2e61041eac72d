# caustab -- see README.md. Targets: all (default), demo, test, bench, mpi,
# install, uninstall, clean.
CC      ?= cc
# Portable by default: the hot loops carry x86-64-v3 and -v4 copies picked
# at load time (CT_HOT in src/lib/core/base.h); NATIVE=1 tunes the rest for
# this machine too.
CFLAGS  ?= -O3
ifeq ($(NATIVE),1)
override CFLAGS += -march=native
endif
override CFLAGS += -std=c11 -Wall -Wextra -Wno-unused-function -D_DEFAULT_SOURCE
PKG_CONFIG ?= pkg-config
# the library sees its internal headers; the program only the public one
LIB_INC  = -Isrc/include -Isrc/lib $(shell $(PKG_CONFIG) --cflags-only-I OpenEXR 2>/dev/null || echo -I/usr/include/OpenEXR)
CLI_INC  = -Isrc/include
# what the shared library exports: CT_API only
LIB_FLAGS = -fPIC -fvisibility=hidden -DCT_BUILDING_LIBRARY
CXX     ?= g++
CXXFLAGS ?= -O2
override CXXFLAGS += -std=c++17 -Wall -Wextra
# OpenEXR's own .pc names its C++ libraries too; only the C core is used
EXR_LIBS ?= -lOpenEXRCore-3_1
PKG_LIBS ?= $(shell $(PKG_CONFIG) --libs fftw3f fftw3 libpng zlib 2>/dev/null || echo -lfftw3f -lfftw3 -lpng -lz)
LDLIBS   ?= $(EXR_LIBS) $(PKG_LIBS) -lm -lpthread -ldl
# the OpenVDB module (src/lib/vdb/vdb_shim.cc), loaded at need by src/lib/vdb/vdb_module.c
VDB_LIBS = -lopenvdb -ltbb -lImath-3_1
PYTHON  ?= /usr/bin/python3
B        = build

# The library: src/lib/<stage>/*.c, the pipeline's stages from the bottom
# (core, read, surface, screen, filter, propagate, stack, vdb, io, tools, job;
# each includes only from those before it: scripts/check_layers.sh);
# the program: src/cli/.
LIB_SRC  = $(wildcard src/lib/*/*.c)
LIB_OBJ  = $(LIB_SRC:src/%.c=$(B)/obj/%.o)
# each object depends on the headers it really includes (-MMD -MP: the
# compiler writes build/obj/.../NAME.d beside NAME.o, read back below)
DEPFLAGS = -MMD -MP
# a program compiled and linked in one step keeps its list in $(B)/dep/
# (not beside it: tests/run.sh runs every build/tests/test_*)
PROG_DEPFLAGS = -MMD -MP -MF $(B)/dep/$(@F).d
VDB_MODULE = $(B)/libcaustab-vdb.so
# the shared library: libcaustab.so.MAJOR (the soname) -> .so.VERSION
VERSION := $(shell sed -n 's/^\#define CT_VERSION "\(.*\)"/\1/p' src/include/caustab/core.h)
MAJOR   := $(firstword $(subst ., ,$(VERSION)))
SHARED   = $(B)/libcaustab.so.$(VERSION)
CLI_SRC  = $(wildcard src/cli/*.c)
CLI_OBJ  = $(CLI_SRC:src/%.c=$(B)/obj/%.o)
# build/caustab-mpi (make mpi): the same program with src/cli/mpi/ranks.c for cli_ranks.c
MPICC   ?= mpicc
MPI_CLI_OBJ = $(filter-out $(B)/obj/cli/cli_ranks.o,$(CLI_OBJ)) $(B)/obj/cli/mpi/ranks.o
TEST_SRC = $(wildcard tests/test_*.c)
TEST_BIN = $(TEST_SRC:tests/%.c=$(B)/tests/%)
FUZZ_NAMES = fuzz_npy fuzz_png fuzz_exr fuzz_options
FUZZ_BIN = $(FUZZ_NAMES:%=$(B)/tests/%)
HEIGHTMAP_FUZZ = $(B)/tests/fuzz_npy $(B)/tests/fuzz_png $(B)/tests/fuzz_exr

.PHONY: mpi all demo test bench render render-blender gallery clean setup asan ubsan leakcheck fuzz install uninstall

all: $(B)/caustab $(SHARED) $(VDB_MODULE) $(TEST_BIN) $(FUZZ_BIN) $(B)/bench_slice $(B)/bench_error

$(B)/obj/lib/%.o: src/lib/%.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(DEPFLAGS) $(LIB_FLAGS) $(LIB_INC) -c $< -o $@

# The rasterizer's selects are if-converted (and so vectorized) only when
# GCC may assume no floating-point trap: the library never unmasks one, and
# the values are the same either way.
$(B)/obj/lib/propagate/beams.o: override CFLAGS += -fno-trapping-math
# The ocean's per-mode loops likewise, and sqrt vectorizes only when it
# need not set errno (its arguments are never negative there).
$(B)/obj/lib/surface/surface.o: override CFLAGS += -fno-trapping-math -fno-math-errno
# The water's far kernel (a select and a sqrt of a positive argument a
# pixel) likewise.
$(B)/obj/lib/filter/water.o: override CFLAGS += -fno-trapping-math -fno-math-errno
# The PNG writer's tone mapping (a clamp to [0, 65535]) likewise.
$(B)/obj/lib/io/write_png.o: override CFLAGS += -fno-trapping-math

$(B)/obj/cli/%.o: src/cli/%.c
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(DEPFLAGS) $(CLI_INC) -c $< -o $@

# the one C++ unit (OpenVDB headers take ~20 s to compile: keep it alone),
# a shared module whose one entry point is its function table (no
# -fvisibility=hidden: OpenVDB's template statics must stay shared with
# libopenvdb, or openvdb::initialize() crashes)
$(VDB_MODULE): src/lib/vdb/vdb_shim.cc src/lib/vdb/vdb_shim.h
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) -fPIC -shared $(LDFLAGS) $< $(VDB_LIBS) -o $@

$(B)/libcaustab.a: $(LIB_OBJ)
	rm -f $@ && ar rcs $@ $^

$(SHARED): $(LIB_OBJ)
	$(CC) -shared -Wl,-soname,libcaustab.so.$(MAJOR) -Wl,--no-undefined $(LDFLAGS) $^ $(LDLIBS) -o $@
	ln -sf libcaustab.so.$(VERSION) $(B)/libcaustab.so.$(MAJOR)
	ln -sf libcaustab.so.$(MAJOR) $(B)/libcaustab.so

$(B)/caustab: $(CLI_OBJ) $(B)/libcaustab.a
	$(CC) $(CFLAGS) $(LDFLAGS) $(CLI_OBJ) $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/tests/%: tests/%.c $(B)/libcaustab.a | $(B)/tests
	@mkdir -p $(B)/dep
	$(CC) $(CFLAGS) $(PROG_DEPFLAGS) $(LIB_INC) $(LDFLAGS) -Itests $< $(B)/libcaustab.a $(LDLIBS) -o $@

mpi: setup $(B)/caustab-mpi $(VDB_MODULE)
$(B)/obj/cli/mpi/ranks.o: src/cli/mpi/ranks.c
	@mkdir -p $(@D)
	$(MPICC) $(CFLAGS) $(DEPFLAGS) $(CLI_INC) -c $< -o $@
$(B)/caustab-mpi: $(MPI_CLI_OBJ) $(B)/libcaustab.a
	$(MPICC) $(CFLAGS) $(LDFLAGS) $(MPI_CLI_OBJ) $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/bench_slice: scripts/bench_slice.c $(B)/libcaustab.a
	@mkdir -p $(B)/dep
	$(CC) $(CFLAGS) $(PROG_DEPFLAGS) $(CLI_INC) $< $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/bench_error: scripts/bench_error.c $(B)/libcaustab.a
	@mkdir -p $(B)/dep
	$(CC) $(CFLAGS) $(PROG_DEPFLAGS) $(LIB_INC) -Itests $< $(B)/libcaustab.a $(LDLIBS) -o $@

# fuzz targets: the regression drivers replay the corpora in make test
$(HEIGHTMAP_FUZZ): $(B)/tests/fuzz_%: tests/fuzz/fuzz_heightmap.c tests/fuzz/replay.c $(B)/libcaustab.a | $(B)/tests
	$(CC) $(CFLAGS) $(LIB_INC) $(LDFLAGS) -DFUZZ_EXT='".$*"' $(filter %.c,$^) $(B)/libcaustab.a $(LDLIBS) -o $@
$(B)/tests/fuzz_options: tests/fuzz/fuzz_options.c tests/fuzz/replay.c $(B)/obj/cli/cli_options.o $(B)/libcaustab.a | $(B)/tests
	$(CC) $(CFLAGS) $(CLI_INC) $(LDFLAGS) -Isrc/cli $(filter %.c %.o,$^) $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/tests:
	mkdir -p $@

setup:
	bash scripts/setup.sh

# make install PREFIX=/usr/local DESTDIR=: the library (.so with its soname
# links, .a), the header, caustab.pc, the program, the OpenVDB module (found
# from the library's own directory: LIBDIR/caustab/), the scenes, the man page.
PREFIX  ?= /usr/local
DESTDIR ?=
BINDIR  ?= $(PREFIX)/bin
LIBDIR  ?= $(PREFIX)/lib
INCDIR  ?= $(PREFIX)/include
DATADIR ?= $(PREFIX)/share
MANDIR  ?= $(DATADIR)/man
INSTALLED = $(BINDIR)/caustab $(LIBDIR)/libcaustab.a $(LIBDIR)/libcaustab.so.$(VERSION) \
            $(LIBDIR)/libcaustab.so.$(MAJOR) $(LIBDIR)/libcaustab.so $(LIBDIR)/caustab/libcaustab-vdb.so \
            $(INCDIR)/caustab.h $(patsubst src/include/%,$(INCDIR)/%,$(wildcard src/include/caustab/*.h)) \
            $(LIBDIR)/pkgconfig/caustab.pc $(MANDIR)/man1/caustab.1
install: $(B)/caustab $(B)/libcaustab.a $(SHARED) $(VDB_MODULE)
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR)/caustab $(DESTDIR)$(LIBDIR)/pkgconfig $(DESTDIR)$(INCDIR)/caustab \
	  $(DESTDIR)$(MANDIR)/man1 $(DESTDIR)$(DATADIR)/caustab/scenes/blender
	install -m 755 $(B)/caustab $(DESTDIR)$(BINDIR)/caustab
	install -m 644 $(B)/libcaustab.a $(DESTDIR)$(LIBDIR)/libcaustab.a
	install -m 755 $(SHARED) $(DESTDIR)$(LIBDIR)/libcaustab.so.$(VERSION)
	ln -sf libcaustab.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libcaustab.so.$(MAJOR)
	ln -sf libcaustab.so.$(MAJOR) $(DESTDIR)$(LIBDIR)/libcaustab.so
	install -m 755 $(VDB_MODULE) $(DESTDIR)$(LIBDIR)/caustab/libcaustab-vdb.so
	install -m 644 src/include/caustab.h $(DESTDIR)$(INCDIR)/caustab.h
	install -m 644 src/include/caustab/*.h $(DESTDIR)$(INCDIR)/caustab/
	sed -e 's|@PREFIX@|$(PREFIX)|; s|@LIBDIR@|$(LIBDIR)|; s|@INCDIR@|$(INCDIR)|; s|@VERSION@|$(VERSION)|' \
	  -e 's|@LIBS@|$(LDLIBS)|' docs/caustab.pc.in > $(DESTDIR)$(LIBDIR)/pkgconfig/caustab.pc
	install -m 644 docs/caustab.1 $(DESTDIR)$(MANDIR)/man1/caustab.1
	install -m 644 scenes/*.pov scenes/*.inc $(DESTDIR)$(DATADIR)/caustab/scenes/
	install -m 644 scenes/blender/*.py $(DESTDIR)$(DATADIR)/caustab/scenes/blender/

uninstall:
	rm -f $(INSTALLED:%=$(DESTDIR)%)
	rm -rf $(DESTDIR)$(DATADIR)/caustab
	-rmdir $(DESTDIR)$(INCDIR)/caustab 2>/dev/null
	-rmdir $(DESTDIR)$(LIBDIR)/caustab 2>/dev/null

# The two commands of README.md.
demo: setup all
	bash scripts/demo.sh

test: setup all mpi
	bash tests/run.sh

bench: setup all
	bash scripts/bench.sh

# POV-Ray renders of scenes/ into out/render (FULL=1, ANIM=1: see the script)
render: setup all
	bash scripts/render.sh

# the underwater volume by Blender (Cycles, headless) into out/render/blender_underwater.png
render-blender: setup all
	bash scripts/render_blender.sh

# docs/gallery/: the scenes at 1280x720 (POV-Ray and Blender), a slice plot, a contact sheet
gallery: setup all mpi
	bash scripts/gallery.sh

# The C tests and the CLI contract again, instrumented (own build trees).
SAN_FLAGS = -O1 -g -fno-omit-frame-pointer
asan: setup
	$(MAKE) B=build-asan CFLAGS="$(SAN_FLAGS) -fsanitize=address" CXXFLAGS="-O1 -g -fsanitize=address" \
	  LDFLAGS="-fsanitize=address -Wl,--no-as-needed -lstdc++" build-asan/caustab build-asan/libcaustab-vdb.so $(TEST_SRC:tests/%.c=build-asan/tests/%) $(FUZZ_NAMES:%=build-asan/tests/%)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  B=build-asan bash tests/run.sh --c-only

ubsan: setup
	$(MAKE) B=build-ubsan CFLAGS="$(SAN_FLAGS) -fsanitize=undefined,float-cast-overflow -fno-sanitize-recover=all" \
	  CXXFLAGS="-O1 -g -fsanitize=undefined" LDFLAGS="-fsanitize=undefined" \
	  build-ubsan/caustab build-ubsan/libcaustab-vdb.so $(TEST_SRC:tests/%.c=build-ubsan/tests/%) $(FUZZ_NAMES:%=build-ubsan/tests/%)
	UBSAN_OPTIONS=print_stacktrace=1 B=build-ubsan bash tests/run.sh --c-only

# The C tests and the CLI contract under valgrind memcheck: no leaks, no
# errors. Valgrind 3.19 cannot decode AVX-512, so this tree targets AVX2.
leakcheck: setup
	$(MAKE) B=build-vg CFLAGS="-O1 -g -march=x86-64-v3 -DCT_NO_CLONES" build-vg/caustab build-vg/libcaustab-vdb.so $(TEST_SRC:tests/%.c=build-vg/tests/%) $(FUZZ_NAMES:%=build-vg/tests/%)
	VALGRIND="valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
	  --log-file=$(CURDIR)/build-vg/valgrind.%p.log" B=build-vg bash tests/run.sh --c-only

# libFuzzer on each input parser for FUZZ_SECONDS (60) each; needs clang
# (scripts/setup.sh fuzz installs it). New crashes land in build-fuzz/.
FUZZ_SECONDS ?= 60
FUZZ_CC = clang -O1 -g -fsanitize=fuzzer,address -I/usr/include/OpenEXR -Isrc/include -Isrc/lib -Isrc/cli -D_DEFAULT_SOURCE
fuzz: setup all
	bash scripts/setup.sh fuzz
	mkdir -p build-fuzz
	for t in npy png exr options; do \
	  if [ $$t = options ]; then src="tests/fuzz/fuzz_options.c src/cli/cli_options.c"; def=; \
	  else src=tests/fuzz/fuzz_heightmap.c; def="-DFUZZ_EXT=\".$$t\""; fi; \
	  $(FUZZ_CC) $$def $$src $(LIB_SRC) $(LDLIBS) -o build-fuzz/fuzz_$$t && \
	  mkdir -p build-fuzz/corpus_$$t && cp tests/fuzz/corpus/$$t/* build-fuzz/corpus_$$t/ && \
	  (cd build-fuzz && ./fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -close_fd_mask=2 \
	     -artifact_prefix=crash_$$t- corpus_$$t) || exit 1; \
	done

clean:
	rm -rf $(B) build-asan build-ubsan build-vg build-fuzz

# the headers each object, test and tool was built from (written by -MMD)
-include $(shell find $(B)/obj $(B)/dep -name '*.d' 2>/dev/null)
