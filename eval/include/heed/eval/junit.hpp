// JUnit XML test reports of heed's runs, for CI systems (Jenkins, GitLab, GitHub
// actions' test reporters): one <testsuite> with one <testcase> per run, in the
// common Ant/Jenkins JUnit schema (tests/eval/fixtures/junit.xsd).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "heed/core/status.hpp"

namespace heed::eval {

struct JUnitCase {
  std::string classname;   // the scenario or the campaign's family
  std::string name;        // the run's id with its seed
  double time_s = 0;       // wall-clock seconds of the run
  std::optional<std::string> failure;  // the failure text; nullopt = passed
  std::string failure_type;            // e.g. "failure", "crash"
  bool error = false;      // the run did not finish (crash, timeout): <error> not <failure>
  std::string system_out;  // the replay command, the MCAP path
};

// The XML text of one test suite.
[[nodiscard]] std::string junit_xml(const std::string& suite, const std::vector<JUnitCase>& cases, double time_s);

// Writes it to `file` (creating its folder); the error names the file it could not write.
Status write_junit(const std::filesystem::path& file, const std::string& suite, const std::vector<JUnitCase>& cases,
                   double time_s);

// The JUnit file of one `heed run`: its observer's result (RunObserver::json: scenario,
// seed, success, failure) as one testcase named by the scenario and the seed, with the
// command that replays it and the MCAP log (when recorded) in system-out. The error says
// what went wrong (unreadable result, unwritable file).
Status write_run_junit(const std::filesystem::path& file, const std::string& result_json,
                       const std::string& replay_command, const std::string& mcap, double wall_s);

// `text` escaped for XML character data and attribute values; characters XML 1.0
// cannot hold (control characters other than tab, newline, carriage return) become
// U+FFFD.
[[nodiscard]] std::string xml_escape(const std::string& text);

}  // namespace heed::eval
