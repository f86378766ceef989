# The Rust drivers (src/protocol.rs, src/bin/*.rs), one binary per crate, into ../build/:
#   sophus-rs  sophus_lie 0.15.0 (f64)
#   nalgebra   nalgebra 0.35.0 (f32 and f64)
#   glam       glam 0.34.4 (f32 and f64)
# `cargo build --release --locked` (the versions pinned in Cargo.lock, fetched from crates.io on
# the first build) into ../build/cargo-target; the binaries are copied to ../build/<name>, and
# each one's rustc, profile and crate versions (baked in by build.rs, printed by the binary's
# `--build-info`) go into ../build/<name>.json for the report.
# Incremental: nothing is rebuilt, and cargo is not even run, when nothing changed.
#
# The toolchain is rustup's (on PATH or in ~/.cargo/bin). Debian's rustc (1.63 in bookworm) is
# too old for nalgebra 0.35 (rust-version 1.89), so there is nothing to apt-get: without cargo
# this prints why and builds nothing, and the Rust drivers' tests skip saying so.

BUILD   := ../build
TARGET  := $(abspath $(BUILD))/cargo-target
CARGO   ?= $(or $(shell command -v cargo 2>/dev/null),$(wildcard $(HOME)/.cargo/bin/cargo))
SOURCES := Cargo.toml Cargo.lock Makefile build.rs $(wildcard src/*.rs src/bin/*.rs)
NAMES   := sophus-rs nalgebra glam
OUTPUTS := $(foreach n,$(NAMES),$(BUILD)/$(n) $(BUILD)/$(n).json)

.PHONY: all clean test
ifeq ($(CARGO),)
all:
	@echo "rust drivers: cargo not found (on PATH or in ~/.cargo/bin); not built." \
	  "Install Rust >= 1.89 with rustup; Debian's rustc is too old for nalgebra 0.35."
else
all: $(OUTPUTS)

$(OUTPUTS) &: $(SOURCES)
	@mkdir -p $(BUILD)
	CARGO_TARGET_DIR=$(TARGET) $(CARGO) build --release --locked --quiet
	@for n in $(NAMES); do \
	  cp -f $(TARGET)/release/lieverify-$$n $(BUILD)/$$n.tmp && mv -f $(BUILD)/$$n.tmp $(BUILD)/$$n && \
	  $(BUILD)/$$n --build-info > $(BUILD)/$$n.json.tmp && mv -f $(BUILD)/$$n.json.tmp $(BUILD)/$$n.json \
	  || exit 1; \
	done

# The protocol module's own unit tests (JSON and frames).
test:
	CARGO_TARGET_DIR=$(TARGET) $(CARGO) test --release --locked --quiet --lib
endif

clean:
	rm -f $(OUTPUTS)
	rm -rf $(TARGET)
