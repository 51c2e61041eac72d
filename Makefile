# caustab -- see README.md. Targets: all (default), demo, test, bench, clean.
CC      ?= cc
CFLAGS  ?= -O3 -march=native
CFLAGS  += -std=c11 -Wall -Wextra -Wno-unused-function -D_DEFAULT_SOURCE -I/usr/include/OpenEXR
CXX     ?= g++
CXXFLAGS ?= -O2
CXXFLAGS += -std=c++17 -Wall -Wextra
LDLIBS   = -lopenvdb -ltbb -lImath-3_1 -lOpenEXRCore-3_1 -lz -lfftw3f -lfftw3 -lpng -lm -lpthread -lstdc++
PYTHON  ?= /usr/bin/python3
B        = build

LIB_SRC  = $(filter-out src/main.c src/cli_%.c,$(wildcard src/*.c))
LIB_OBJ  = $(LIB_SRC:src/%.c=$(B)/obj/%.o) $(B)/obj/vdb_shim.o
CLI_SRC  = src/main.c $(wildcard src/cli_*.c)
CLI_OBJ  = $(CLI_SRC:src/%.c=$(B)/obj/%.o)
TEST_SRC = $(wildcard tests/test_*.c)
TEST_BIN = $(TEST_SRC:tests/%.c=$(B)/tests/%)

.PHONY: all demo test bench render clean setup

all: $(B)/caustab $(TEST_BIN) $(B)/bench_slice $(B)/bench_error

$(B)/obj/%.o: src/%.c $(wildcard src/*.h) | $(B)/obj
	$(CC) $(CFLAGS) -c $< -o $@

# the one C++ unit (OpenVDB headers take ~20 s to compile: keep it alone)
$(B)/obj/vdb_shim.o: src/vdb_shim.cc src/vdb_shim.h | $(B)/obj
	$(CXX) $(CXXFLAGS) -c $< -o $@

$(B)/libcaustab.a: $(LIB_OBJ)
	ar rcs $@ $^

$(B)/caustab: $(CLI_OBJ) $(B)/libcaustab.a
	$(CC) $(CFLAGS) $(CLI_OBJ) $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/tests/%: tests/%.c tests/check.h $(B)/libcaustab.a | $(B)/tests
	$(CC) $(CFLAGS) -Isrc $< $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/bench_slice: scripts/bench_slice.c $(B)/libcaustab.a
	$(CC) $(CFLAGS) -Isrc $< $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/bench_error: scripts/bench_error.c $(B)/libcaustab.a
	$(CC) $(CFLAGS) -Isrc -Itests $< $(B)/libcaustab.a $(LDLIBS) -o $@

$(B)/obj $(B)/tests:
	mkdir -p $@

setup:
	bash scripts/setup.sh

# The two commands of README.md.
demo: setup all
	bash scripts/demo.sh

test: setup all
	bash tests/run.sh

bench: setup all
	bash scripts/bench.sh

# POV-Ray renders of scenes/ into out/render (FULL=1, ANIM=1: see the script)
render: setup all
	bash scripts/render.sh

clean:
	rm -rf $(B)
