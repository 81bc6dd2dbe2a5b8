# SPDX-License-Identifier: Apache-2.0
# activecal: GNU make.  `make` builds the double library and tools into
# build/, `make REAL=float` into build-float/.  `make test` builds and runs
# the whole suite in both precisions, under ASan and UBSan (the unit tests
# under both GCC's and clang's).

REAL ?= double
ifeq ($(REAL),float)
  B := build-float
  REALDEF := -DACAL_REAL_FLOAT=1
else ifeq ($(REAL),double)
  B := build
  REALDEF :=
else
  $(error REAL must be double or float)
endif

CC ?= cc
CXX ?= c++
# Host limits: fit the shared real data (476 points) and the benchmarks.
HOST_LIMITS ?= -DACAL_MAX_POINTS=1024 -DACAL_MAX_STATIONS=256
WARN := -Wall -Wextra -Werror
CFLAGS ?= -O2 -g
LIB_CFLAGS := -std=c11 $(WARN) -Iinclude $(REALDEF) $(HOST_LIMITS)
TOOL_CFLAGS := $(LIB_CFLAGS) -D_POSIX_C_SOURCE=200809L -Itools
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
EIGEN_INC ?= /usr/include/eigen3

LIB_SRC := $(wildcard lib/*.c)
LIB_OBJ := $(LIB_SRC:lib/%.c=$(B)/obj/%.o)
SAN_OBJ := $(LIB_SRC:lib/%.c=$(B)/san/obj/%.o)
# C_TOOLS, BENCH_TOOLS, DAEMONS, TOOL_HELPERS, UNIT_TESTS, FUZZ_TARGETS
include tests/lists.mk
TOOLS := $(C_TOOLS) $(BENCH_TOOLS)
ifeq ($(REAL),double)
  TOOLS += acal-bench acal-collect acal-opencv
endif
TOOL_COMMON := $(TOOL_HELPERS:%=tools/%.c)
TOOL_HDR := $(TOOL_HELPERS:%=tools/%.h)
TOOL_LIB := $(B)/libacaltools.a
SAN_TOOL_LIB := $(B)/san/libacaltools.a
HDR := $(wildcard include/acal/*.h) $(wildcard lib/*.h)

.PHONY: check check-build deb vmtest all lib tools test test-build demo bench deps clean fuzz fuzz-smoke fuzz-build lint valgrind cross firmware-test paper install install-one uninstall shared
all: lib tools
lib: $(B)/libactivecal.a
tools: $(TOOLS:%=$(B)/bin/%) $(DAEMONS:%=$(B)/bin/%)

$(B)/obj/%.o: lib/%.c $(HDR)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(LIB_CFLAGS) -c $< -o $@
$(B)/libactivecal.a: $(LIB_OBJ)
	rm -f $@ && ar rcs $@ $^
# acal-bench runs the double and the float library in one process: the float
# objects and their glue are linked into one relocatable object whose symbols
# get an f_ prefix (all but the glue's entry point).
$(B)/obj/bench-float.o: $(LIB_SRC) $(HDR) tools/bench_float.c tools/bench_float.h
	@rm -rf $(B)/obj/float && mkdir -p $(B)/obj/float
	for f in $(LIB_SRC) tools/bench_float.c; do \
	  $(CC) $(CFLAGS) -std=c11 $(WARN) -Iinclude -Itools -D_POSIX_C_SOURCE=200809L -DACAL_REAL_FLOAT=1 $(HOST_LIMITS) \
	    -c $$f -o $(B)/obj/float/$$(basename $$f .c).o || exit 1; done
	rm -f $(B)/obj/float/all.o && ld -r -o $(B)/obj/float-all.o $(B)/obj/float/*.o && mv $(B)/obj/float-all.o $(B)/obj/float/all.o
	nm -g --defined-only $(B)/obj/float/all.o | awk '$$3 != "bench_float_refine" {print $$3, "f_" $$3}' > $(B)/obj/float/rename.map
	objcopy --redefine-syms=$(B)/obj/float/rename.map $(B)/obj/float/all.o $@
$(B)/bin/acal-bench: tools/acal-bench.cpp tools/bench_float.h $(TOOL_COMMON) $(TOOL_HDR) $(B)/libactivecal.a $(B)/obj/bench-float.o
	@mkdir -p $(dir $@)
	@test -f $(EIGEN_INC)/Eigen/Dense || { echo "acal-bench needs Eigen: $(EIGEN_INC)/Eigen/Dense not found (make deps)"; exit 1; }
	@test -f /usr/include/ceres/ceres.h || { echo "acal-bench needs Ceres: libceres-dev (make deps)"; exit 1; }
	$(CC) $(CFLAGS) $(TOOL_CFLAGS) -c tools/sim.c -o $(B)/obj/tools-sim.o
	$(CXX) -std=c++17 -O2 -g -Wall -Wextra -Iinclude -Itools -isystem $(EIGEN_INC) $(REALDEF) $(HOST_LIMITS) -DNDEBUG \
	  $< $(B)/obj/tools-sim.o $(B)/obj/bench-float.o $(B)/libactivecal.a -lceres -lglog -lm -o $@
# acal-collect: images and pose files to sessions; OpenCV 4 (with aruco) and
# the AprilTag library, host only.
OPENCV_LIBS := -lopencv_aruco -lopencv_calib3d -lopencv_features2d -lopencv_flann -lopencv_imgcodecs -lopencv_imgproc -lopencv_core
$(B)/bin/acal-collect: tools/acal-collect.cpp tools/poses.h $(TOOL_LIB) $(B)/libactivecal.a
	@mkdir -p $(dir $@)
	@test -f /usr/include/opencv4/opencv2/aruco.hpp || { echo "$@ needs OpenCV 4 with aruco: libopencv-dev, libopencv-contrib-dev (make deps)"; exit 1; }
	@test -f /usr/include/apriltag/apriltag.h || { echo "$@ needs the AprilTag library: libapriltag-dev (make deps)"; exit 1; }
	$(CXX) -std=c++17 $(CFLAGS) $(WARN) -Iinclude -Itools -isystem /usr/include/opencv4 $(REALDEF) $(HOST_LIMITS) \
	  $< $(TOOL_LIB) $(B)/libactivecal.a $(OPENCV_LIBS) -lapriltag -lm -o $@
# acal-opencv: OpenCV's target-based calibration in activecal's protocol
$(B)/bin/acal-opencv: tools/acal-opencv.cpp $(TOOL_HDR) $(TOOL_LIB) $(B)/libactivecal.a
	@mkdir -p $(dir $@)
	@test -f /usr/include/opencv4/opencv2/calib3d.hpp || { echo "$@ needs OpenCV 4: libopencv-dev (make deps)"; exit 1; }
	$(CXX) -std=c++17 $(CFLAGS) $(WARN) -Iinclude -Itools -isystem /usr/include/opencv4 $(REALDEF) $(HOST_LIMITS) \
	  $< $(TOOL_LIB) $(B)/libactivecal.a -lopencv_calib3d -lopencv_core -lm -o $@
# ---- the Linux port layer and the programs that use it (libgpiod 1.6) ----
PORT_SRC := $(wildcard port/linux/*.c)
PORT_HDR := port/linux/acal_linux.h
# GenICam cameras through Aravis 0.8 (port/linux/aravis.c); its GLib headers
# as system headers, out of -Werror's reach
ARAVIS_CFLAGS := -DACAL_HAVE_ARAVIS $(patsubst -I%,-isystem %,$(shell pkg-config --cflags aravis-0.8 2>/dev/null))
ARAVIS_LIBS := $(shell pkg-config --libs aravis-0.8 2>/dev/null)
ARAVIS_NEEDED = @test -n "$(ARAVIS_LIBS)" || { echo "$@ needs Aravis: pkg-config aravis-0.8 failed (Debian: libaravis-dev libusb-1.0-0-dev; make deps)"; exit 1; }
$(DAEMONS:%=$(B)/bin/%): $(B)/bin/%: tools/%.c $(PORT_SRC) $(PORT_HDR) $(TOOL_HDR) $(TOOL_LIB) $(B)/libactivecal.a
	@mkdir -p $(dir $@)
	@test -f /usr/include/gpiod.h || { echo "$@ needs libgpiod: /usr/include/gpiod.h not found (Debian: libgpiod-dev; make deps)"; exit 1; }
	$(ARAVIS_NEEDED)
	$(CC) $(CFLAGS) $(TOOL_CFLAGS) -D_DEFAULT_SOURCE -Iport/linux $(ARAVIS_CFLAGS) $< $(PORT_SRC) $(TOOL_LIB) $(B)/libactivecal.a -lgpiod $(ARAVIS_LIBS) -lm -o $@
# the backend against Aravis' simulated camera (tests/test_aravis.sh runs it)
$(B)/san/test/test_aravis: tests/test_aravis.c tests/check.c tests/check.h port/linux/aravis.c $(PORT_HDR) $(TOOL_HDR) $(SAN_TOOL_LIB) $(B)/san/libactivecal.a
	@mkdir -p $(dir $@)
	$(ARAVIS_NEEDED)
	$(CC) -O1 -g $(SAN) $(TOOL_CFLAGS) -D_DEFAULT_SOURCE -Itests -Iport/linux $(ARAVIS_CFLAGS) $< tests/check.c port/linux/aravis.c \
	  $(SAN_TOOL_LIB) $(B)/san/libactivecal.a $(ARAVIS_LIBS) -lm -o $@
ACAL_DATA ?= $(CURDIR)/../shared/data
REPORT_PY := -DACAL_REPORT_PY='"$(CURDIR)/tools/report.py"'
# acal-render draws AprilTags from the AprilTag library's family tables
ifneq ($(wildcard /usr/include/apriltag/apriltag.h),)
$(B)/bin/acal-render $(B)/san/bin/acal-render: TOOL_EXTRA = -DACAL_RENDER_APRILTAG
$(B)/bin/acal-render $(B)/san/bin/acal-render: TOOL_LIBS = -lapriltag
endif
$(B)/bin/%: tools/%.c $(TOOL_HDR) $(TOOL_LIB) $(B)/libactivecal.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(TOOL_CFLAGS) $(TOOL_EXTRA) $(REPORT_PY) $< $(TOOL_LIB) $(B)/libactivecal.a $(TOOL_LIBS) -lm -o $@
# ---- the tools' helpers, compiled once into an archive (and a sanitized one) ----
$(B)/obj/tools/%.o: tools/%.c $(TOOL_HDR) $(HDR)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(TOOL_CFLAGS) -c $< -o $@
$(B)/san/obj/tools/%.o: tools/%.c $(TOOL_HDR) $(HDR)
	@mkdir -p $(dir $@)
	$(CC) -O1 -g $(SAN) $(TOOL_CFLAGS) -c $< -o $@
$(TOOL_LIB): $(TOOL_HELPERS:%=$(B)/obj/tools/%.o)
$(SAN_TOOL_LIB): $(TOOL_HELPERS:%=$(B)/san/obj/tools/%.o)
$(TOOL_LIB) $(SAN_TOOL_LIB):
	rm -f $@ && ar rcs $@ $^

# ---- sanitized test build ----
$(B)/san/obj/%.o: lib/%.c $(HDR)
	@mkdir -p $(dir $@)
	$(CC) -O1 -g $(SAN) $(LIB_CFLAGS) -c $< -o $@
$(B)/san/libactivecal.a: $(SAN_OBJ)
	rm -f $@ && ar rcs $@ $^
$(B)/san/bin/%: tools/%.c $(TOOL_HDR) $(SAN_TOOL_LIB) $(B)/san/libactivecal.a
	@mkdir -p $(dir $@)
	$(CC) -O1 -g $(SAN) $(TOOL_CFLAGS) $(TOOL_EXTRA) $(REPORT_PY) $< $(SAN_TOOL_LIB) $(B)/san/libactivecal.a $(TOOL_LIBS) -lm -o $@
$(B)/san/test/%: tests/%.c tests/check.c tests/check.h $(TOOL_HDR) $(SAN_TOOL_LIB) $(B)/san/libactivecal.a
	@mkdir -p $(dir $@)
	$(CC) -O1 -g $(SAN) $(TOOL_CFLAGS) -Itests $< tests/check.c $(SAN_TOOL_LIB) $(B)/san/libactivecal.a -lm -o $@
# not sanitized: ASan brings its own allocator
$(B)/test/test_noalloc: tests/test_noalloc.c tests/check.c tests/check.h $(TOOL_HDR) $(TOOL_LIB) $(B)/libactivecal.a
	@mkdir -p $(dir $@)
	$(CC) -O1 -g $(TOOL_CFLAGS) -Itests $< tests/check.c $(TOOL_LIB) $(B)/libactivecal.a -lm -o $@
$(B)/san/test/test_eigen: tests/test_eigen.cpp tests/check.c tests/check.h $(TOOL_HDR) $(SAN_TOOL_LIB) $(B)/san/libactivecal.a
	@mkdir -p $(dir $@)
	@test -f $(EIGEN_INC)/Eigen/Dense || { echo "FAIL eigen: $(EIGEN_INC)/Eigen/Dense not found (Debian: libeigen3-dev; make deps installs it)"; exit 1; }
	$(CC) -O1 -g $(SAN) $(TOOL_CFLAGS) -c tests/check.c -o $(B)/san/test/check.o
	$(CXX) -std=c++17 -O1 -g $(SAN) $(WARN) -Wno-deprecated-copy -Iinclude -Itools -Itests -isystem $(EIGEN_INC) $(REALDEF) $(HOST_LIMITS) \
	  $< $(B)/san/test/check.o $(SAN_TOOL_LIB) $(B)/san/libactivecal.a -lm -o $@

# The unit tests once more under clang's sanitizers: its UBSan also checks
# float-to-int conversions (float-cast-overflow), which GCC's -fsanitize=undefined leaves out.
CLANG ?= clang
CLANG_SAN := $(SAN) -fsanitize=float-cast-overflow
CLANG_SAN_OBJ := $(LIB_SRC:lib/%.c=$(B)/san-clang/obj/%.o)
$(B)/san-clang/obj/%.o: lib/%.c $(HDR)
	@mkdir -p $(dir $@)
	$(CLANG) -O1 -g $(CLANG_SAN) $(LIB_CFLAGS) -c $< -o $@
$(B)/san-clang/libactivecal.a: $(CLANG_SAN_OBJ)
	rm -f $@ && ar rcs $@ $^
$(B)/san-clang/obj/tools/%.o: tools/%.c $(TOOL_HDR) $(HDR)
	@mkdir -p $(dir $@)
	$(CLANG) -O1 -g $(CLANG_SAN) $(TOOL_CFLAGS) -c $< -o $@
$(B)/san-clang/libacaltools.a: $(TOOL_HELPERS:%=$(B)/san-clang/obj/tools/%.o)
	rm -f $@ && ar rcs $@ $^
$(B)/san-clang/test/%: tests/%.c tests/check.c tests/check.h $(TOOL_HDR) $(B)/san-clang/libacaltools.a $(B)/san-clang/libactivecal.a
	@mkdir -p $(dir $@)
	$(CLANG) -O1 -g $(CLANG_SAN) $(TOOL_CFLAGS) -Itests $< tests/check.c $(B)/san-clang/libacaltools.a $(B)/san-clang/libactivecal.a -lm -o $@

TEST_BINS := $(UNIT_TESTS:%=$(B)/san/test/%) $(UNIT_TESTS:%=$(B)/san-clang/test/%) $(C_TOOLS:%=$(B)/san/bin/%) $(B)/test/test_noalloc
ifeq ($(REAL),double)
  TEST_BINS += $(B)/san/test/test_eigen $(B)/san/test/test_aravis
endif

# Build the test binaries of one precision (used by `make test`).
test-build: $(TEST_BINS) lib tools

# the test builds use every core (JOBS=-j1 for one); for CI's minutes
JOBS ?= -j$(shell nproc 2>/dev/null || echo 1)

# The edit-compile-test loop: unit tests of both precisions, sanitized; no
# apt, no VM, no fuzzing or shell suites.
CHECK_BINS = $(UNIT_TESTS:%=$(B)/san/test/%) $(B)/test/test_noalloc
ifeq ($(REAL),double)
  CHECK_BINS += $(B)/san/test/test_eigen
endif
check-build: $(CHECK_BINS)
check:
	$(MAKE) $(JOBS) REAL=double check-build
	$(MAKE) $(JOBS) REAL=float check-build
	sh tests/run.sh check

test: deps
	$(MAKE) $(JOBS) REAL=double test-build fuzz-build
	$(MAKE) $(JOBS) REAL=float test-build fuzz-build
	sh tests/run.sh

# ---- fuzzing (libFuzzer; clang) ----
FUZZ_LIMITS := -DACAL_MAX_POINTS=16 -DACAL_MAX_STATIONS=64
FUZZ_SECONDS ?= 300
fuzz-build: $(FUZZ_TARGETS:%=$(B)/fuzz/fuzz_%)
# every target links the tool helpers (libacaltools.a's sources), which need POSIX
$(B)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c $(wildcard tests/fuzz/*.h) $(LIB_SRC) $(HDR) $(TOOL_COMMON) $(TOOL_HDR)
	@mkdir -p $(dir $@)
	$(CLANG) -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -std=c11 $(WARN) -D_POSIX_C_SOURCE=200809L \
	  -Iinclude -Itools $(REALDEF) $(FUZZ_LIMITS) $< $(LIB_SRC) $(TOOL_COMMON) -lm -o $@
# make fuzz [FUZZ_SECONDS=N]: each target, both precisions, N seconds each
fuzz: deps
	$(MAKE) REAL=double fuzz-build
	$(MAKE) REAL=float fuzz-build
	for b in build build-float; do for t in $(FUZZ_TARGETS); do \
	  sh tests/fuzz/run.sh $$b/fuzz/fuzz_$$t $$t $(FUZZ_SECONDS) || exit 1; done; done
fuzz-smoke:
	$(MAKE) FUZZ_SECONDS=10 fuzz

# ---- the paper's experiments as a report: docs/results.md and docs/img/ ----
PAPER_RUNS ?= 1000
paper: deps
	$(MAKE) REAL=double tools
	sh tools/paper.sh $(PAPER_RUNS) docs

# ---- firmware: Cortex-M cross build and the calibration on an emulated MCU ----
cross: deps
	sh port/mps2/cross.sh build-cross
firmware-test: deps
	$(MAKE) REAL=double tools
	sh port/mps2/cross.sh build-cross > /dev/null
	sh port/mps2/firmware-test.sh build-cross

# ---- static analysis ----
LINT_SRC := $(wildcard lib/*.c port/linux/*.c)
lint: deps
	for real in "" "-DACAL_REAL_FLOAT=1"; do \
	  cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability --std=c11 \
	    --suppress=missingIncludeSystem --inline-suppr -Iinclude -Ilib -D_DEFAULT_SOURCE $(HOST_LIMITS) $$real $(LINT_SRC) || exit 1; done
	clang-tidy --quiet $(LINT_SRC) -- -std=c11 -Iinclude -Ilib -D_DEFAULT_SOURCE $(HOST_LIMITS)
	clang-tidy --quiet $(LINT_SRC) -- -std=c11 -Iinclude -Ilib -D_DEFAULT_SOURCE $(HOST_LIMITS) -DACAL_REAL_FLOAT=1
	@echo "lint: clean"

# ---- valgrind memcheck on the tools ----
valgrind: tools
	sh tests/test_valgrind.sh $(B)/bin

# ---- the port layer and acald against real drivers in a qemu guest ----
vmtest: deps
	$(MAKE) REAL=double tools
	sh tests/vm/run.sh

deps:
	@sh tests/deps.sh

demo: deps
	$(MAKE) REAL=double tools
	sh tools/demo.sh build/bin

bench: deps
	$(MAKE) REAL=double tools
	build/bin/acal-bench --json build/bench.json
	build/bin/acal-bench-track
	build/bin/acal-collect --speed --features charuco:5x7:DICT_6X6_250 --mount eye-to-hand --poses $(ACAL_DATA)/ic-charuco \
	  --pose-format ic-yaml --units m -o /dev/null 2>&1 | grep images/s
	sh tools/bench_collect.sh build/bin build/bench-collect
	sh tools/bench_targets.sh build/bin $(ACAL_DATA)

# ---- install: static and shared library of both precisions, headers,
# pkg-config files (activecal, activecal-float), the tools ----
PREFIX ?= /usr/local
DESTDIR ?=
SOVERSION := 0
SOVER_FULL := 0.1.0
ifeq ($(REAL),float)
  LIBNAME := activecal-float
else
  LIBNAME := activecal
endif
PIC_OBJ := $(LIB_SRC:lib/%.c=$(B)/pic/%.o)
$(B)/pic/%.o: lib/%.c $(HDR)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -fPIC $(LIB_CFLAGS) -c $< -o $@
$(B)/lib$(LIBNAME).so.$(SOVER_FULL): $(PIC_OBJ)
	$(CC) -shared -Wl,-soname,lib$(LIBNAME).so.$(SOVERSION) $^ -lm -o $@
shared: $(B)/lib$(LIBNAME).so.$(SOVER_FULL)
# Cflags: the scalar type and every limit of acal/config.h (each #ifndef there)
# with the value the library was built with, defaults included, so that a
# program built with them passes the ACAL_ABI checks.
$(B)/$(LIBNAME).pc: Makefile include/acal/config.h
	@mkdir -p $(dir $@)
	lims=$$(for n in $$(sed -n 's/^#ifndef \(ACAL_[A-Z_]*\)$$/\1/p' include/acal/config.h | grep -vx ACAL_CONFIG_H); do \
	  v=$$(printf '#include "acal/config.h"\n%s\n' $$n | $(CC) -E -P $(LIB_CFLAGS) -x c - | tail -n 1) && \
	  printf ' -D%s=%s' $$n $$(($$v)) || exit 1; done) && \
	printf 'prefix=%s\nlibdir=$${prefix}/lib\nincludedir=$${prefix}/include\n\nName: %s\nDescription: Active self-calibration of robot hand cameras and hand-eye transforms (%s)\nVersion: %s\nLibs: -L$${libdir} -l%s -lm\nCflags: -I$${includedir}%s%s\n' \
	  '$(PREFIX)' '$(LIBNAME)' '$(REAL)' '$(SOVER_FULL)' '$(LIBNAME)' '$(if $(REALDEF), $(REALDEF))' "$$lims" > $@
install-one: lib tools shared $(B)/$(LIBNAME).pc
	install -d $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/acal $(DESTDIR)$(PREFIX)/bin
	install -m 644 $(B)/libactivecal.a $(DESTDIR)$(PREFIX)/lib/lib$(LIBNAME).a
	install -m 755 $(B)/lib$(LIBNAME).so.$(SOVER_FULL) $(DESTDIR)$(PREFIX)/lib/
	ln -sf lib$(LIBNAME).so.$(SOVER_FULL) $(DESTDIR)$(PREFIX)/lib/lib$(LIBNAME).so.$(SOVERSION)
	ln -sf lib$(LIBNAME).so.$(SOVERSION) $(DESTDIR)$(PREFIX)/lib/lib$(LIBNAME).so
	install -m 644 include/acal/*.h $(DESTDIR)$(PREFIX)/include/acal/
	install -m 644 $(B)/$(LIBNAME).pc $(DESTDIR)$(PREFIX)/lib/pkgconfig/
	if [ "$(REAL)" = double ]; then install -m 755 $(TOOLS:%=$(B)/bin/%) $(DAEMONS:%=$(B)/bin/%) $(DESTDIR)$(PREFIX)/bin/; \
	  install -d $(DESTDIR)$(PREFIX)/share/activecal $(DESTDIR)$(PREFIX)/share/doc/activecal $(DESTDIR)$(PREFIX)/lib/systemd/system && \
	  install -m 644 tools/report.py tools/activecal.dbc $(DESTDIR)$(PREFIX)/share/activecal/ && \
	  install -m 644 docs/can-protocol.md $(DESTDIR)$(PREFIX)/share/doc/activecal/ && \
	  sed 's|/usr/local|$(PREFIX)|g' tools/systemd/acald.service > $(DESTDIR)$(PREFIX)/lib/systemd/system/acald.service; fi
install: deps
	$(MAKE) REAL=double install-one
	$(MAKE) REAL=float install-one
# make deb: a Debian package of the install (PREFIX=/usr) in build/
deb: deps
	sh tools/deb.sh build
uninstall:
	for n in activecal activecal-float; do \
	  rm -f $(DESTDIR)$(PREFIX)/lib/lib$$n.a $(DESTDIR)$(PREFIX)/lib/lib$$n.so $(DESTDIR)$(PREFIX)/lib/lib$$n.so.$(SOVERSION) \
	    $(DESTDIR)$(PREFIX)/lib/lib$$n.so.$(SOVER_FULL) $(DESTDIR)$(PREFIX)/lib/pkgconfig/$$n.pc; done
	rm -rf $(DESTDIR)$(PREFIX)/include/acal $(DESTDIR)$(PREFIX)/share/activecal $(DESTDIR)$(PREFIX)/share/doc/activecal
	rm -f $(DESTDIR)$(PREFIX)/lib/systemd/system/acald.service
	rm -f $(addprefix $(DESTDIR)$(PREFIX)/bin/,$(TOOLS) acal-bench $(DAEMONS))

clean:
	rm -rf build build-float build-cross
