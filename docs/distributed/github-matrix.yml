# A GitHub Actions workflow (copy to .github/workflows/): a matrix job bakes shard I of N per
# leg, a merge job combines them. "Re-run failed jobs" reruns only the failed legs.
name: sharded-bake
on:
  workflow_dispatch:
env:
  N: 4            # must match the length of matrix.index
  MANIFEST: luts/default.toml
jobs:
  shard:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        index: [0, 1, 2, 3]
    steps:
      - uses: actions/checkout@v4
      - run: cargo build --release --bin fiberlut
      - run: target/release/fiberlut bake "$MANIFEST" --shard "${{ matrix.index }}/$N" --out shards
      - uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.index }}
          path: shards/shard-${{ matrix.index }}-of-${{ env.N }}.fls
          if-no-files-found: error
  merge:
    needs: shard
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - run: cargo build --release --bin fiberlut
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*
          path: shards
          merge-multiple: true
      - run: target/release/fiberlut merge shards/*.fls --out tables
      - uses: actions/upload-artifact@v4
        with:
          name: tables
          path: tables/
          # The cache .fiberlut-cache.json is a hidden file, which upload-artifact skips by default.
          include-hidden-files: true
