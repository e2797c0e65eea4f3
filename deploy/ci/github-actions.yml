# Example GitHub Actions workflow for heed: copy to .github/workflows/heed.yml.
# Installs the dependencies, builds, checks the scenario files, runs every scenario in
# lock step and publishes one JUnit report per scenario; the MCAP logs of failed runs
# are kept as an artifact (deploy/ci/README.md).
name: heed

on:
  push:
  pull_request:

jobs:
  scenarios:
    runs-on: ubuntu-latest
    container: debian:bookworm
    permissions:
      contents: read
      checks: write          # the test reporter publishes a check run
    steps:
      - name: Tools the checkout and the reporter need
        run: apt-get update && apt-get install -y --no-install-recommends git ca-certificates sudo

      - uses: actions/checkout@v4

      - name: Install dependencies
        run: ./deploy/install-deps.sh

      - name: Cache ccache
        uses: actions/cache@v4
        with:
          path: ~/.cache/heed-ccache
          key: ccache-${{ runner.os }}-${{ github.sha }}
          restore-keys: ccache-${{ runner.os }}-

      - name: Build
        run: ./deploy/build.sh -DHEED_WERROR=ON

      - name: Check the scenario files
        run: ./build/bin/heed scenario check scenarios/*.json

      - name: Run the scenarios
        run: ./deploy/ci/run-scenarios.sh scenarios/*.json

      - name: Publish the JUnit reports
        if: ${{ !cancelled() }}
        uses: dorny/test-reporter@v1
        with:
          name: heed scenarios
          path: results/*.xml
          reporter: java-junit
          fail-on-error: false

      - name: Keep the JUnit reports
        if: ${{ !cancelled() }}
        uses: actions/upload-artifact@v4
        with:
          name: junit-reports
          path: results/*.xml
          if-no-files-found: warn

      - name: Keep the MCAP logs of failed runs
        if: ${{ failure() }}
        uses: actions/upload-artifact@v4
        with:
          name: failed-run-mcap
          path: results/*.mcap
          if-no-files-found: ignore
          retention-days: 14
