# The Eigen driver (driver.cpp, protocol.hpp) built three ways into ../build/:
#   eigen-O2           -O2
#   eigen-O3-fastmath  -O3 -ffast-math
#   eigen-broken       -O2 -DLIEVERIFY_BROKEN (SO(3) Log divides by sin θ: wrong near π)
# Each binary's compiler, flags and Eigen version go into ../build/<name>.json (from the binary
# itself, `--build-info`) for the report. Eigen 3.4 comes from Debian's libeigen3-dev, installed
# here only when its headers are missing. Incremental: nothing is rebuilt when nothing changed.

BUILD     := ../build
EIGEN_INC ?= /usr/include/eigen3
CXX       ?= g++
STD       := -std=c++17
WARN      := -Wall -Wextra
SOURCES   := driver.cpp protocol.hpp Makefile
NAMES     := eigen-O2 eigen-O3-fastmath eigen-broken

FLAGS_eigen-O2          := $(STD) -O2
FLAGS_eigen-O3-fastmath := $(STD) -O3 -ffast-math
FLAGS_eigen-broken      := $(STD) -O2 -DLIEVERIFY_BROKEN

.PHONY: all clean
all: $(foreach n,$(NAMES),$(BUILD)/$(n) $(BUILD)/$(n).json)

# Debian's packages, installed quietly as root (or through sudo) when missing; apt and dpkg
# take one lock, so builds that run side by side take their turns (../apt-install.sh).
APT_LOCK ?= flock /tmp/lieverify-apt.lock
$(EIGEN_INC)/Eigen/Geometry:
	@APT_LOCK='$(APT_LOCK)' sh ../apt-install.sh "eigen driver" $@ $(CXX) g++ libeigen3-dev

$(BUILD):
	mkdir -p $@

$(BUILD)/%: $(SOURCES) | $(EIGEN_INC)/Eigen/Geometry $(BUILD)
	$(CXX) $(FLAGS_$*) $(WARN) -I$(EIGEN_INC) -DLIEVERIFY_NAME='"$*"' \
	  -DLIEVERIFY_FLAGS='"$(FLAGS_$*)"' -o $@.tmp driver.cpp
	mv -f $@.tmp $@

$(BUILD)/%.json: $(BUILD)/%
	$< --build-info > $@.tmp
	mv -f $@.tmp $@

clean:
	rm -f $(foreach n,$(NAMES),$(BUILD)/$(n) $(BUILD)/$(n).json)
