# skein build. Targets: all (default: build/libskein.a, build/skein), test, bench, demo,
# figures (docs/img from docs/data), install, clean. Knobs: PRESET=tiny|small|fine|oocyte|large  PORT=posix|null|mpi  LA=openblas|ref
# B=<build dir> (default build; helpers may use their own)  CC, CFLAGS, LDFLAGS, PREFIX.
# Cross builds: CC=<triplet>-gcc (e.g. arm-none-eabi-gcc, aarch64-linux-gnu-gcc) makes ar, nm
# and pkg-config the triplet's too (override with AR=, NM=, PKG_CONFIG=); tools/deps_cross.sh
# installs the toolchains.
PRESET ?= oocyte
PORT   ?= posix
LA     ?= openblas
# (PORT=mpi builds into build/mpi by default, so its build/.../skein and libskein.a never
# replace the posix ones in build/)
B      ?= $(if $(filter mpi,$(PORT)),build/mpi,build)
PREFIX ?= /usr/local
TEST_PRESET ?= small

OPT  ?= -O3 -march=native -fno-math-errno
WARN := -std=c99 -pedantic -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
        -Wcast-qual -Wpointer-arith -Wvla -Werror
# No FMA contraction: a fused a*b+c rounds once where the source rounds twice, and whether a
# compiler fuses depends on the ISA (none without FMA, x86-64 baseline) and the compiler (gcc
# and clang fuse different pairs), so contraction would make the bits depend on the build.
# With it off and no -ffast-math, every operation and its order is fixed by the source
# (part of the determinism contract, docs/architecture.md). -fopenmp-simd only lets the lane
# loops of core/base/lanes.h vectorise; it enables no reassociation.
FPFLAGS := -ffp-contract=off -fopenmp-simd

ifeq ($(filter $(PRESET),tiny small fine oocyte large),)
$(error PRESET must be tiny, small, fine, oocyte or large (got '$(PRESET)'))
endif
ifeq ($(filter $(PORT),posix null mpi),)
$(error PORT must be posix, null or mpi (got '$(PORT)'))
endif
# PORT=mpi: the posix pool plus MPI ranks (port/mpi); Open MPI's mpicc wraps the compiler.
ifeq ($(PORT),mpi)
ifeq ($(origin CC),default)
CC := mpicc
endif
endif
THREADED := $(filter posix mpi,$(PORT))
ifeq ($(filter $(LA),openblas ref),)
$(error LA must be openblas or ref (got '$(LA)'))
endif

# Cross tools from CC's triplet prefix ("" for a native cc/gcc/clang). The symbol checks must
# read the target's objects with the target's nm; the multi-arch .pc files live per triplet.
CROSS := $(patsubst %gcc,%,$(filter %-gcc,$(notdir $(CC))))
ifneq ($(CROSS),)
ifeq ($(origin AR),default)
AR := $(CROSS)ar
endif
NM ?= $(CROSS)nm
OBJDUMP ?= $(CROSS)objdump
PKG_CONFIG ?= PKG_CONFIG_LIBDIR=/usr/lib/$(CROSS:%-=%)/pkgconfig:/usr/share/pkgconfig pkg-config
endif
NM         ?= nm
OBJDUMP    ?= objdump
PKG_CONFIG ?= pkg-config
export NM OBJDUMP

PRESET_DEF := -DSKEIN_PRESET_$(shell echo $(PRESET) | tr a-z A-Z)
LA_NAME    := $(if $(filter ref,$(LA)),reference,openblas)
DEFS := $(PRESET_DEF) -DSKEIN_PORT_NAME='"$(PORT)"' -DSKEIN_LA_NAME='"$(LA_NAME)"' -DSKEIN_FP_CONTRACT=0
# Include paths narrowed per layer: the kernel (core/, port/) sees only the public headers and
# the port; host code (tools/) and tests see the tools' headers too.
CORE_INC := -Iinclude -Iport
HOST_INC := $(CORE_INC) -Itools -Itools/track

ALL_CFLAGS := $(WARN) $(OPT) $(FPFLAGS) -g $(DEFS) $(CORE_INC) $(CFLAGS)
HOST_CFLAGS := $(WARN) $(OPT) $(FPFLAGS) -g $(DEFS) $(HOST_INC) $(CFLAGS) -D_POSIX_C_SOURCE=200809L

