# The Go driver (main.go, protocol.go) for gonum, into ../build/:
#   gonum   gonum.org/v1/gonum at the version go.mod and go.sum pin (float64)
# `go build -mod=readonly -trimpath`: go.mod and go.sum are never rewritten; the first build
# downloads the module from the Go module proxy (GOPROXY, the go command's default) into the
# module cache and checks it against go.sum. The binary's Go version, gonum version and build
# settings (stamped by the go command, printed by `--build-info`) go into ../build/gonum.json
# for the report. Incremental: nothing is rebuilt, and go is not even run, when nothing changed.
#
# The toolchain is Go >= 1.24 (gonum 0.17's go.mod asks for it) on PATH or in /usr/local/go/bin.
# GOTOOLCHAIN=local: the go command must not fetch another toolchain. Debian's golang-go
# (1.19 in bookworm) is too old, so there is nothing to apt-get: without a Go that is new
# enough this prints why and builds nothing, and the driver's tests skip saying so.

BUILD   := ../build
GO      ?= $(or $(shell command -v go 2>/dev/null),$(wildcard /usr/local/go/bin/go))
SOURCES := go.mod go.sum Makefile $(wildcard *.go)
OUTPUTS := $(BUILD)/gonum $(BUILD)/gonum.json
GOENV   := GOTOOLCHAIN=local GOFLAGS=-mod=readonly CGO_ENABLED=0
# Go's version as a number, 1.24.3 -> 124 (go1.26rc1 -> 126); empty without go.
GOMINOR := $(if $(GO),$(shell $(GO) env GOVERSION 2>/dev/null | sed -n 's/^go1\.\([0-9]*\).*/1\1/p'))
GOOK    := $(if $(GOMINOR),$(shell [ $(GOMINOR) -ge 124 ] && echo yes))

.PHONY: all clean
ifeq ($(GOOK),)
all:
	@echo "go driver: no Go >= 1.24 found (on PATH or in /usr/local/go/bin; found:" \
	  "$(or $(GO),none) $(GOMINOR)); not built. Install Go >= 1.24 from go.dev;" \
	  "Debian's golang-go is too old for gonum 0.17."
else
all: $(OUTPUTS)

$(OUTPUTS) &: $(SOURCES)
	@mkdir -p $(BUILD)
	$(GOENV) $(GO) build -mod=readonly -trimpath -buildvcs=false -o $(BUILD)/gonum.tmp .
	@mv -f $(BUILD)/gonum.tmp $(BUILD)/gonum
	@$(BUILD)/gonum --build-info > $(BUILD)/gonum.json.tmp && \
	  mv -f $(BUILD)/gonum.json.tmp $(BUILD)/gonum.json
endif

clean:
	rm -f $(OUTPUTS)
