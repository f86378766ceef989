# The Sophus and manif drivers, built with -O2 into ../build/ (the two binaries in parallel
# under make -j):
#   sophus-cpp  sophus.cpp: Sophus 1.24.6 (C++, header-only)
#   manif       manif.cpp:  manif 0.0.5+de52f8b (header-only)
# Both speak the worker protocol through ../eigen/protocol.hpp (included, not copied) and need
# Eigen 3.3+ (Debian's libeigen3-dev, installed here only when its headers are missing).
#
# No package registry here serves either library, and GitHub cannot be reached, so the headers
# are found, in this order: SOPHUS_DIR / MANIF_DIR (environment or make variable: the folder
# holding sophus/, the folder holding include/ and external/tl/), then the pinned copies in
# ../shared/vendor/ beside the repository (for a git worktree, also beside its main checkout).
# When neither is there the target is skipped, not failed: ../build/<name>.skip says why, and
# the tests and the report say it too. Each binary's compiler, flags and versions go into
# ../build/<name>.json (from the binary itself, `--build-info`). Incremental.

BUILD     ?= ../build
ROOT      := $(abspath ../../..)
EIGEN_INC ?= /usr/include/eigen3
CXX       ?= g++
STD       := -std=c++17
FLAGS     := $(STD) -O2
WARN      := -Wall -Wextra -Wno-array-bounds  # g++ 12 false positives inside Eigen (packet loads)
PROTOCOL  := ../eigen/protocol.hpp

# ../shared/vendor beside the repository, and beside the main checkout of a worktree.
COMMON    := $(shell git -C $(ROOT) rev-parse --path-format=absolute --git-common-dir 2>/dev/null)
OWN_VENDOR := $(abspath $(ROOT)/../shared/vendor)
VENDORS   := $(OWN_VENDOR) $(filter-out $(OWN_VENDOR),$(if $(COMMON),$(abspath $(COMMON)/../../shared/vendor)))
find       = $(patsubst %/$(2),%,$(firstword $(wildcard $(addsuffix /$(1)/$(2),$(VENDORS)))))

SOPHUS_DIR ?= $(call find,sophus-1.24.6,sophus/so3.hpp)
MANIF_DIR  ?= $(call find,manif-0.0.5+de52f8b,include/manif/SO3.h)
SOPHUS_VERSION := $(or $(strip $(shell cat $(SOPHUS_DIR)/SOPHUS_VERSION 2>/dev/null)),unknown)
# manif's version: its tag and the pinned commit (the vendor folder's name), else the folder's.
MANIF_VERSION := $(or $(patsubst manif-%,%,$(filter manif-%,$(notdir $(abspath $(MANIF_DIR))))),unknown)
NOT_HERE  := cannot be cloned either (GitHub is not reachable from here)

.PHONY: all clean
.SUFFIXES:
%: %.cpp  # no built-in rule: `make manif` means the driver, not a compile of manif.cpp here
all: sophus-cpp manif

# Debian's packages, installed quietly as root (or through sudo) when missing; apt and dpkg
# take one lock, so builds that run side by side take their turns (../apt-install.sh).
APT_LOCK ?= flock /tmp/lieverify-apt.lock
$(EIGEN_INC)/Eigen/Geometry:
	@APT_LOCK='$(APT_LOCK)' sh ../apt-install.sh "sophus/manif drivers" $@ $(CXX) g++ libeigen3-dev

$(BUILD):
	mkdir -p $@

# ---------------------------------------------------------------------------------------------
ifneq ($(wildcard $(SOPHUS_DIR)/sophus/so3.hpp),)
sophus-cpp: $(BUILD)/sophus-cpp $(BUILD)/sophus-cpp.json
$(BUILD)/sophus-cpp: sophus.cpp $(PROTOCOL) Makefile | $(EIGEN_INC)/Eigen/Geometry $(BUILD)
	$(CXX) $(FLAGS) $(WARN) -I../eigen -isystem $(SOPHUS_DIR) -isystem $(EIGEN_INC) \
	  -DLIEVERIFY_FLAGS='"$(FLAGS)"' -DLIEVERIFY_SOPHUS_VERSION='"$(SOPHUS_VERSION)"' \
	  -o $@.tmp sophus.cpp
	mv -f $@.tmp $@
	rm -f $(BUILD)/sophus-cpp.skip
else
sophus-cpp: | $(BUILD)
	@echo "Sophus 1.24.6's headers not found: SOPHUS_DIR is not set (or holds no sophus/so3.hpp) and no sophus-1.24.6 is in $(or $(VENDORS),../shared/vendor); no package registry here serves Sophus and it $(NOT_HERE)" > $(BUILD)/sophus-cpp.skip
	@echo "sophus-cpp skipped: $$(cat $(BUILD)/sophus-cpp.skip)"
endif

ifneq ($(wildcard $(MANIF_DIR)/include/manif/SO3.h),)
manif: $(BUILD)/manif $(BUILD)/manif.json
$(BUILD)/manif: manif.cpp $(PROTOCOL) Makefile | $(EIGEN_INC)/Eigen/Geometry $(BUILD)
	$(CXX) $(FLAGS) $(WARN) -I../eigen -isystem $(MANIF_DIR)/include \
	  -isystem $(MANIF_DIR)/external/tl -isystem $(EIGEN_INC) -DLIEVERIFY_FLAGS='"$(FLAGS)"' \
	  -DLIEVERIFY_MANIF_VERSION='"$(MANIF_VERSION)"' -o $@.tmp manif.cpp
	mv -f $@.tmp $@
	rm -f $(BUILD)/manif.skip
else
manif: | $(BUILD)
	@echo "manif's headers not found: MANIF_DIR is not set (or holds no include/manif/SO3.h) and no manif-0.0.5+de52f8b is in $(or $(VENDORS),../shared/vendor); no package registry here serves manif and it $(NOT_HERE)" > $(BUILD)/manif.skip
	@echo "manif skipped: $$(cat $(BUILD)/manif.skip)"
endif

$(BUILD)/%.json: $(BUILD)/%
	$< --build-info > $@.tmp
	mv -f $@.tmp $@

clean:
	rm -f $(foreach n,sophus-cpp manif,$(BUILD)/$(n) $(BUILD)/$(n).json $(BUILD)/$(n).skip)

# `make print-SOPHUS_DIR`: where the headers were found (the snippet tests compile against them).
print-%:
	@echo '$($*)'
