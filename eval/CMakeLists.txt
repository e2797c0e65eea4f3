# heed::eval — the evaluation: the in-process run and its observer (the judge of a
# run), the campaigns of `heed eval` (paper, safety, cells, mirror) and their trial runner,
# statistics, reports and plots, and the per-trial recorders (trace CSV, MCAP).
# It uses the other modules' public headers only.
heed_library(NAME eval
  SOURCES src/campaign.cpp src/files.cpp src/iso_ts_15066.cpp src/pfl_judge.cpp src/report.cpp src/inproc_run.cpp src/run_observer.cpp src/trace_recorder.cpp
    src/mcap_trial_recorder.cpp src/mirror_campaign.cpp src/junit.cpp src/cells.cpp
  PUBLIC_DEPS heed::core
  PRIVATE_DEPS heed::twin heed::perception heed::planner heed::controller heed::mcap
    nlohmann_json::nlohmann_json PkgConfig::MD4C_HTML)
