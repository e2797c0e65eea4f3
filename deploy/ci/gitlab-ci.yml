# Example GitLab CI pipeline for heed: copy to .gitlab-ci.yml at the repository root.
# Installs the dependencies, builds, checks the scenario files, runs every scenario in
# lock step; GitLab shows the JUnit reports in the merge request, and the MCAP logs of
# failed runs are kept as artifacts (deploy/ci/README.md).
stages:
  - build
  - test

default:
  image: debian:bookworm
  before_script:
    - apt-get update && apt-get install -y --no-install-recommends git ca-certificates sudo
    - ./deploy/install-deps.sh

variables:
  CCACHE_DIR: "$CI_PROJECT_DIR/.ccache"

build:
  stage: build
  script:
    - ./deploy/build.sh -DHEED_WERROR=ON
  cache:
    key: heed-ccache
    paths:
      - .ccache/
  artifacts:
    paths:
      - build/bin/
    expire_in: 1 day

scenario-check:
  stage: test
  needs: [build]
  script:
    - ./build/bin/heed scenario check scenarios/*.json

scenarios:
  stage: test
  needs: [build]
  script:
    - ./deploy/ci/run-scenarios.sh scenarios/*.json
  artifacts:
    when: always
    reports:
      junit: results/*.xml
    paths:
      # Only failed runs leave their MCAP here (run-scenarios.sh deletes the others).
      - results/*.mcap
    expire_in: 2 weeks