LIBS_LA  := $(if $(filter openblas,$(LA)),-lopenblas,)
LIBS_SYS := $(LIBS_LA) -lm $(if $(THREADED),-lpthread,)
HOST_LIBS := $(LIBS_SYS) $(shell $(PKG_CONFIG) --libs libtiff-4 2>/dev/null || echo -ltiff) -lexpat

O := $(B)/obj/$(PRESET)-$(PORT)-$(LA)

# The simulator kernel: every module folder of core/ but tracking, which is its own library.
CORE_SRC  := $(sort $(filter-out core/track/%,$(wildcard core/*/*.c)))
TRACK_SRC := $(sort $(wildcard core/track/*.c))
PORT_SRC  := $(sort $(wildcard port/$(PORT)/*.c)) port/linalg/la_$(LA).c
TOOLS_SRC := $(filter-out tools/main.c,$(sort $(wildcard tools/*.c tools/*/*.c)))
TEST_SRC  := $(sort $(wildcard tests/test_*.c))
BENCH_SRC := $(sort $(wildcard tests/bench_*.c))

CORE_OBJ  := $(CORE_SRC:%.c=$(O)/%.o)
TRACK_OBJ := $(TRACK_SRC:%.c=$(O)/%.o)
PORT_OBJ  := $(PORT_SRC:%.c=$(O)/%.o)
TOOLS_OBJ := $(TOOLS_SRC:%.c=$(O)/%.o)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(O)/tests/%)
BENCH_BIN := $(BENCH_SRC:tests/%.c=$(O)/tests/%)

LIB      := $(O)/libskein.a
TRACKLIB := $(O)/libskein_track.a
TOOLSLIB := $(O)/libskeintools.a
DRIVER   := $(O)/skein

.PHONY: all lib driver test tests bench demo figures install clean deps sanitize fuzz
.SUFFIXES:
.DELETE_ON_ERROR:

all: $(B)/libskein.a $(B)/libskein_track.a $(B)/skein

$(B)/libskein.a: $(LIB)
	cp $< $@
$(B)/libskein_track.a: $(TRACKLIB)
	cp $< $@
$(B)/skein: $(DRIVER)
	cp $< $@

lib: $(LIB) $(TRACKLIB)
driver: $(DRIVER)

$(O)/core/%.o: core/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -MMD -MP -c $< -o $@
$(O)/port/%.o: port/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(if $(THREADED),-D_POSIX_C_SOURCE=200809L -pthread,) -MMD -MP -c $< -o $@
$(O)/tools/%.o: tools/%.c
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) $(shell $(PKG_CONFIG) --cflags libtiff-4 2>/dev/null) -MMD -MP -c $< -o $@
$(O)/tests/%.o: tests/%.c
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) -Itests -MMD -MP -c $< -o $@

