# plumelab: two commands do all the set-up on a fresh Debian bookworm machine.
#   make demo   the end-to-end demo on built-in data (output in demo-out/)
#   make test   the whole test suite
# Both install what is missing (as root; otherwise they print the command).

CARGO ?= cargo
# fonts-dejavu-core: the figures' one font (PNG text, and the PDF embeds it).
SYSTEM_PACKAGES := libopencv-dev clang libclang-dev libudev-dev pkg-config gstreamer1.0-plugins-base fonts-dejavu-core
# What the tests need beyond the build: headless Chromium opens the demo's
# and the sweeps' reports; a Java runtime runs the local Spark session of the
# Spark query's test; poppler-utils' pdfinfo and pdffonts open the PDF figures.
TEST_PACKAGES := chromium openjdk-17-jre-headless poppler-utils
DEMO_OUT ?= demo-out

.PHONY: demo test system-deps test-deps bench fuzz fmt check-tools

demo: system-deps check-tools
	@echo "plumelab demo: the first build compiles polars and OpenCV's bindings and takes about 8 minutes on two cores (cargo's progress below); later runs start at once." >&2
	$(CARGO) run -- demo --out $(DEMO_OUT)

test: system-deps test-deps check-tools
	$(CARGO) test --workspace --no-fail-fast

system-deps:
	@scripts/ensure-system-packages.sh $(SYSTEM_PACKAGES)

test-deps: system-deps
	@scripts/ensure-system-packages.sh $(TEST_PACKAGES)
	@scripts/ensure-python-packages.sh tests/interop/requirements.txt "pandas pyarrow duckdb mcap pyspark"

check-tools:
	@command -v $(CARGO) >/dev/null || { echo "cargo is missing: install Rust with rustup (https://rustup.rs)" >&2; exit 1; }

# Benchmarks (release build; figures are printed, never asserted). The analysis
# bench measures both data shapes (lab: a shipped sweep simulated, every stream;
# synthetic) against the pandas script, its data kept in $PLUMELAB_BENCH_DATA.
bench: system-deps check-tools
	@scripts/ensure-python-packages.sh analysis/benches/requirements.txt "pandas numpy scipy pyarrow"
	$(CARGO) bench --workspace

# Short fuzzing session of every target, the run reader seeded with simulated runs,
# the sweep parser with the shipped sweeps, the wind grid with a small grid, the wind files with a board,
# the rose files with a small synthetic pattern, the experiment input with
# the shipped example and two telemetry sentences
# (needs `cargo install cargo-fuzz`; stable toolchain via RUSTC_BOOTSTRAP).
FUZZ_SECONDS ?= 60
fuzz: check-tools
	$(CARGO) run --quiet -- sim runs --config sim/sweeps/casting-ideal.toml --only casting-beta-45-001,casting-beta-05-001 --out fuzz/seed-runs >/dev/null
	mkdir -p fuzz/corpus/mcap_run_reader && cp fuzz/seed-runs/*/*.mcap fuzz/corpus/mcap_run_reader/
	mkdir -p fuzz/corpus/sim_sweep && cp sim/sweeps/*.toml fuzz/corpus/sim_sweep/
	mkdir -p fuzz/corpus/wind_grid && printf '# x, y, u, v, turbulence\nx,y,z,u,v,turbulence\n0,0,0.05,1,0,0\n16,0,0.05,1,0,0.1\n0,4,0.05,1,0.1,0\n16,4,0.05,1,0,0.2\n' > fuzz/corpus/wind_grid/grid.csv
	mkdir -p fuzz/corpus/wind_files && $(CARGO) run --quiet -- sim wind --turns 1 --out fuzz/corpus/wind_files/board.csv >/dev/null
	$(CARGO) run --quiet -- sim rose --circles 4 --out fuzz/seed-rose >/dev/null
	mkdir -p fuzz/corpus/rose_files && cp fuzz/seed-rose/*.toml fuzz/seed-rose/truth/session.toml fuzz/corpus/rose_files/
	head -300 fuzz/seed-rose/odometry.csv > fuzz/corpus/rose_files/odometry.csv
	head -200 fuzz/seed-rose/cam2.csv > fuzz/corpus/rose_files/cam2.csv
	mkdir -p fuzz/corpus/experiment_input && cp experiment/EXPERIMENT.example.toml fuzz/corpus/experiment_input/
	printf '$$ODOR,3,41,812.5*2C\r\n$$BEHAVIOUR,3,42,cast,plume lost*2C\r\n' > fuzz/corpus/experiment_input/telemetry.txt
	cd fuzz && for t in $$(RUSTC_BOOTSTRAP=1 cargo fuzz list); do \
	  features=$$([ $$t = experiment_input ] && echo --features=experiment); \
	  RUSTC_BOOTSTRAP=1 cargo fuzz run $$t $$features -- -max_total_time=$(FUZZ_SECONDS) || exit 1; done

fmt:
	$(CARGO) fmt --all
