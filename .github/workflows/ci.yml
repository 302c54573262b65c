name: CI

on:
  push:
    branches: [main]
  pull_request:

env:
  CARGO_TERM_COLOR: always
  CARGO_INCREMENTAL: 0

jobs:
  lint:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: rustfmt, clippy
      - uses: Swatinem/rust-cache@v2
      - run: cargo fmt --all --check
      - run: cargo clippy --workspace --all-targets --locked -- -D warnings
      - run: .ci/check-layers
      - run: RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked

  # One job per crate: a failing stage is visible by name, and each crate's tests
  # prove it builds alone (no accidental reliance on features another crate enables).
  test:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        crate:
          - triseme-core
          - triseme-formats
          - triseme-taxonomy
          - triseme-registration
          - triseme-pca
          - triseme-lle
          - triseme-substitution
          - triseme-synthetic
          - triseme-viseme-model
          - triseme-selection
          - triseme-animation
          - triseme-lexicon
          - triseme-align
          - triseme-render
          - triseme-plots
          - triseme-view
          - triseme-testdata
          - triseme
          - triseme-cli
          - xtask
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - uses: Swatinem/rust-cache@v2
        with:
          key: ${{ matrix.crate }}
      - run: cargo test --locked -p ${{ matrix.crate }}

  golden:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - uses: Swatinem/rust-cache@v2
      - run: cargo xtask reproduce-table2 --check
      - run: cargo xtask build-dataset --check

  fuzz-smoke:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - uses: Swatinem/rust-cache@v2
        with:
          workspaces: ". -> target\nfuzz -> target"
      - run: cargo install cargo-fuzz --locked --version 0.13.2
      - run: cargo xtask fuzz --seconds 20

  # The same script the project's own CI machine runs.
  ci-run:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: rustfmt, clippy
      - uses: Swatinem/rust-cache@v2
      - run: .ci/run
