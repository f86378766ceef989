# The Ceres Solver driver (driver.cpp, with ../eigen/protocol.hpp by include path) built once,
# with -O2, into ../build/ceres. Its compiler, flags and Ceres version go into
# ../build/ceres.json (from the binary itself, `--build-info`) for the report. ceres/rotation.h
# (header-only templates; it includes glog for its DCHECKs, hence -lglog) comes from Debian's
# libceres-dev, installed here only when the header is missing. Incremental: nothing is rebuilt
# when nothing changed.

BUILD     := ../build
CERES_H   ?= /usr/include/ceres/rotation.h
PROTOCOL  := ../eigen
CXX       ?= g++
STD       := -std=c++17
WARN      := -Wall -Wextra
FLAGS     := $(STD) -O2
LIBS      := -lglog
SOURCES   := driver.cpp $(PROTOCOL)/protocol.hpp Makefile

.PHONY: all clean
all: $(BUILD)/ceres $(BUILD)/ceres.json

# Debian's packages, installed quietly as root (or through sudo) when missing; apt and dpkg
# take one lock, so builds that run side by side take their turns (../apt-install.sh).
APT_LOCK ?= flock /tmp/lieverify-apt.lock
$(CERES_H):
	@APT_LOCK='$(APT_LOCK)' sh ../apt-install.sh "ceres driver" $@ $(CXX) g++ libceres-dev

$(BUILD):
	mkdir -p $@

$(BUILD)/ceres: $(SOURCES) | $(CERES_H) $(BUILD)
	$(CXX) $(FLAGS) $(WARN) -I$(PROTOCOL) -DLIEVERIFY_NAME='"ceres"' \
	  -DLIEVERIFY_FLAGS='"$(FLAGS)"' -o $@.tmp driver.cpp $(LIBS)
	mv -f $@.tmp $@

$(BUILD)/ceres.json: $(BUILD)/ceres
	$< --build-info > $@.tmp
	mv -f $@.tmp $@

clean:
	rm -f $(BUILD)/ceres $(BUILD)/ceres.json