$(LIB): $(CORE_OBJ) $(PORT_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^
	sh tests/check_symbols.sh $@ $(O)/core
	sh tests/check_fused.sh $(O)/core $(O)/port
	@if $(NM) -g --defined-only $@ | grep -q ' skein_track_'; then echo "libskein.a must not define skein_track_ symbols" >&2; exit 1; fi

$(TRACKLIB): $(TRACK_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^
	sh tests/check_symbols.sh $@ $(O)/core/track

$(TOOLSLIB): $(TOOLS_OBJ)
	@rm -f $@
	$(AR) rcs $@ $^

$(DRIVER): $(O)/tools/main.o $(TOOLSLIB) $(TRACKLIB) $(LIB)
	$(CC) $(ALL_CFLAGS) -o $@ $^ $(HOST_LIBS) $(LDFLAGS)

# Test binaries: every allocation inside the process's own objects goes through the wrap
# in tests/skein_test.c, which fails the test unless the test asked for heap explicitly.
WRAP := -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free
$(O)/tests/test_%: $(O)/tests/test_%.o $(O)/tests/skein_test.o $(TOOLSLIB) $(TRACKLIB) $(LIB)
	$(CC) $(ALL_CFLAGS) -o $@ $^ -lcmocka $(HOST_LIBS) $(WRAP) $(LDFLAGS)
$(O)/tests/bench_%: $(O)/tests/bench_%.o $(TOOLSLIB) $(TRACKLIB) $(LIB)
	$(CC) $(ALL_CFLAGS) -o $@ $^ $(HOST_LIBS) $(LDFLAGS)
# tests/mpi_*.c: programs for mpirun, built by tests/cli_mpi.sh with PORT=mpi
$(O)/tests/mpi_%: $(O)/tests/mpi_%.o $(LIB)
	$(CC) $(ALL_CFLAGS) -o $@ $^ $(LIBS_SYS) $(LDFLAGS)

tests: $(TEST_BIN) $(DRIVER)

deps:
	@sh tools/deps.sh

# make test: install missing packages, build the test preset, run every unit test, CLI
# test and check; the last line reads "N passed, N failed".
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
test: deps
	$(MAKE) --no-print-directory -j$(JOBS) all
	$(MAKE) --no-print-directory -j$(JOBS) PRESET=$(TEST_PRESET) tests
	sh tests/run_all.sh $(B)/obj/$(TEST_PRESET)-$(PORT)-$(LA) $(B)

bench: deps
	$(MAKE) --no-print-directory -j$(JOBS) PRESET=$(PRESET) $(BENCH_BIN) $(DRIVER)
	sh tests/run_bench.sh $(O)

demo: deps
	$(MAKE) --no-print-directory -j$(JOBS) all
	sh tools/demo.sh $(B)/skein

# make figures: the SVGs of docs/results.md from the CSVs in docs/data (Python 3 alone; no
# build, no simulation; docs/data/README.md says where each CSV comes from).
figures:
	python3 tools/figures.py --data docs/data -o docs/img

# Bad-input and CLI tests under AddressSanitizer + UndefinedBehaviorSanitizer (part of CI).
SAN := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
sanitize: deps
	$(MAKE) --no-print-directory -j$(JOBS) B=$(B)/asan PRESET=$(TEST_PRESET) OPT="-O1 -march=native -fno-math-errno" \
	    CFLAGS="$(SAN)" LDFLAGS="$(SAN)" tests
	ASAN_OPTIONS=detect_leaks=0 SKEIN_TEST_SANITIZED=1 sh tests/run_all.sh $(B)/asan/obj/$(TEST_PRESET)-$(PORT)-$(LA) $(B)/asan cli_

# libFuzzer (clang) on the config parser and the checkpoint reader; FUZZ_SECONDS each.
FUZZ_SECONDS ?= 300
fuzz: deps
	sh tests/fuzz/run.sh $(FUZZ_SECONDS) $(B)/fuzz

# Python tools installed as commands (skein-render-fibers, ...) next to bin/skein; the
# shared modules (svgplot.py, skein_load.py) go to PREFIX/share/skein/python, which the
# installed scripts find through their own directory or PYTHONPATH.
PY_TOOLS := render_fibers sweep figures skein_load
install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include/skein $(DESTDIR)$(PREFIX)/lib/pkgconfig \
	    $(DESTDIR)$(PREFIX)/share/skein/python $(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/bash-completion/completions
	install -m 755 $(B)/skein $(DESTDIR)$(PREFIX)/bin/skein
	install -m 644 $(B)/libskein.a $(B)/libskein_track.a $(DESTDIR)$(PREFIX)/lib/
	install -m 644 include/*.h port/skein_port.h $(DESTDIR)$(PREFIX)/include/skein/
	install -m 755 tools/*.py docs/examples/carpet_plot.py $(DESTDIR)$(PREFIX)/share/skein/python/
	for t in $(PY_TOOLS) carpet_plot; do n=`echo $$t | sed 's/^skein_//' | tr _ -`; \
	    ln -sf ../share/skein/python/$$t.py $(DESTDIR)$(PREFIX)/bin/skein-$$n; done
	install -m 644 tools/skein.1 $(DESTDIR)$(PREFIX)/share/man/man1/skein.1
	install -m 644 tools/skein.bash $(DESTDIR)$(PREFIX)/share/bash-completion/completions/skein
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|'`sed -n 's/^#define SKEIN_VERSION_STRING "\(.*\)"/\1/p' include/skein_build.h`'|' \
	    -e 's|@LIBS@|$(LIBS_SYS)|' -e 's|@CFLAGS@|$(PRESET_DEF)|' tools/skein.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/skein.pc

clean:
	rm -rf $(B)

-include $(shell find $(B)/obj -name '*.d' 2>/dev/null)
